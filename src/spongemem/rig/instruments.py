"""The rig's multimeters: a Keithley 2010 per force sensor, driven through PyMeasure's
:class:`~pymeasure.instruments.keithley.Keithley2000` driver (the 2010 speaks the same SCPI for
DC voltage).

Commands sent (checked against the driver with ``pymeasure.test.expected_protocol`` in the
tests): :meth:`Multimeter.configure` sends ``:CONF:VOLT:DC``, ``:SENS:VOLT:RANG:AUTO 0;
:SENS:VOLT:RANG <range>`` and ``:SENS:VOLT:NPLC <nplc>``, then reads the error queue
(``SYST:ERR?``); :meth:`Multimeter.read` sends ``:READ?`` (one DC-voltage reading, V);
:meth:`Multimeter.identify` sends ``*IDN?``.

Every failure of an instrument (VISA error, timeout, unparsable answer, an error in its queue)
is raised as :class:`InstrumentError`, or :class:`InstrumentTimeout` when it did not answer in
time, naming the instrument and its address.
"""
from __future__ import annotations

import math
import warnings
from importlib import resources


class InstrumentError(RuntimeError):
    """An instrument failed (no answer, a VISA or driver error, an error it reported)."""


class InstrumentTimeout(InstrumentError):
    """An instrument did not answer within its timeout."""


def sim_library() -> str:
    """The pyvisa-sim library spec of the packaged multimeter models (``path@sim``)."""
    return f"{resources.files('spongemem.rig') / 'sim' / 'keithley2010.yaml'}@sim"


def wrap(where: str, exc: BaseException) -> InstrumentError:
    """Turn a VISA/driver exception into an :class:`InstrumentError` naming ``where``."""
    text = str(exc) or type(exc).__name__
    if "VI_ERROR_TMO" in text or "timeout" in text.lower() or isinstance(exc, TimeoutError):
        return InstrumentTimeout(f"{where}: did not answer in time (timeout)")
    return InstrumentError(f"{where}: {type(exc).__name__}: {text.splitlines()[0]}")


def visa_adapter(address: str, visa_library: str = "", timeout: float = 2.0,
                 read_termination: str = "\n", write_termination: str = "\n"):
    """A PyMeasure :class:`~pymeasure.adapters.VISAAdapter` (timeout in s)."""
    from pymeasure.adapters import VISAAdapter

    return VISAAdapter(address, visa_library=visa_library, timeout=int(round(timeout * 1e3)),
                       read_termination=read_termination, write_termination=write_termination)


def keithley(adapter):
    """PyMeasure's Keithley2000 driver on ``adapter`` (its SCPI-unknown warning silenced: the
    2000 series does speak SCPI)."""
    from pymeasure.instruments.keithley import Keithley2000

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        return Keithley2000(adapter)


class Multimeter:
    """One force-sensor multimeter (DC volts).

    Parameters
    ----------
    name : "indenter" or "plate" (for messages).
    instrument : a :class:`~pymeasure.instruments.keithley.Keithley2000` instance.
    address : its VISA address (for messages).
    """

    def __init__(self, name: str, instrument, address: str = ""):
        self.name, self.inst, self.address = name, instrument, address
        self.where = f"{name} multimeter ({address})" if address else f"{name} multimeter"

    @classmethod
    def open(cls, name: str, address: str, visa_library: str = "", timeout: float = 2.0,
             read_termination: str = "\n", write_termination: str = "\n") -> "Multimeter":
        """Connect to the multimeter at ``address`` (timeout in s)."""
        where = f"{name} multimeter ({address})"
        try:
            return cls(name, keithley(visa_adapter(address, visa_library, timeout,
                                                   read_termination, write_termination)), address)
        except Exception as exc:            # noqa: BLE001 - any failure to connect
            raise wrap(where, exc) from None

    def identify(self) -> str:
        """The instrument's ``*IDN?`` answer."""
        try:
            return str(self.inst.id).strip()
        except Exception as exc:            # noqa: BLE001
            raise wrap(self.where, exc) from None

    def configure(self, volt_range: float = 1.0, nplc: float = 1.0) -> None:
        """DC volts, fixed range ``volt_range`` (V), integration ``nplc`` power-line cycles;
        raises if the instrument reports an error."""
        try:
            self.inst.measure_voltage(max_voltage=volt_range, ac=False)
            self.inst.voltage_nplc = nplc
            errors = self.inst.check_errors()
        except Exception as exc:            # noqa: BLE001
            raise wrap(self.where, exc) from None
        if errors:
            raise InstrumentError(f"{self.where}: reported {errors[0]}")

    def read(self) -> float:
        """One DC-voltage reading (V)."""
        try:
            v = self.inst.voltage
        except Exception as exc:            # noqa: BLE001
            raise wrap(self.where, exc) from None
        try:
            v = float(v[0] if isinstance(v, (list, tuple)) else v)
        except (TypeError, ValueError, IndexError):
            raise InstrumentError(f"{self.where}: unreadable answer {v!r}") from None
        if not math.isfinite(v) or abs(v) > 9.9e36:      # 9.9E37: the Keithley overflow code
            raise InstrumentError(f"{self.where}: reading {v!r} (overflow: out of range)")
        return v

    def close(self) -> None:
        try:
            self.inst.adapter.close()
        except Exception:                   # noqa: BLE001 - closing a dead connection
            pass
