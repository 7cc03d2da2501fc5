"""Calibration and column mapping of the indentation rig (one TOML file, validated).

The rig (paper, section 2) records time, the plate-stage position, the indenter-stage
position and the voltages of two force sensors, each read by a Keithley 2010 multimeter.
Forces follow from the voltages by a linear calibration per sensor,

    F = gain * (V - offset)        (N; gain in N/V, offset in V),

with the sign of ``gain`` chosen so that ``F_ind`` > 0 when the sample pushes the indenter up
and the plate force > 0 in compression (CONVENTIONS.md).

Example file (every table but ``[sensors]`` is optional; unknown keys are rejected)::

    [sensors.indenter]          # Keithley 2010 no. 1, load cell on the indenter rod
    offset = 0.0012             # V, reading at zero load
    gain = 2.5                  # N/V
    [sensors.plate]             # Keithley 2010 no. 2, load cell on the moving plate
    offset = -0.0003
    gain = 40.0

    [columns]                   # column names in the data file (units in the header allowed)
    time = "Time"
    plate = "Plate position"
    indenter = "Indenter position"
    plate_voltage = "Plate voltage"
    indenter_voltage = "Indenter voltage"

    [geometry]
    L0 = 0.1                    # m, uncompressed sample width (or from a PyMeasure parameter)
    indenter_axis = "up"        # "up": indenter-stage position increases upward; or "down"
    plate_closing = "increasing"  # plate-stage position increasing closes the gap

    [processing]
    contact_sigma = 5.0         # contact threshold in baseline standard deviations
    smooth = 0                  # Savitzky-Golay window in samples (0: no smoothing)
"""
from __future__ import annotations

import math
import re
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from spongemem.errors import InputError, read_toml

# unit -> (dimension, factor to SI); the only units a column header may carry
UNITS = {
    "s": ("time", 1.0), "ms": ("time", 1e-3), "min": ("time", 60.0), "h": ("time", 3600.0),
    "m": ("length", 1.0), "cm": ("length", 1e-2), "mm": ("length", 1e-3),
    "um": ("length", 1e-6), "µm": ("length", 1e-6), "μm": ("length", 1e-6),
    "nm": ("length", 1e-9),
    "V": ("voltage", 1.0), "mV": ("voltage", 1e-3), "uV": ("voltage", 1e-6),
    "µV": ("voltage", 1e-6), "μV": ("voltage", 1e-6),
}
ROLES = {"time": "time", "plate": "length", "indenter": "length", "plate_voltage": "voltage",
         "indenter_voltage": "voltage"}
_HEADER = re.compile(r"^(?P<name>.*?)\s*[\(\[](?P<unit>[^\)\]]*)[\)\]]\s*$")


def split_unit(header: str) -> tuple[str, str | None]:
    """``"Plate (mm)"`` -> ``("Plate", "mm")``; ``"Plate"`` -> ``("Plate", None)``."""
    m = _HEADER.match(header.strip())
    if m is None:
        return header.strip(), None
    return m.group("name").strip(), m.group("unit").strip()


def unit_factor(unit: str | None, dimension: str, where: str) -> float:
    """Factor that converts a value in ``unit`` to SI; no unit means SI already.

    Raises :class:`InputError` naming ``where`` for an unknown unit or one of the wrong
    dimension (e.g. a position in V).
    """
    if unit is None:
        return 1.0
    if unit not in UNITS:
        raise InputError(where, f"unknown unit '{unit}' (known: {', '.join(sorted(UNITS))})")
    dim, f = UNITS[unit]
    if dim != dimension:
        raise InputError(where, f"unit '{unit}' is a {dim}, expected a {dimension}")
    return f


def parse_quantity(text: str, dimension: str, where: str) -> float:
    """``"10 cm"`` -> 0.1 (SI); a bare number is taken as SI."""
    parts = text.strip().split()
    try:
        value = float(parts[0])
    except (ValueError, IndexError):
        raise InputError(where, f"not a number: '{text}'") from None
    if len(parts) > 2:
        raise InputError(where, f"expected 'value unit', got '{text}'")
    return value * unit_factor(parts[1] if len(parts) == 2 else None, dimension, where)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Sensor(_Strict):
    """One force sensor read by a multimeter: ``F = gain * (V - offset)``."""

    offset: float = Field(description="V: the reading at zero load")
    gain: float = Field(description="N/V: sign makes F_ind > 0 upward, plate force > 0 compressive")
    model: str = Field("Keithley 2010", description="the multimeter (documentation only)")

    @field_validator("offset", "gain")
    @classmethod
    def _finite(cls, v, info):
        if not math.isfinite(v):
            raise ValueError("must be finite")
        if info.field_name == "gain" and v == 0:
            raise ValueError("must be nonzero (N/V)")
        return v

    def force(self, volts):
        """Force (N) from voltages (V)."""
        return self.gain * (volts - self.offset)


class Sensors(_Strict):
    indenter: Sensor
    plate: Sensor


class Columns(_Strict):
    """Names of the data columns (the part before a ``(unit)``)."""

    time: str = "Time"
    plate: str = "Plate position"
    indenter: str = "Indenter position"
    plate_voltage: str = "Plate voltage"
    indenter_voltage: str = "Indenter voltage"


class Geometry(_Strict):
    L0: float | None = Field(None, gt=0, description="m, uncompressed sample width")
    L0_parameter: str = Field("Sample width", description="PyMeasure parameter holding L0")
    plate_area: float | None = Field(None, gt=0,
                                     description="m^2, plate contact area (default L0^2, a cube)")
    plate_at_L0: float | None = Field(None, description="m, plate-stage position where the "
                                      "separation is L0 (default: the first sample)")
    plate_closing: Literal["increasing", "decreasing"] = "increasing"
    indenter_axis: Literal["up", "down"] = "up"
    indenter_radius: float | None = Field(None, gt=0, description="m (paper: about 2.5e-3)")


class Processing(_Strict):
    contact_sigma: float = Field(5.0, gt=0, description="threshold in baseline std deviations")
    baseline_fraction: float = Field(0.1, gt=0, lt=1, description="fraction of the first "
                                     "downward indenter move taken as pre-contact baseline")
    min_baseline: int = Field(10, ge=3, description="fewest baseline samples accepted")
    turn_tolerance: float | None = Field(None, gt=0, description="m, reversal needed to call a "
                                         "turning point (default 1 % of the indenter range)")
    smooth: int = Field(0, ge=0, description="Savitzky-Golay window (odd, samples); 0: none")
    smooth_order: int = Field(2, ge=1, le=5)
    protocol: str | None = Field(None, description="label of the cycles (default: P2 when "
                                 "I_c grows from cycle to cycle, else 'indent')")

    @field_validator("smooth")
    @classmethod
    def _odd(cls, v):
        if v and (v % 2 == 0 or v < 3):
            raise ValueError("must be 0 or an odd window >= 3 samples")
        return v


class RigConfig(_Strict):
    """Everything needed to turn a rig record into a run directory."""

    sensors: Sensors
    columns: Columns = Columns()
    geometry: Geometry = Geometry()
    processing: Processing = Processing()


def _loc(loc) -> str:
    return ".".join(str(p) for p in loc)


def parse_rig_config(data: dict, source: str = "calibration") -> RigConfig:
    """Validate a dict; errors name the offending key (``calibration: sensors.plate.gain: ...``)."""
    try:
        return RigConfig.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        msg = "unknown key" if err["type"] == "extra_forbidden" else err["msg"]
        raise InputError(f"{source}: {_loc(err['loc'])}", msg) from None


def load_calibration(path, overrides: dict | None = None) -> RigConfig:
    """Read the calibration/mapping TOML; ``overrides`` ({table: {key: value}}, e.g. from CLI
    options) replace single entries before validation."""
    data = read_toml(path, "calibration")
    for table, entries in (overrides or {}).items():
        data.setdefault(table, {}).update(entries)
    return parse_rig_config(data, "calibration")
