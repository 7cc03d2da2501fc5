"""Motorized stages behind one small interface, and the clocks the rig runs on.

:class:`Stage` is what the rig runner needs of a stage: ``identify()``, ``position()`` (m),
``move_to(target, speed)`` (m, m/s; starts the move and returns), ``moving()``, ``stop()``,
``prepare()`` (ready for motion) and ``close()``.  Two implementations:

* :class:`Esp300Stage` - one axis of a Newport ESP300 motion controller through PyMeasure's
  :class:`~pymeasure.instruments.newport.ESP300` driver.  Commands (``n`` the axis number):
  ``VE?`` (identify), ``nSN?`` (the axis' units, read once, never changed), ``nTP`` (position),
  ``nMD?`` (motion done), ``nMO?`` (motor on?), ``nMO`` (motor on, in :meth:`prepare` only),
  ``nVA<v>`` then ``nPA<x>`` (move at speed v to x), ``nST`` (stop), ``TE?`` (error code, read
  after every command that moves or stops, so a refused move is an error at once).
* :class:`SimulatedStage` - moves at constant speed on a :class:`Clock`, logs every command
  (tests assert what was, or was not, sent).

Clocks: :class:`RealClock` (``time.monotonic``/``time.sleep``) for the bench, :class:`SimClock`
(virtual seconds, ``sleep`` only advances them) so a simulated run takes no real time.
"""
from __future__ import annotations

import math
import time
import warnings
from abc import ABC, abstractmethod

from spongemem.rig.instruments import InstrumentError, wrap


class RealClock:
    """Wall-clock time (s)."""

    def now(self) -> float:
        return time.monotonic()

    def sleep(self, dt: float) -> None:
        if dt > 0:
            time.sleep(dt)


class SimClock:
    """Virtual time (s): ``sleep`` advances it and returns at once."""

    def __init__(self, t: float = 0.0):
        self.t = float(t)

    def now(self) -> float:
        return self.t

    def sleep(self, dt: float) -> None:
        if dt > 0:
            self.t += dt


class Stage(ABC):
    """A motorized linear stage; positions in m along the stage's own axis."""

    name: str = "stage"

    @abstractmethod
    def identify(self) -> str:
        """What the controller says it is."""

    @abstractmethod
    def position(self) -> float:
        """Current position (m)."""

    @abstractmethod
    def move_to(self, target: float, speed: float) -> None:
        """Start a move to ``target`` (m) at ``speed`` (m/s); returns without waiting."""

    @abstractmethod
    def moving(self) -> bool:
        """True while a move is in progress."""

    @abstractmethod
    def stop(self) -> None:
        """Stop at once."""

    def prepare(self) -> None:
        """Make the stage ready to move (motor on); not called by ``rig check``."""

    def status(self) -> str:
        """A short state text for ``rig check`` (no motion, no setting changed)."""
        return ""

    def close(self) -> None:
        pass


# ESP300 unit codes (SN?) -> metres per unit; the other codes (steps, angles) are refused
_ESP_UNITS = {0: None, 1: None, 2: 1e-3, 3: 1e-6, 4: 0.0254, 5: 2.54e-5, 6: 2.54e-8}
_ESP_NAMES = {0: "encoder count", 1: "motor step", 2: "mm", 3: "um", 4: "inch", 5: "milli-inch",
              6: "micro-inch", 7: "degree", 8: "gradient", 9: "radian", 10: "mrad", 11: "urad"}


def esp300(adapter):
    """PyMeasure's ESP300 driver on ``adapter`` (its SCPI-unknown warning silenced)."""
    from pymeasure.instruments.newport import ESP300

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        return ESP300(adapter)


class Esp300Stage(Stage):
    """One axis of a Newport ESP300 (PyMeasure driver); see the module docstring.

    Parameters
    ----------
    name : "indenter" or "plate".
    controller : a :class:`~pymeasure.instruments.newport.ESP300` instance (shared by the axes
        of one controller).
    axis : axis number 1-3.
    address : VISA address (for messages).
    """

    def __init__(self, name: str, controller, axis: int, address: str = ""):
        from pymeasure.instruments.newport.esp300 import Axis

        self.name, self.ctrl, self.n = name, controller, int(axis)
        self.axis = Axis(self.n, controller)
        self.where = f"{name} stage (ESP300 {address} axis {self.n})"
        self._scale = None

    def _call(self, fn):
        try:
            return fn()
        except InstrumentError:
            raise
        except Exception as exc:                 # noqa: BLE001 - VISA/driver failures
            raise wrap(self.where, exc) from None

    def _check_error(self):
        code = self._call(lambda: int(self.ctrl.error))
        if code != 0:
            from pymeasure.instruments.newport.esp300 import AxisError, GeneralError
            try:
                text = str(AxisError(code) if code > 100 else GeneralError(code))
            except KeyError:
                text = f"error code {code}"
            raise InstrumentError(f"{self.where}: {text}")

    def scale(self) -> float:
        """Metres per controller unit (from ``SN?``)."""
        if self._scale is None:
            code = int(self._call(lambda: self.axis.values("SN?")[0]))
            s = _ESP_UNITS.get(code)
            if s is None:
                raise InstrumentError(f"{self.where}: axis units are "
                                      f"'{_ESP_NAMES.get(code, code)}', not a length; set mm")
            self._scale = s
        return self._scale

    def identify(self) -> str:
        return str(self._call(lambda: self.ctrl.ask("VE?"))).strip()

    def position(self) -> float:
        s = self.scale()
        return float(self._call(lambda: self.axis.position)) * s

    def move_to(self, target: float, speed: float) -> None:
        s = self.scale()
        self._call(lambda: self.axis.write(f"VA{speed / s:.6g}"))
        self._call(lambda: self.axis.write(f"PA{target / s:.9g}"))
        self._check_error()

    def moving(self) -> bool:
        return not self._call(lambda: self.axis.motion_done)

    def stop(self) -> None:
        self._call(lambda: self.axis.write("ST"))
        self._check_error()

    def prepare(self) -> None:
        self._call(self.axis.enable)
        self._check_error()

    def status(self) -> str:
        on = self._call(lambda: self.axis.enabled)
        code = self._call(lambda: int(self.ctrl.error))
        return f"motor {'on' if on else 'off'}, error code {code}"

    def close(self) -> None:
        try:
            self.ctrl.adapter.close()
        except Exception:                        # noqa: BLE001
            pass


class SimulatedStage(Stage):
    """A stage that moves at constant speed on ``clock`` (no acceleration).

    Parameters
    ----------
    name : for messages; clock : :class:`SimClock` or :class:`RealClock`.
    position : start position (m); resolution : reading resolution (m, 0: exact).
    limits : hardware end stops (m): a move beyond them stops there.
    """

    def __init__(self, name: str, clock, position: float = 0.0, resolution: float = 0.0,
                 limits: tuple[float, float] = (-math.inf, math.inf)):
        self.name, self.clock = name, clock
        self.p, self.res, self.limits = float(position), float(resolution), limits
        self.target, self.v, self.t0, self.p0 = self.p, 0.0, clock.now(), self.p
        self._moving = False
        self.commands: list[tuple] = []        # every command received, in order

    def _update(self):
        if not self._moving:
            return
        dist = self.target - self.p0
        done = self.v * (self.clock.now() - self.t0)
        if done >= abs(dist):
            self.p, self._moving = self.target, False
        else:
            self.p = self.p0 + math.copysign(done, dist)

    def true_position(self) -> float:
        """The exact position (m), without logging a command (the simulated sponge's view)."""
        self._update()
        return self.p

    def identify(self) -> str:
        self.commands.append(("identify",))
        return f"simulated stage '{self.name}'"

    def position(self) -> float:
        self._update()
        self.commands.append(("position",))
        return round(self.p / self.res) * self.res if self.res else self.p

    def move_to(self, target: float, speed: float) -> None:
        if not (speed > 0 and math.isfinite(target)):
            raise InstrumentError(f"{self.name} stage: bad move to {target!r} at {speed!r} m/s")
        self._update()
        self.commands.append(("move", float(target), float(speed)))
        self.p0, self.t0, self.v = self.p, self.clock.now(), float(speed)
        self.target = min(max(float(target), self.limits[0]), self.limits[1])
        self._moving = self.target != self.p

    def moving(self) -> bool:
        self._update()
        return self._moving

    def stop(self) -> None:
        self._update()
        self.commands.append(("stop",))
        self._moving, self.target = False, self.p

    def prepare(self) -> None:
        self.commands.append(("prepare",))

    def status(self) -> str:
        return "simulated"

    @property
    def moves(self) -> list[tuple]:
        """The commands that move or stop the stage (``rig check`` must send none)."""
        return [c for c in self.commands if c[0] in ("move", "stop", "prepare")]
