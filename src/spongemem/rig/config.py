"""The rig config: instruments and their addresses, calibration, motion, limits and the protocol
steps, one TOML file validated with pydantic (SI units: m, m/s, N, V, s).

The ``[[steps]]`` are the same steps a simulation config takes (compress, release, indent,
withdraw, hold, p1, p2, repeat), validated by :func:`spongemem.protocol.config.parse_config`
and flattened by :func:`spongemem.protocol.steps.expand` into the same operations the
simulator runs.  ``friction`` and ``reset`` have no meaning on a real sample and are refused.
The ``[calibration]`` table is the calibration file of ``spongemem analyse``
(:mod:`spongemem.data.calibration`), inline or as a path relative to the config file; the rig
needs its ``geometry.L0``.  Errors name the field: ``limits.force: Input should be greater
than 0`` or ``steps[1].I_c: depth 0.012 m exceeds limits.depth = 0.01 m``.
:data:`EXAMPLE` (written by ``spongemem rig init``) is a simulated bench to try everything
without hardware.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from spongemem.data.calibration import RigConfig, load_calibration, parse_rig_config
from spongemem.errors import InputError, read_toml
from spongemem.protocol.config import RunConfig, parse_config

MAX_SPEED = 0.1     # the fastest indenter move a rig config may ask for, m/s

class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class MultimeterConfig(_Strict):
    """A Keithley 2010 reading one force sensor (DC volts)."""

    address: str = Field(min_length=1, description="VISA address, e.g. GPIB0::16::INSTR")
    visa_library: str = Field("", description="pyvisa library ('' = default, '@py', "
                              "'file.yaml@sim')")
    range: float = Field(1.0, gt=0, le=1000, description="V, fixed DC range")
    nplc: float = Field(1.0, ge=0.01, le=10, description="integration, power-line cycles")
    timeout: float = Field(2.0, gt=0, le=60, description="s, longest wait for an answer")
    read_termination: str = "\n"
    write_termination: str = "\n"


class Multimeters(_Strict):
    indenter: MultimeterConfig
    plate: MultimeterConfig


class StageConfig(_Strict):
    """A motorized stage: an ESP300 axis or a simulated stage; ``travel`` (m, in the stage's own
    coordinate) is the software travel limit, checked before every move and on every sample."""

    driver: Literal["esp300", "simulated"]
    address: str | None = Field(None, description="VISA address of the ESP300")
    axis: int = Field(1, ge=1, le=3)
    visa_library: str = ""
    timeout: float = Field(2.0, gt=0, le=60)
    read_termination: str = "\r\n"
    write_termination: str = "\r"
    travel: tuple[float, float]
    position: float | None = Field(None, description="simulated stage: start position (m)")

    @model_validator(mode="after")
    def _check(self):
        lo, hi = self.travel
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ValueError(f"travel must be [min, max] in m with min < max, got {self.travel}")
        if self.driver == "esp300" and not self.address:
            raise ValueError("an esp300 stage needs an address")
        return self


class Stages(_Strict):
    indenter: StageConfig
    plate: StageConfig


class MotionConfig(_Strict):
    """Speeds, sampling and the indenter's reference heights (stage coordinates, m)."""

    indent_speed: float = Field(1e-4, gt=0, le=MAX_SPEED, description="m/s (paper: ~0.1 "
                                "mm/s; a step's ``rate`` replaces it for that move)")
    approach_speed: float | None = Field(None, gt=0, le=0.1, description="m/s while looking "
                                         "for the surface (default indent_speed)")
    plate_speed: float = Field(5e-4, gt=0, le=0.1, description="m/s")
    retract_speed: float = Field(1e-3, gt=0, le=0.1, description="m/s, safety retract")
    sample_interval: float = Field(0.1, gt=0, le=60, description="s between samples")
    park: float = Field(description="m, indenter-stage position clear of the sample (retracted)")
    clearance: float = Field(1e-3, gt=0, description="m above the depth zero where each "
                             "cycle starts and ends")
    contact_force: float = Field(2e-3, gt=0, description="N above the baseline: contact")
    contact_sigma: float = Field(5.0, gt=0, description="... and at least this many baseline "
                                 "standard deviations")
    baseline_samples: int = Field(20, ge=3, le=10000, description="samples at rest before an "
                                  "approach (the in-air baseline)")
    search: float = Field(0.02, gt=0, description="m: farthest the indenter goes down from park "
                          "looking for the surface")
    position_tolerance: float = Field(2e-6, gt=0, description="m: a stage within this of its "
                                      "target has arrived")
    move_margin: float = Field(10.0, ge=0, description="s allowed beyond distance/speed before "
                               "a move counts as timed out")


class LimitsConfig(_Strict):
    """Safety limits; any breach stops the plates, retracts the indenter and ends the run."""

    force: float = Field(gt=0, allow_inf_nan=False, description="N, largest |F_ind|")
    plate_force: float = Field(gt=0, allow_inf_nan=False, description="N, largest |F_plate|")
    depth: float = Field(gt=0, allow_inf_nan=False, description="m, deepest indentation")


class SimulationConfig(_Strict):
    """The simulated bench (``backend = "simulated"``): the sponge is a block chain
    (:class:`~spongemem.models.ChainModel`, ``model`` its parameters, SI) with friction from
    ``gamma_c`` on; the plates feel a stand-in foam stress; the multimeters are the pyvisa-sim
    models of :mod:`spongemem.rig.instruments` reading the model's forces through the
    calibration, plus Gaussian noise."""

    model: dict[str, float] = Field(default_factory=dict)
    gamma_c: float = Field(0.1, ge=0, lt=1)
    surface: float = Field(0.02, description="m, vertical coordinate of the top surface at "
                           "gamma = 0 (indenter-stage position where the indenter touches it)")
    bulge: float = Field(0.0, ge=0, le=1, description="rise of the surface per unit plate "
                         "travel (m/m)")
    noise: float = Field(2e-5, ge=0, description="V, rms noise of each multimeter")
    plate_modulus: float = Field(1e4, gt=0, description="Pa, stand-in foam modulus")
    resolution: float = Field(1e-7, ge=0, description="m, stage reading resolution")
    seed: int = Field(0, ge=0)
    realtime: bool = Field(False, description="pace on the wall clock (default: virtual time)")


class RigRunConfig(_Strict):
    """A whole rig run (see the module docstring); ``protocol`` holds the validated steps."""

    name: str = "rig"
    backend: Literal["hardware", "simulated"] = "hardware"
    multimeters: Multimeters
    stages: Stages
    motion: MotionConfig
    limits: LimitsConfig
    calibration: RigConfig
    simulation: SimulationConfig | None = None
    protocol: RunConfig

    @property
    def approach_speed(self) -> float:
        return self.motion.approach_speed or self.motion.indent_speed


def _loc(loc) -> str:
    return ".".join(f"[{p}]" if isinstance(p, int) else str(p) for p in loc).replace(".[", "[")


def parse_rig_run_config(data: dict, base: Path | None = None) -> RigRunConfig:
    """Validate a rig config dict; raise :class:`InputError` naming the first bad field.
    ``base``: directory against which a ``calibration = "file.toml"`` path is resolved."""
    data = dict(data)
    if "protocol" in data:
        raise InputError("protocol", "unknown key (the protocol is the [[steps]])")
    steps = data.pop("steps", None)
    if not steps:
        raise InputError("steps", "at least one [[steps]] entry is needed")
    protocol = parse_config({"name": str(data.get("name", "rig")), "steps": steps})
    cal = data.get("calibration")
    if isinstance(cal, str):
        p = Path(cal) if base is None or Path(cal).is_absolute() else Path(base) / cal
        data["calibration"] = load_calibration(p)
    elif isinstance(cal, dict):
        data["calibration"] = parse_rig_config(cal, "calibration")
    data["protocol"] = protocol
    if data.get("backend") == "simulated":
        data.setdefault("simulation", {})
    try:
        cfg = RigRunConfig.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        msg = "unknown key" if err["type"] == "extra_forbidden" else err["msg"]
        raise InputError(_loc(err["loc"]) or "config", msg) from None
    _check(cfg)
    return cfg


def _check(cfg: RigRunConfig) -> None:
    from spongemem.protocol.steps import expand

    g = cfg.calibration.geometry
    if g.L0 is None:
        raise InputError("calibration.geometry.L0", "the rig needs the sample width L0 (m)")
    lo, hi = cfg.stages.indenter.travel
    if not lo <= cfg.motion.park <= hi:
        raise InputError("motion.park", f"{cfg.motion.park:g} m is outside the indenter "
                         f"stage's travel [{lo:g}, {hi:g}] m")
    # the order of indents and withdraws is the protocol's own check (steps.check_ops)
    for op in expand(cfg.protocol):
        if op.x is not None:
            raise InputError(f"steps[{op.step}].x", "the rig's indenter has no lateral stage")
        if op.rate is not None and op.rate > MAX_SPEED:
            raise InputError(f"steps[{op.step}].rate", f"at most {MAX_SPEED:g} m/s, as "
                             "motion.indent_speed")
        if op.kind in ("friction", "reset", "solver"):
            raise InputError(f"steps[{op.step}]", f"'{op.kind}' cannot be done to a real sample"
                             + {"reset": "; use release (the erase)",
                                "solver": "; the rig's speeds are in [motion]"}.get(op.kind, ""))
        if op.kind == "indent" and op.value > cfg.limits.depth:
            raise InputError(f"steps[{op.step}]", f"depth {op.value:g} m exceeds limits.depth "
                             f"= {cfg.limits.depth:g} m")
    if cfg.backend == "simulated":
        for key in ("indenter", "plate"):
            if getattr(cfg.stages, key).driver != "simulated":
                raise InputError(f"stages.{key}.driver", "a simulated bench has simulated stages")


def load_rig_config(path) -> RigRunConfig:
    """Read and validate a rig config TOML file."""
    return parse_rig_run_config(read_toml(path, "config"), Path(path).parent)


EXAMPLE = '''\
# spongemem rig config: the paper's bench (section 2). SI units: m, m/s, N, V, s.
# This example drives a SIMULATED bench (no hardware): pyvisa-sim models of the two Keithley
# 2010 multimeters, simulated stages, and a frictional block chain as the sponge.
# For the real bench set backend = "hardware", the addresses, driver = "esp300" and your
# calibration; check it first with `spongemem rig check CONFIG.toml` (moves nothing).
name = "simulated-rig-p2"
backend = "simulated"        # "hardware" or "simulated"

[multimeters.indenter]       # Keithley 2010 on the indenter's force sensor
address = "GPIB0::16::INSTR"
range = 1.0                  # V, fixed DC range
nplc = 1.0                   # integration time, power-line cycles
timeout = 2.0                # s
[multimeters.plate]          # Keithley 2010 on the moving plate's force sensor
address = "GPIB0::17::INSTR"
range = 10.0

[stages.indenter]            # vertical stage carrying the 5 mm rod
driver = "simulated"         # "esp300": address = "GPIB0::1::INSTR", axis = 1
travel = [0.0, 0.03]         # m, software travel limits (stage coordinate)
position = 0.022             # m, start position (simulated stage only)
[stages.plate]               # horizontal stage carrying the moving plate
driver = "simulated"         # "esp300": address = "GPIB0::1::INSTR", axis = 2
travel = [0.0, 0.08]
position = 0.0

[motion]
indent_speed = 1e-4          # m/s (paper: about 0.1 mm/s)
plate_speed = 2e-3           # m/s
retract_speed = 2e-3         # m/s, the safety retract
sample_interval = 0.1        # s
park = 0.022                 # m, indenter-stage position clear of the sample
clearance = 5e-4             # m above the depth zero where each cycle starts and ends
contact_force = 5e-4         # N above the in-air baseline that means contact
search = 0.01                # m, farthest the indenter goes down from park to find the surface

[limits]
force = 0.5                  # N, largest |F_ind|
plate_force = 100.0          # N, largest |F_plate|
depth = 5e-3                 # m, deepest indentation

[calibration]                # as for `spongemem analyse` (or: calibration = "cal.toml")
sensors.indenter = { offset = 0.0123, gain = 0.5 }   # V, N/V: F = gain (V - offset)
sensors.plate = { offset = -0.0041, gain = 20.0 }
geometry = { L0 = 0.1, indenter_axis = "up", plate_closing = "increasing" }

[simulation]                 # only for backend = "simulated"
model = { k = 5.0, k_c = 125.0, mu = 0.5, f_plate = 0.002, beta = 1.0 }   # ChainModel, SI
gamma_c = 0.1                # friction acts from this strain on
surface = 0.02               # m, indenter-stage position touching the top surface
noise = 2e-5                 # V rms per multimeter
seed = 0

[[steps]]
type = "compress"
gamma = 0.6

[[steps]]
type = "hold"
time = 5.0                   # s

[[steps]]
type = "p2"
I_c = [1e-3, 2e-3, 3e-3, 4e-3]

[[steps]]
type = "release"
'''
