"""From a config to what the runner executes: the network it describes and its steps
flattened into elementary operations (compress, release, indent, withdraw, hold, friction,
solver, reset); P1, P2 and repeat expand here. The rig runner and the reduced models
execute the same operations."""
from __future__ import annotations

from dataclasses import dataclass
import math

from spongemem.errors import InputError
from spongemem.material import Material
from spongemem.network import honeycomb, reentrant, voronoi
from spongemem.protocol import config as C


# the builders' parameter names that the config spells differently
_CONFIG_NAME = {"rod_length": "l", "radius": "r"}


def build_network(cfg: C.RunConfig):
    """The network a config describes (SI); a geometry the builder rejects (r >= l/2, cells
    that close, ...) raises :class:`InputError` for the ``network.`` field."""
    try:
        return _build(cfg)
    except InputError as exc:
        name = _CONFIG_NAME.get(exc.field, exc.field)
        raise InputError(f"network.{name}", exc.message) from None


def _build(cfg: C.RunConfig):
    n, m = cfg.network, cfg.material
    mat = Material(E=m.E, nu=m.nu, rho=m.rho, tau=m.tau)
    if n.kind == "honeycomb":
        return honeycomb(n.nx, n.ny, l=n.l, r=n.r, segments=n.segments, orientation=n.orientation,
                         perturbation=n.perturbation, seed=n.seed, material=mat)
    if n.kind == "reentrant":
        return reentrant(n.nx, n.ny, l=n.l, r=n.r, segments=n.segments, aspect=n.aspect,
                         angle_deg=n.angle_deg, orientation=n.orientation,
                         perturbation=n.perturbation, seed=n.seed, material=mat)
    w = n.width if n.width is not None else n.nx * math.sqrt(3) * n.l
    h = n.height if n.height is not None else n.ny * 1.5 * n.l
    return voronoi(w, h, l=n.l, r=n.r, segments=n.segments, disorder=n.disorder,
                   radius_spread=n.radius_spread, perturbation=n.perturbation, seed=n.seed,
                   material=mat)


def indenter_size(shape: str, diameter: float | None, width: float | None, l: float) -> float:
    """An indenter's size (m): its ``diameter`` (round) or ``width`` (flat), by default two
    rod lengths ``l`` (the network's mean, m)."""
    size = diameter if shape == "round" else width
    return float(size) if size is not None else 2.0 * l


@dataclass
class _Op:
    kind: str                 # compress, release, indent, withdraw, hold, friction, solver, reset
    step: int
    value: float = 0.0
    flag: bool = True
    mode: str = "symmetric"
    names: tuple = ()
    protocol: str = "indent"
    increment: float | None = None    # solver: quasi-static depth increment (m)
    plate: float | None = None        # solver: quasi-static plate increment (m)
    x: float | None = None            # indent: move the indenter's axis here first (m)
    rate: float | None = None         # indent, withdraw: the punch's speed (m/s)


def expand(cfg: C.RunConfig) -> list[_Op]:
    """The config's steps as a flat list of elementary operations."""
    all_names = tuple(i.name for i in cfg.indenters)
    ops: list[_Op] = []

    def names(s):
        return all_names if s.indenter is None else (s.indenter,)

    def walk(steps, top):
        for k, s in enumerate(steps):
            q = top if top is not None else k
            if isinstance(s, C.Compress):
                ops.append(_Op("compress", q, s.gamma, s.mode))
            elif isinstance(s, C.Release):
                ops.append(_Op("release", q))
            elif isinstance(s, C.Indent):
                ops.append(_Op("indent", q, s.depth, names=names(s), x=s.x, rate=s.rate))
            elif isinstance(s, C.Withdraw):
                ops.append(_Op("withdraw", q, names=names(s), rate=s.rate))
            elif isinstance(s, C.Hold):
                ops.append(_Op("hold", q, s.time))
            elif isinstance(s, C.SetFriction):
                ops.append(_Op("friction", q, s.mu, flag=s.bodies))
            elif isinstance(s, C.SetSolver):
                ops.append(_Op("solver", q, s.inertial_number or 0.0, mode=s.mode,
                               increment=s.depth_increment, plate=s.plate_increment))
            elif isinstance(s, C.Reset):
                ops.append(_Op("reset", q))
            elif isinstance(s, (C.P1, C.P2)):
                proto = "P1" if isinstance(s, C.P1) else "P2"
                for d in s.depths():
                    if proto == "P1":
                        ops.append(_Op("release", q))
                        ops.append(_Op("compress", q, s.gamma))
                    ops.append(_Op("indent", q, d, names=names(s), protocol=proto, x=s.x,
                                   rate=s.rate))
                    ops.append(_Op("withdraw", q, names=names(s), protocol=proto, rate=s.rate))
            elif isinstance(s, C.Repeat):
                for _ in range(s.times):
                    walk(s.steps, q)
    walk(cfg.steps, None)
    return ops


def check_ops(cfg: C.RunConfig, ops: list[_Op]) -> None:
    """Reject a protocol that cannot run, before anything runs: an indent while a cycle is
    open, a withdraw without an indent, a compress, release, reset or friction change inside
    a cycle (it would park the indenters or take a new depth zero and lose the cycle), an
    ``x`` for several indenters at once, a punch ``rate`` where the bodies move
    quasi-statically (in jumps, relaxed: no speed). Raises :class:`InputError` naming the
    step."""
    mode, open_cycle = cfg.solver.mode, False
    for op in ops:
        where = f"steps[{op.step}]"
        if op.kind == "solver":
            mode = op.mode
        elif op.kind == "indent":
            if open_cycle:
                raise InputError(where, "indent while a cycle is open; withdraw first")
            if op.x is not None and len(op.names) > 1:
                raise InputError(f"{where}.x", f"moves one indenter; name it with "
                                 f"{where}.indenter (the run has {len(op.names)})")
            open_cycle = True
        elif op.kind == "withdraw":
            if not open_cycle:
                raise InputError(where, "withdraw without an indent")
            open_cycle = False
        elif op.kind in ("compress", "release", "reset", "friction") and open_cycle:
            # a plate move parks the indenters, a reset starts again, a friction change
            # takes a new depth zero: the open cycle would be lost
            raise InputError(where, f"{op.kind} while a cycle is open; withdraw first")
        if op.rate is not None and mode != "rate":
            raise InputError(f"{where}.rate", "a punch speed needs solver mode 'rate' "
                             "(quasi-statically the punch moves in relaxed jumps)")
