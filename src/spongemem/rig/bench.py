"""The bench: the two multimeters and the two stages of a rig config, opened together, and
``rig check`` (talk to each, move nothing)."""
from __future__ import annotations

from dataclasses import dataclass, field

from spongemem.rig.instruments import InstrumentError, Multimeter, visa_adapter, wrap
from spongemem.rig.stages import Esp300Stage, RealClock, SimulatedStage, esp300

ROLES = ("indenter", "plate")


@dataclass
class Bench:
    """Open instruments: ``meters`` and ``stages`` keyed by "indenter"/"plate", the clock."""

    meters: dict
    stages: dict
    clock: object
    simulated: bool = False
    sponge: object = None
    notes: list = field(default_factory=list)

    def close(self) -> None:
        for dev in [*self.meters.values(), *self.stages.values()]:
            try:
                dev.close()
            except Exception:                    # noqa: BLE001 - closing must not raise
                pass


def open_bench(cfg) -> Bench:
    """Connect to every instrument of ``cfg`` (a simulated bench for ``backend =
    "simulated"``).  Raises :class:`~spongemem.rig.instruments.InstrumentError` naming the
    first that cannot be reached (the others are closed again); nothing is moved."""
    if cfg.backend == "simulated":
        from spongemem.rig.simulated import open_simulated
        return open_simulated(cfg)
    clock = RealClock()
    bench = Bench(meters={}, stages={}, clock=clock)
    try:
        for key in ROLES:
            mc = getattr(cfg.multimeters, key)
            bench.meters[key] = Multimeter.open(key, mc.address, mc.visa_library, mc.timeout,
                                                mc.read_termination, mc.write_termination)
        controllers = {}
        for key in ROLES:
            sc = getattr(cfg.stages, key)
            if sc.driver == "simulated":
                start = sc.position if sc.position is not None else (
                    cfg.motion.park if key == "indenter" else sc.travel[0])
                bench.stages[key] = SimulatedStage(key, clock, start)
                continue
            if sc.address not in controllers:
                try:
                    controllers[sc.address] = esp300(visa_adapter(
                        sc.address, sc.visa_library, sc.timeout, sc.read_termination,
                        sc.write_termination))
                except Exception as exc:         # noqa: BLE001
                    raise wrap(f"{key} stage (ESP300 {sc.address})", exc) from None
            bench.stages[key] = Esp300Stage(key, controllers[sc.address], sc.axis, sc.address)
    except BaseException:
        bench.close()
        raise
    return bench


def check_bench(cfg, bench: Bench) -> list[dict]:
    """Identify each instrument, take one reading of each multimeter (after setting DC volts,
    its range and NPLC) and read each stage's position; no stage is moved, enabled or
    reconfigured.  Returns one dict per instrument: ``kind``, ``name``, ``ok``, ``identity``,
    ``text`` (what was found) or ``error``."""
    rows = []
    for key in ROLES:
        mc, m = getattr(cfg.multimeters, key), bench.meters[key]
        row = {"kind": "multimeter", "name": key, "address": mc.address, "ok": False}
        try:
            row["identity"] = m.identify()
            m.configure(mc.range, mc.nplc)
            v = m.read()
            F = getattr(cfg.calibration.sensors, key).force(v)
            row.update(ok=True, volts=v, force=F, text=f"{v:+.7e} V -> F = {F:+.5g} N")
        except InstrumentError as exc:
            row["error"] = str(exc)
        rows.append(row)
    for key in ROLES:
        sc, st = getattr(cfg.stages, key), bench.stages[key]
        lo, hi = sc.travel
        where = f"{sc.address} axis {sc.axis}" if sc.driver == "esp300" else "simulated"
        row = {"kind": "stage", "name": key, "address": where, "ok": False}
        try:
            row["identity"] = st.identify()
            p = st.position()
            status = st.status()
            inside = lo <= p <= hi
            row.update(ok=True, position=p, inside=inside,
                       text=f"at {p * 1e3:.4f} mm, travel [{lo * 1e3:g}, {hi * 1e3:g}] mm"
                            f"{'' if inside else ' (OUTSIDE its travel)'}"
                            f"{', ' + status if status else ''}")
        except InstrumentError as exc:
            row["error"] = str(exc)
        rows.append(row)
    return rows
