"""Run configuration: a TOML file validated with pydantic (SI units throughout).

Unknown keys and out-of-range values are rejected with the field's path, e.g.
``steps[2].gamma: Input should be less than 0.9``. :func:`example_config` is the commented
example that ``spongemem init`` writes.

Examples
--------
>>> cfg = parse_config({"steps": [{"type": "compress", "gamma": 0.6},
...                               {"type": "p2", "I_c": {"start": 5e-4, "stop": 1.5e-3,
...                                                      "step": 5e-4}}]})
>>> [round(v * 1e3, 3) for v in cfg.steps[1].depths()]
[0.5, 1.0, 1.5]
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Literal, Union

from pydantic import (BaseModel, ConfigDict, Field, ValidationError, field_validator,
                      model_validator)

from spongemem.errors import InputError, read_toml


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_assignment=True)


Pos = Annotated[float, Field(gt=0, allow_inf_nan=False)]


class NetworkConfig(_Strict):
    """The sample: a regular or re-entrant honeycomb of nx x ny cells, or a Voronoi network of
    width x height (m). ``aspect`` and ``angle_deg`` shape the re-entrant cell (wall length
    h / l and re-entrant angle in degrees)."""

    kind: Literal["honeycomb", "reentrant", "voronoi"] = "honeycomb"
    nx: int = Field(10, ge=2, le=1000)
    ny: int = Field(5, ge=2, le=1000)
    width: Pos | None = None
    height: Pos | None = None
    l: Pos = 5e-4
    r: Pos = 5e-5
    segments: int = Field(4, ge=1, le=64)
    orientation: Literal["x", "y"] = "y"
    aspect: float = Field(2.0, gt=0, le=10, allow_inf_nan=False)
    angle_deg: float = Field(30.0, gt=0, le=60, allow_inf_nan=False)
    perturbation: float = Field(0.05, ge=0, le=0.3)
    disorder: float = Field(0.5, ge=0, le=1)
    radius_spread: float = Field(0.1, ge=0, le=0.5)
    seed: int = Field(1, ge=0)


class MaterialConfig(_Strict):
    E: Pos = 1.0e6
    nu: float = Field(0.3, gt=-1, le=0.5)
    rho: Pos = 1200.0
    tau: float = Field(0.0, ge=0, allow_inf_nan=False)


class ContactConfig(_Strict):
    """Rod-rod friction and penalty; ``plate_mu``/``floor_mu`` default to ``mu``."""

    mu: float = Field(0.5, ge=0, le=10)
    mu_k: float | None = Field(None, ge=0, le=10)
    plate_mu: float | None = Field(None, ge=0, le=10)
    floor_mu: float | None = Field(None, ge=0, le=10)
    stiffness: Pos = 4.0
    tangential: float = Field(0.5, gt=0, le=2)
    damping: float = Field(0.1, ge=0, le=2)
    rest_fraction: float = Field(0.5, gt=0, lt=1)

    @model_validator(mode="after")
    def _kinetic(self):
        if self.mu_k is not None and self.mu_k > self.mu:
            raise ValueError(f"mu_k = {self.mu_k} must not exceed mu = {self.mu}")
        return self


class IndenterConfig(_Strict):
    """A round (cylinder) or flat indenter above the top surface; ``x`` in m from the left end
    of the uncompressed sample (default: midway between the plates); ``mu`` defaults to the
    rod-rod mu."""

    name: str = Field("indenter", pattern=r"^[A-Za-z][A-Za-z0-9_]{0,31}$")
    shape: Literal["round", "flat"] = "round"
    diameter: Pos | None = None
    width: Pos | None = None
    x: float | None = Field(None, ge=0, allow_inf_nan=False)
    mu: float | None = Field(None, ge=0, le=10)

    @model_validator(mode="after")
    def _size(self):
        if self.shape == "round" and self.width is not None:
            raise ValueError("a round indenter has a diameter, not a width")
        if self.shape == "flat" and self.diameter is not None:
            raise ValueError("a flat indenter has a width, not a diameter")
        return self


class SolverConfig(_Strict):
    """How bodies move. ``rate``: explicit dynamics with the bodies moving at a speed set by
    ``inertial_number`` (loading rate times the rod bending period, << 1 is quasi-static), a
    FIRE relaxation at the end of every move. ``quasistatic``: jumps of at most
    ``plate_increment`` / ``depth_increment`` (m), each followed by a FIRE relaxation."""

    mode: Literal["rate", "quasistatic"] = "rate"
    inertial_number: float = Field(0.02, gt=0, le=0.3)
    damping: float | None = Field(None, ge=0, allow_inf_nan=False)
    rtol: float = Field(1e-4, gt=0, le=0.1)
    settle: bool = Field(True, description="rate mode: relax to equilibrium after every move")
    max_iter: int = Field(50_000, ge=100, le=10_000_000)
    relax: Literal["precon", "fire", "dr"] = Field(
        "precon", description="relaxation method: FIRE preconditioned by the factorised "
        "stiffness (4-60x fewer evaluations; a stalled one hands over to fire), FIRE on the "
        "physical masses, or on dynamic-relaxation masses")
    plate_increment: Pos | None = None
    depth_increment: Pos | None = None
    gravity: float = Field(9.81, ge=0, le=1e4)
    threads: int | None = Field(None, ge=1, le=256)
    viscosity: Literal["auto", "explicit", "implicit"] = Field(
        "auto", description="Kelvin-Voigt integration (material.tau > 0): implicit runs at the "
        "elastic step; auto picks it when the explicit step would be less than half of that")


class OutputConfig(_Strict):
    """What is recorded: ``samples_per_rod`` records per rod length of indenter travel;
    ``profile_bin`` (m, default l/4) is the width of the surface-profile bins;
    ``snapshots``: VTU files at every cycle's maximum depth and after its withdrawal."""

    samples_per_rod: int = Field(8, ge=1, le=200)
    profile_bin: Pos | None = None
    snapshots: bool = True


class ModelConfig(_Strict):
    """Run a reduced model instead of the network: ``kind`` block | chain | preisach with its
    ``params`` (SI, see :mod:`spongemem.models`), depth samples every ``step`` (m), friction
    only at or above ``gamma_c``."""

    kind: Literal["block", "chain", "preisach"]
    params: dict[str, float] = Field(default_factory=dict)
    step: Pos = 2e-5
    gamma_c: float = Field(0.1, ge=0, lt=1)


class _Step(_Strict):
    pass


class DepthRange(_Strict):
    """Depths start, start + step, ... up to and including stop (m)."""

    start: Pos
    stop: Pos
    step: Pos

    @model_validator(mode="after")
    def _order(self):
        if self.stop < self.start:
            raise ValueError(f"stop = {self.stop} must be >= start = {self.start}")
        if (self.stop - self.start) / self.step > 10_000:
            raise ValueError("more than 10000 depths")
        return self

    def values(self) -> list[float]:
        n = int(math.floor((self.stop - self.start) / self.step + 1e-9))
        return [self.start + k * self.step for k in range(n + 1)]


Depths = Union[list[Pos], DepthRange]


class Compress(_Step):
    """Move the plates to strain ``gamma`` (symmetric or right plate only)."""

    type: Literal["compress"]
    gamma: float = Field(ge=0, lt=0.9)
    mode: Literal["symmetric", "one-sided"] = "symmetric"


class Release(_Step):
    """gamma -> 0: the erase."""

    type: Literal["release"]


_X = Field(None, ge=0, allow_inf_nan=False, description="m: first move the indenter's axis "
           "here (lifted clear of the sample); needs one indenter")
_RATE = Field(None, description="m/s: the punch's speed (solver mode 'rate'; default "
              "inertial_number x l / T_b)")


class Indent(_Step):
    """Lower the indenter to depth ``depth`` (m) below the zero at the current gamma; at
    ``x`` (m) if given, at ``rate`` (m/s) if given."""

    type: Literal["indent"]
    depth: Pos
    indenter: str | None = None
    x: float | None = _X
    rate: Pos | None = _RATE


class Withdraw(_Step):
    """Raise the indenter back to its start height above the surface (at ``rate``, m/s, if
    given) and relax."""

    type: Literal["withdraw"]
    indenter: str | None = None
    rate: Pos | None = _RATE


class Hold(_Step):
    """Hold every body still for ``time`` (s) of explicit dynamics (force relaxation)."""

    type: Literal["hold"]
    time: Pos


class SetFriction(_Step):
    """Change the rod-rod mu from here on, and with ``bodies`` (default) that of the plates,
    the floor and the indenters too."""

    type: Literal["friction"]
    mu: float = Field(ge=0, le=10)
    bodies: bool = True


class SetSolver(_Step):
    """Change how the bodies move from here on (``solver.mode``, ``solver.inertial_number``,
    ``solver.plate_increment``, ``solver.depth_increment``): for instance rate-mode P2
    cycles, then a quasi-static erase check. A ``reset`` keeps it."""

    type: Literal["solver"]
    mode: Literal["rate", "quasistatic"]
    inertial_number: float | None = Field(None, gt=0, le=0.3)
    depth_increment: Pos | None = Field(None, description="quasistatic: indenter jump per "
                                        "relaxation from here on, m (default: solver's)")
    plate_increment: Pos | None = Field(None, description="quasistatic: plate jump per "
                                        "relaxation from here on, m (default: solver's)")


class Reset(_Step):
    """Start again from the pristine network (gamma = 0, no contact history)."""

    type: Literal["reset"]


class _Cycles(_Step):
    I_c: Depths
    indenter: str | None = Field(None, description="default: every indenter at once")
    x: float | None = _X
    rate: Pos | None = _RATE

    def depths(self) -> list[float]:
        d = self.I_c.values() if isinstance(self.I_c, DepthRange) else list(self.I_c)
        if not d:
            raise ValueError("I_c is empty")
        return d

    @field_validator("I_c")
    @classmethod
    def _some(cls, v):
        if not (v.values() if isinstance(v, DepthRange) else list(v)):
            raise ValueError("is empty")
        return v


class P2(_Cycles):
    """At fixed gamma, indent to I_c^n and withdraw, n = 1, 2, ..., with no erase between."""

    type: Literal["p2"]

    @model_validator(mode="after")
    def _increasing(self):
        d = self.depths()
        if any(b <= a for a, b in zip(d, d[1:])):
            raise ValueError("I_c must increase from cycle to cycle (the paper's P2)")
        return self


class P1(_Cycles):
    """Before every cycle erase (gamma -> 0) and re-compress to ``gamma``."""

    type: Literal["p1"]
    gamma: float = Field(ge=0, lt=0.9)


class Repeat(_Step):
    type: Literal["repeat"]
    times: int = Field(ge=1, le=1000)
    steps: list["Step"] = Field(min_length=1)


Step = Annotated[Union[Compress, Release, Indent, Withdraw, Hold, SetFriction, SetSolver, Reset,
                       P1, P2, Repeat], Field(discriminator="type")]
Repeat.model_rebuild()

_STEP_NAMES = {"compress", "release", "indent", "withdraw", "hold", "friction", "solver", "reset",
               "p1", "p2", "repeat"}


class RunConfig(_Strict):
    """A whole run: sample, material, contact, indenters, solver, output and the steps."""

    name: str = "run"
    network: NetworkConfig = Field(default_factory=NetworkConfig)
    material: MaterialConfig = Field(default_factory=MaterialConfig)
    contact: ContactConfig = Field(default_factory=ContactConfig)
    indenters: list[IndenterConfig] = Field(default_factory=lambda: [IndenterConfig()])
    solver: SolverConfig = Field(default_factory=SolverConfig)
    output: OutputConfig = Field(default_factory=OutputConfig)
    model: ModelConfig | None = None
    steps: list[Step] = Field(min_length=1)

    @model_validator(mode="after")
    def _names(self):
        names = [i.name for i in self.indenters]
        if len(set(names)) != len(names):
            raise InputError("indenters", f"names must be unique, got {names}")
        if not names:
            raise InputError("indenters", "at least one indenter is needed")

        def walk(steps, path):
            for k, s in enumerate(steps):
                if isinstance(s, Repeat):
                    walk(s.steps, f"{path}[{k}].steps")
                elif getattr(s, "indenter", None) not in (None, *names):
                    raise InputError(f"{path}[{k}].indenter", f"unknown indenter "
                                     f"{s.indenter!r}, allowed: {names}")
        walk(self.steps, "steps")
        # the order of the steps (an indent while a cycle is open, ...), before anything runs
        from spongemem.protocol.steps import check_ops, expand
        check_ops(self, expand(self))
        return self


def _loc(loc) -> str:
    out, prev = "", None
    for part in loc:
        tag = isinstance(prev, int) and part in _STEP_NAMES    # steps[k].<type>: pydantic's tag
        prev = part
        if isinstance(part, int):
            out += f"[{part}]"
        elif tag or part in ("list[function-after[_positive(), float]]",) or \
                part.startswith(("list[", "DepthRange", "function-")):
            continue
        else:
            out += ("." if out else "") + str(part)
    return out or "config"


_BRANCH_MISMATCH = {"list_type", "model_type", "model_attributes_type", "dict_type"}


def parse_config(data: dict) -> RunConfig:
    """Validate a config dict; raise :class:`InputError` naming the first bad field."""
    try:
        return RunConfig.model_validate(data)
    except ValidationError as exc:
        errs = exc.errors()
        # of a union's branches (a list of depths or a range), the one the input is shaped for
        err = next((e for e in errs if e["type"] not in _BRANCH_MISMATCH), errs[0])
        cause = (err.get("ctx") or {}).get("error")
        if isinstance(cause, InputError):       # raised with its field by a validator
            raise InputError(cause.field, cause.message) from None
        msg = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            msg = "unknown key"
        raise InputError(_loc(err["loc"]), msg) from None


def load_config(path: str | Path) -> RunConfig:
    """Read and validate a TOML config file."""
    return parse_config(read_toml(path, "config"))


def example_config() -> str:
    """A commented example config (the paper's P2 at an elastic and a plastic strain)."""
    return EXAMPLE


EXAMPLE = '''\
# spongemem run configuration. SI units: m, N, Pa, s.
name = "p2-elastic-plastic"

[network]
kind = "honeycomb"      # "honeycomb" or "reentrant" (nx x ny cells), "voronoi" (width x height, m)
nx = 10                 # cells along the compression axis
ny = 5                  # cells vertically
l = 5e-4                # rod length, m
r = 5e-5                # rod radius, m
segments = 4            # discrete-rod segments per rod
orientation = "y"       # honeycomb rod family along "y" (vertical) or "x"
# aspect = 2.0          # reentrant: wall length h / l (Poisson's ratio -1 with angle_deg = 30)
# angle_deg = 30.0      # reentrant: re-entrant angle of the inclined walls, degrees
perturbation = 0.05     # random node displacement, fraction of l
seed = 1

[material]
E = 1e6                 # Young's modulus, Pa
nu = 0.3
rho = 1200              # kg/m^3
tau = 0.0               # Kelvin-Voigt relaxation time, s (0: elastic)

[contact]
mu = 0.5                # rod-rod static friction (plates, floor: plate_mu, floor_mu)
stiffness = 4.0         # penalty k_n = stiffness * E * b
# rest_fraction = 0.5   # rods overlapping in the pristine network (junctions) repel below this
                        # fraction of their pristine distance

[[indenters]]
name = "indenter"
shape = "round"         # "round" (diameter) or "flat" (width)
diameter = 1e-3         # m
# x = 4.3e-3            # m from the sample's left end; default midway between the plates

[solver]
mode = "rate"           # "rate" (explicit dynamics) or "quasistatic" (jump + relax)
inertial_number = 0.02  # loading rate x rod bending period; << 1 is quasi-static
# settle = false        # keep the viscous (tau > 0) state after moves, e.g. before a "hold"
# viscosity = "auto"    # Kelvin-Voigt: "implicit" (elastic step), "explicit" or "auto"
# relax = "precon"      # relaxation: "precon" (factorised stiffness), "fire" or "dr"
# plate_increment = 2.5e-5  # quasistatic: plate jump per relaxation, m (default r/2)

# [model]               # run a reduced model instead of the network (same steps, files)
# kind = "block"        # "block", "chain" or "preisach"
# params = { k = 80.0, mu = 0.5, f_plate = 0.1 }   # N/m, -, N
# gamma_c = 0.1         # friction acts only from this strain on

[output]
samples_per_rod = 8     # records per rod length of indenter travel
snapshots = true        # VTU snapshots at maximum depth and after each withdrawal

[[steps]]
type = "compress"
gamma = 0.1             # elastic state

[[steps]]
type = "p2"
I_c = [5e-4, 1e-3, 1.5e-3]

[[steps]]
type = "release"        # the erase

# [[steps]]             # switch how the bodies move from here on (until the next one)
# type = "solver"
# mode = "quasistatic"  # "rate" or "quasistatic"; optional inertial_number,
#                       # plate_increment and depth_increment (m, quasistatic plate and
#                       # indenter jumps per relaxation)

[[steps]]
type = "compress"
gamma = 0.6             # plastic state

[[steps]]
type = "p2"
I_c = { start = 5e-4, stop = 1.5e-3, step = 5e-4 }
# rate = 2e-3           # m/s, the punch's speed in these cycles (solver mode "rate")

# Other steps (uncomment to use):
# [[steps]]             # one cycle by hand: indent, hold, withdraw
# type = "indent"
# depth = 1e-3          # m below the depth zero (first contact with the unindented surface)
# x = 4e-3              # m, optional: move the indenter's axis here first (a new site)
# indenter = "indenter" # optional: which indenter (default: every indenter at once)
# rate = 2e-3           # m/s, optional
# [[steps]]
# type = "hold"
# time = 0.01           # s of dynamics with the bodies held
# [[steps]]
# type = "withdraw"     # back to the start height
# [[steps]]             # P1: release and re-compress before every indentation
# type = "p1"
# gamma = 0.6
# I_c = [5e-4, 1e-3]
# [[steps]]
# type = "repeat"
# times = 3
# steps = [{ type = "p2", I_c = [1e-3] }, { type = "release" }, { type = "compress", gamma = 0.6 }]
# [[steps]]
# type = "friction"     # rod-rod friction from here on (bodies = false keeps plates, floor, punch)
# mu = 0.0
# [[steps]]
# type = "reset"        # start again from the pristine network
'''
