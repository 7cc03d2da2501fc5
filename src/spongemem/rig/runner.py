"""Run a rig config's protocol on the bench, with the safety limits, streaming every sample.

The multimeters are set to DC volts (their ``range`` and ``nplc``), the stages made ready, and
the steps flattened by :func:`spongemem.protocol.steps.expand` into the operations the
simulator runs; each operation becomes stage moves, sampled every
``motion.sample_interval`` s (time, both stage positions, both voltages, both forces):

* ``compress`` / ``release``: the indenter goes to ``motion.park`` (it must not be in the sample
  while the plates move), then the plate stage to ``p_L0 + s gamma L0`` (``p_L0``: the plate
  position at gamma = 0, ``calibration.geometry.plate_at_L0`` or the position at the start;
  ``s = +1`` when an increasing position closes the gap).  The depth zero is forgotten.
* ``indent`` (P1 and P2 cycles too): at the first indentation after a compression the indenter
  rests at park for ``baseline_samples`` samples (the in-air baseline: median ``b``, robust
  sigma ``s_b``), then goes down at ``approach_speed`` until ``F_ind > b + max(contact_force,
  contact_sigma s_b)``: that height is the zero ``z0`` (CONVENTIONS: first contact at this
  gamma); without contact within ``motion.search`` of park the run stops.  It then goes, in the
  same downward stroke, to ``z0 - I_c`` at ``indent_speed``.
* ``withdraw``: back up to ``z0 + clearance`` at ``indent_speed``.
* ``hold``: both stages still, sampling for the given time.

Safety.  Before a move is commanded its target is checked against the stage's ``travel``; on
every sample ``|F_ind| <= limits.force``, ``|F_plate| <= limits.plate_force``, the depth below
the zero ``<= limits.depth`` and both positions within travel.  Any breach
(:class:`LimitBreach`), instrument error or timeout (:class:`InstrumentFault`), Ctrl-C
(:class:`Interrupted`, exit code 130) or any other error stops both stages, retracts the
indenter to park at ``retract_speed`` (recording while it can; a second Ctrl-C is ignored
meanwhile) and ends the run; the record keeps every sample taken (the offending one included).
"""
from __future__ import annotations

import math
import signal
import threading

import numpy as np

from spongemem.errors import InputError
from spongemem.rig.instruments import InstrumentError, InstrumentTimeout
from spongemem.rig.record import RecordStream


class RigFault(Exception):
    """The run stopped early; ``code`` is the exit code, the message a one-line reason."""

    code = 1
    kind = "fault"


class LimitBreach(RigFault):
    kind = "limit"


class InstrumentFault(RigFault):
    kind = "instrument"


class Interrupted(RigFault):
    code = 130
    kind = "interrupted"


def classify(exc: BaseException) -> RigFault:
    """The :class:`RigFault` for whatever stopped a run."""
    if isinstance(exc, RigFault):
        return exc
    if isinstance(exc, KeyboardInterrupt):
        return Interrupted("interrupted (Ctrl-C)")
    if isinstance(exc, InstrumentTimeout):
        return InstrumentFault(f"timeout: {exc}")
    if isinstance(exc, InstrumentError):
        return InstrumentFault(f"instrument error: {exc}")
    return RigFault(f"internal error: {type(exc).__name__}: {exc}")


class RigRunner:
    """Executes the operations of a :class:`~spongemem.rig.config.RigRunConfig` on a
    :class:`~spongemem.rig.bench.Bench`, streaming to ``record_path`` (see the module docstring).

    After :meth:`run`: ``samples`` (rows written), ``fault`` (None or a :class:`RigFault`),
    ``retracted`` (after a fault: did the indenter reach park), ``zeros`` (one dict per depth
    zero found), ``cycle_protocols`` (P1/P2/indent per started cycle), ``plate_moves`` (index
    of the first sample of each plate move), ``p_L0`` (m), ``notes``.
    """

    def __init__(self, cfg, bench, record_path, progress=None, parameters: dict | None = None):
        from spongemem.protocol.steps import expand

        self.cfg, self.bench = cfg, bench
        self.m, self.lim = cfg.motion, cfg.limits
        g = cfg.calibration.geometry
        self.L0, self.up = g.L0, g.indenter_axis == "up"
        self.s = 1.0 if g.plate_closing == "increasing" else -1.0
        self.sensors = cfg.calibration.sensors
        self.ops = expand(cfg.protocol)
        self.record_path, self.parameters = record_path, dict(parameters or {})
        self.progress = progress or (lambda f, text: None)
        self.travel = {k: getattr(cfg.stages, k).travel for k in ("indenter", "plate")}
        self.clock = bench.clock
        self.samples, self.fault, self.retracted = 0, None, None
        self.zeros, self.cycle_protocols, self.notes, self.plate_moves = [], [], [], []
        self.z0, self.step, self.last, self.p_L0 = None, -1, None, None
        self.stream = None

    # ------------------------------------------------------------------ coordinates
    def z_of(self, p: float) -> float:
        """Vertical coordinate (m, up) of an indenter-stage position."""
        return p if self.up else -p

    p_of = z_of          # the map is its own inverse

    def plate_target(self, gamma: float) -> float:
        return self.p_L0 + self.s * gamma * self.L0

    def gamma_of(self, p: float) -> float:
        return self.s * (p - self.p_L0) / self.L0

    # ------------------------------------------------------------------ preflight
    def preflight(self) -> None:
        """Read both positions, fix ``p_L0`` and check every plate target, the park position and
        the surface search against the travel limits - before anything moves.  Raises
        :class:`InputError` naming the field."""
        st = self.bench.stages
        pos = {k: st[k].position() for k in ("indenter", "plate")}
        g = self.cfg.calibration.geometry
        self.p_L0 = g.plate_at_L0 if g.plate_at_L0 is not None else pos["plate"]
        for k, p in pos.items():
            lo, hi = self.travel[k]
            if not lo <= p <= hi:
                raise InputError(f"stages.{k}.travel", f"the stage is at {p * 1e3:.4f} mm, "
                                 f"outside its travel [{lo * 1e3:g}, {hi * 1e3:g}] mm")
        lo, hi = self.travel["plate"]
        for op in self.ops:
            if op.kind in ("compress", "release"):
                t = self.plate_target(op.value if op.kind == "compress" else 0.0)
                if not lo <= t <= hi:
                    raise InputError(f"steps[{op.step}]", f"{op.kind} needs the plate stage at "
                                     f"{t * 1e3:.4f} mm, outside stages.plate.travel "
                                     f"[{lo * 1e3:g}, {hi * 1e3:g}] mm")
        lo, hi = self.travel["indenter"]
        low = self.p_of(self.z_of(self.m.park) - self.m.search)
        if not lo <= low <= hi:
            raise InputError("motion.search", f"the surface search would take the indenter stage "
                             f"to {low * 1e3:.4f} mm, outside its travel [{lo * 1e3:g}, "
                             f"{hi * 1e3:g}] mm")

    # ------------------------------------------------------------------ sampling
    def _sample(self, check: bool = True) -> dict:
        """Wait for the next sampling tick, read everything, write the row, check the limits."""
        now = self.clock.now()
        if now < self.next_t:
            self.clock.sleep(self.next_t - now)
            now = self.clock.now()
        self.next_t = now + self.m.sample_interval
        st, mt = self.bench.stages, self.bench.meters
        s = {"time": now - self.t0, "plate": st["plate"].position(),
             "indenter": st["indenter"].position()}
        s["indenter_voltage"] = mt["indenter"].read()
        s["plate_voltage"] = mt["plate"].read()
        s["indenter_force"] = float(self.sensors.indenter.force(s["indenter_voltage"]))
        s["plate_force"] = float(self.sensors.plate.force(s["plate_voltage"]))
        s["step"] = self.step
        self.stream.write(s)
        self.samples += 1
        self.last = s
        if check:
            self._check_limits(s)
        return s

    def _check_limits(self, s: dict) -> None:
        t, lim = s["time"], self.lim
        if abs(s["indenter_force"]) > lim.force:
            raise LimitBreach(f"force limit: |F_ind| = {abs(s['indenter_force']):.4g} N exceeds "
                              f"limits.force = {lim.force:g} N at t = {t:.2f} s")
        if abs(s["plate_force"]) > lim.plate_force:
            raise LimitBreach(f"plate force limit: |F_plate| = {abs(s['plate_force']):.4g} N "
                              f"exceeds limits.plate_force = {lim.plate_force:g} N "
                              f"at t = {t:.2f} s")
        if self.z0 is not None:
            depth = self.z0 - self.z_of(s["indenter"])
            if depth > lim.depth:
                raise LimitBreach(f"depth limit: I = {depth * 1e3:.4f} mm exceeds limits.depth = "
                                  f"{lim.depth * 1e3:g} mm at t = {t:.2f} s")
        tol = self.m.position_tolerance
        for k in ("indenter", "plate"):
            lo, hi = self.travel[k]
            if not lo - tol <= s[k] <= hi + tol:
                raise LimitBreach(f"travel limit: the {k} stage is at {s[k] * 1e3:.4f} mm, outside "
                                  f"[{lo * 1e3:g}, {hi * 1e3:g}] mm at t = {t:.2f} s")

    def _rest(self, n: int) -> list[dict]:
        return [self._sample() for _ in range(n)]

    # ------------------------------------------------------------------ motion
    def _move(self, key: str, target: float, speed: float, watch=None) -> dict:
        """Move stage ``key`` to ``target`` (m) at ``speed`` (m/s), sampling; returns the last
        sample, or the first for which ``watch(sample)`` is true (the stage still moving)."""
        lo, hi = self.travel[key]
        if not lo <= target <= hi:
            raise LimitBreach(f"travel limit: the {key} stage would go to {target * 1e3:.4f} mm, "
                              f"outside stages.{key}.travel [{lo * 1e3:g}, {hi * 1e3:g}] mm "
                              "(not commanded)")
        st, tol = self.bench.stages[key], self.m.position_tolerance
        start = self.last[key] if self.last else st.position()
        st.move_to(target, speed)
        allowed = 1.2 * abs(target - start) / speed + self.m.move_margin
        deadline = self.clock.now() + allowed
        while True:
            s = self._sample()
            if watch is not None and watch(s):
                return s
            if not st.moving():
                s = self._sample()
                if abs(s[key] - target) <= tol:
                    return s
                raise InstrumentError(f"{key} stage: stopped at {s[key] * 1e3:.4f} mm, short of "
                                      f"its target {target * 1e3:.4f} mm")
            if self.clock.now() > deadline:
                raise InstrumentTimeout(f"{key} stage: the move to {target * 1e3:.4f} mm did not "
                                        f"finish within {allowed:.1f} s")

    def _halt(self, key: str) -> None:
        """Stop stage ``key`` and sample until it stands still."""
        st = self.bench.stages[key]
        st.stop()
        deadline = self.clock.now() + self.m.move_margin
        while st.moving():
            self._sample()
            if self.clock.now() > deadline:
                raise InstrumentTimeout(f"{key} stage: still moving {self.m.move_margin:g} s "
                                        "after a stop")

    def _park(self) -> None:
        p = self.last["indenter"]
        if abs(p - self.m.park) > self.m.position_tolerance:
            self._move("indenter", self.m.park, self.m.retract_speed)

    def _find_surface(self) -> None:
        self._park()
        base = np.array([s["indenter_force"] for s in self._rest(self.m.baseline_samples)])
        b = float(np.median(base))
        sb = 1.4826 * float(np.median(np.abs(base - b))) or float(np.std(base))
        thr = b + max(self.m.contact_force, self.m.contact_sigma * sb)
        low = self.p_of(self.z_of(self.m.park) - self.m.search)
        s = self._move("indenter", low, self.cfg.approach_speed,
                       watch=lambda s: s["indenter_force"] > thr)
        if not s["indenter_force"] > thr:
            raise LimitBreach(f"no contact: F_ind stayed below {thr:.4g} N down to "
                              f"{self.m.search * 1e3:g} mm below park (motion.search)")
        self._halt("indenter")
        self.z0 = self.z_of(s["indenter"])
        self.zeros.append({"time": s["time"], "z0": self.z0,
                           "gamma": self.gamma_of(s["plate"]), "baseline": b,
                           "baseline_sigma": sb, "threshold": thr})

    # ------------------------------------------------------------------ operations
    def _op(self, op) -> None:
        m = self.m
        if op.kind in ("compress", "release"):
            self._park()
            self.z0 = None
            target = self.plate_target(op.value if op.kind == "compress" else 0.0)
            if abs(target - self.last["plate"]) > m.position_tolerance:
                self.plate_moves.append(self.samples)
            self._move("plate", target, m.plate_speed)
        elif op.kind == "indent":
            if self.z0 is None:
                self._find_surface()
            self.cycle_protocols.append(op.protocol)
            self._move("indenter", self.p_of(self.z0 - op.value), op.rate or m.indent_speed)
        elif op.kind == "withdraw":      # after an indent (steps.check_ops)
            self._move("indenter", self.p_of(self.z0 + m.clearance), op.rate or m.indent_speed)
        elif op.kind == "hold":
            self._rest(max(1, math.ceil(op.value / m.sample_interval)))
        else:                                    # refused by the config already
            raise InputError(f"steps[{op.step}]", f"'{op.kind}' cannot be done on the rig")

    def run(self) -> RigFault | None:
        """Preflight unless done (raises :class:`InputError`, nothing moved or written), then every
        operation; returns None when all finished, else the :class:`RigFault` (after the
        retract).  The record is closed either way."""
        if self.p_L0 is None:
            self.preflight()
        self.stream = RecordStream(self.record_path, self.cfg.calibration.columns,
                                   self.parameters)
        self.t0 = self.next_t = self.clock.now()
        try:
            for key, meter in self.bench.meters.items():
                mc = getattr(self.cfg.multimeters, key)
                meter.configure(mc.range, mc.nplc)
            for st in self.bench.stages.values():
                st.prepare()
            self._rest(self.m.baseline_samples)
            for q, op in enumerate(self.ops):
                self.step = op.step
                self._op(op)
                label = f"{op.kind} {op.protocol}" if op.kind in ("indent", "withdraw") else op.kind
                self.progress((q + 1) / len(self.ops), label)
        except (Exception, KeyboardInterrupt) as exc:      # noqa: BLE001 - every way out is safe
            self.fault = classify(exc)
            self._safe_stop()
        finally:
            self.stream.close()
        return self.fault

    # ------------------------------------------------------------------ safety
    def _safe_stop(self) -> None:
        """Stop both stages, retract the indenter to park; never raises."""
        prev = None
        if threading.current_thread() is threading.main_thread():
            prev = signal.signal(signal.SIGINT, signal.SIG_IGN)
        try:
            for key in ("plate", "indenter"):
                try:
                    self.bench.stages[key].stop()
                except Exception as exc:          # noqa: BLE001
                    self.notes.append(f"stopping the {key} stage failed: {exc}")
            self.retracted = self._retract()
        finally:
            if prev is not None:
                signal.signal(signal.SIGINT, prev)

    def _retract(self) -> bool:
        st, park, tol = self.bench.stages["indenter"], self.m.park, self.m.position_tolerance
        sampling = True
        try:
            start = st.position()
            st.move_to(park, self.m.retract_speed)
            deadline = self.clock.now() + 1.5 * abs(park - start) / self.m.retract_speed \
                + self.m.move_margin
            while self.clock.now() <= deadline:
                if sampling:
                    try:
                        self._sample(check=False)
                    except Exception as exc:      # noqa: BLE001 - keep retracting blind
                        sampling = False
                        self.notes.append(f"sampling stopped during the retract: {exc}")
                else:
                    self.clock.sleep(self.m.sample_interval)
                if not st.moving():
                    p = st.position()
                    if abs(p - park) <= tol:
                        if sampling:
                            try:
                                self._sample(check=False)
                            except Exception:     # noqa: BLE001
                                pass
                        return True
                    self.notes.append(f"the indenter stopped at {p * 1e3:.4f} mm, short of park")
                    return False
            self.notes.append("the retract did not finish in time")
        except Exception as exc:                  # noqa: BLE001
            self.notes.append(f"retract failed: {exc}")
        return False
