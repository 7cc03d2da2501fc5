"""Sweep grids: ``--grid`` options parsed into axes, axes mapped onto config fields, and the
points of the product grid (times the seeds) as validated configs with stable ids.

Grid syntax (one ``--grid`` option per axis)::

    name=start:stop:count     count values from start to stop, both included (linspace)
    name=v1,v2,...            the listed values (one value is a one-point axis)

Names and the config fields they set:

``gamma``
    The strain of every ``compress`` step with gamma > 0 and of every ``p1`` step, also inside
    ``repeat`` (a ``compress`` to gamma = 0 is an erase and stays). Use ``steps[K].gamma`` to
    set one step only.
``mu``
    Rod-rod friction. Network: ``contact.mu``; a set ``contact.mu_k`` keeps its ratio
    mu_k / mu (one mu sets both when mu_k is unset). Plate, floor and indenter mu follow
    ``contact.mu`` unless the config sets them; ``friction`` steps keep their own values.
    Reduced model (``[model]``): ``model.params.mu`` (block and chain; a preisach model has
    no mu).
any dotted config path
    ``contact.mu``, ``network.nx``, ``solver.inertial_number``, ``steps[2].gamma``,
    ``indenters[0].width``, ``model.params.k`` (a ``model.params`` key may be new): the field
    must exist in the config with its defaults filled in and hold a value, not a section.

Seeds: ``network.seed`` = s0, s0 + 1, ..., s0 + N - 1 with s0 the config's seed. A reduced
model has no randomness; its seeds are identical replicates.

Every point's config is validated (pydantic) when the grid is built, so a bad value is
reported before anything runs. Each point also gets ``solver.threads = 1`` unless the config
sets it (one task per core).

Examples
--------
>>> parse_axis("gamma=0.1:0.3:3")
('gamma', [0.1, 0.2, 0.3])
>>> parse_axis("network.nx=4,6")
('network.nx', [4, 6])
"""
from __future__ import annotations

import copy
import hashlib
import inspect
import json
import math
import re
from dataclasses import dataclass, field

from spongemem.errors import InputError
from spongemem.protocol.config import RunConfig, parse_config

ALIASES = ("gamma", "mu")
MAX_VALUES = 10_000
MAX_POINTS = 100_000
_NUM = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")
_INT = re.compile(r"^[+-]?\d+$")
_TOKEN = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]|(\.)")


def _opt(spec: str) -> str:
    return f"--grid {spec}"


def _round(v: float) -> float:
    """Drop the last-digit noise of linspace (0.30000000000000004 -> 0.3): 12 significant
    digits, far below any physical tolerance."""
    return float(f"{v:.12g}")


def _value(text: str, spec: str):
    t = text.strip()
    if not t:
        raise InputError(_opt(spec), "empty value in the list")
    if _INT.match(t):
        return int(t)
    if _NUM.match(t) or t.lower() in ("inf", "-inf", "nan"):
        v = float(t)
        if not math.isfinite(v):
            raise InputError(_opt(spec), f"value {t} is not finite")
        return v
    if t.lower() in ("true", "false"):
        return t.lower() == "true"
    return t


def parse_axis(spec: str) -> tuple[str, list]:
    """One ``--grid`` option: ``name=start:stop:count`` or ``name=v1,v2,...``.

    Returns ``(name, values)``; raises :class:`InputError` naming the option.
    """
    name, eq, rhs = spec.partition("=")
    name = name.strip()
    if not eq or not name:
        raise InputError(_opt(spec), "expected NAME=START:STOP:COUNT or NAME=V1,V2,...")
    if not rhs.strip():
        raise InputError(_opt(spec), "no values after '='")
    if ":" in rhs:
        parts = rhs.split(":")
        if len(parts) != 3:
            raise InputError(_opt(spec), "a range is START:STOP:COUNT")
        a, b, n = (p.strip() for p in parts)
        if not (_NUM.match(a) and _NUM.match(b)):
            raise InputError(_opt(spec), f"START and STOP must be numbers, got '{a}' and '{b}'")
        if not _INT.match(n) or int(n) < 2:
            raise InputError(_opt(spec), f"COUNT must be an integer >= 2, got '{n}'")
        a, b, n = float(a), float(b), int(n)
        if not b > a:
            raise InputError(_opt(spec), f"STOP = {b:g} must be greater than START = {a:g}")
        if n > MAX_VALUES:
            raise InputError(_opt(spec), f"COUNT = {n} is more than {MAX_VALUES} values")
        return name, [_round(a + (b - a) * k / (n - 1)) for k in range(n)]
    vals = [_value(t, spec) for t in rhs.split(",")]
    if len(vals) > MAX_VALUES:
        raise InputError(_opt(spec), f"more than {MAX_VALUES} values")
    if len({json.dumps(v) for v in vals}) != len(vals):
        raise InputError(_opt(spec), "a value is listed twice")
    return name, vals


def _path_tokens(path: str) -> list:
    out, pos, want_name = [], 0, True
    while pos < len(path):
        m = _TOKEN.match(path, pos)
        if m is None:
            raise ValueError(f"cannot read '{path}' as a config path")
        if m.group(1) is not None:
            if not want_name:
                raise ValueError(f"cannot read '{path}' as a config path")
            out.append(m.group(1))
            want_name = False
        elif m.group(2) is not None:
            if want_name:
                raise ValueError(f"cannot read '{path}' as a config path")
            out.append(int(m.group(2)))
        else:
            if want_name:
                raise ValueError(f"cannot read '{path}' as a config path")
            want_name = True
        pos = m.end()
    if want_name or not out:
        raise ValueError(f"cannot read '{path}' as a config path")
    return out


def _walk(data, tokens, path):
    """The container holding the last token, checked to exist (a new ``model.params`` key is
    allowed)."""
    node = data
    for q, tok in enumerate(tokens[:-1]):
        ok = (isinstance(tok, str) and isinstance(node, dict) and tok in node) or \
             (isinstance(tok, int) and isinstance(node, list) and tok < len(node))
        if not ok or node[tok] is None:
            raise ValueError(f"the config has no '{_fmt_path(tokens[:q + 1])}'")
        node = node[tok]
    last = tokens[-1]
    new_param = tokens[:2] == ["model", "params"] and len(tokens) == 3
    if isinstance(last, str):
        if not isinstance(node, dict) or (last not in node and not new_param):
            raise ValueError(f"the config has no field '{path}'")
    elif not isinstance(node, list) or last >= len(node):
        raise ValueError(f"the config has no '{path}'")
    if isinstance(node, (dict, list)) and (isinstance(last, int) or last in node) and \
            isinstance(node[last], (dict, list)):
        raise ValueError(f"'{path}' is a section, not a value")
    return node, last


def _fmt_path(tokens) -> str:
    s = ""
    for t in tokens:
        s += f"[{t}]" if isinstance(t, int) else ("." if s else "") + t
    return s


def _gamma_paths(steps, prefix) -> list[list]:
    out = []
    for k, s in enumerate(steps):
        if s["type"] == "p1" or (s["type"] == "compress" and s["gamma"] > 0):
            out.append(prefix + [k, "gamma"])
        elif s["type"] == "repeat":
            out += _gamma_paths(s["steps"], prefix + [k, "steps"])
    return out


@dataclass
class Axis:
    """One grid axis: its ``name`` as given, the ``values`` and the config paths it sets."""

    name: str
    values: list
    spec: str
    paths: list = field(default_factory=list)   # token lists
    kind: str = "path"                            # path | gamma | mu | model_mu

    def apply(self, data: dict, value) -> None:
        """Set this axis's fields in the config dict ``data`` (in place)."""
        if self.kind == "mu":
            c = data["contact"]
            if c.get("mu_k") is not None:
                c["mu_k"] = c["mu_k"] / c["mu"] * value if c["mu"] > 0 else None
            c["mu"] = value
            return
        for toks in self.paths:
            node, last = _walk(data, toks, _fmt_path(toks))
            node[last] = value


def resolve_axis(name: str, values: list, spec: str, base: dict) -> Axis:
    """Map a grid name onto the fields of the (defaults-filled) base config dict ``base``."""
    ax = Axis(name, values, spec)
    if name in ALIASES:
        bad = [v for v in values if isinstance(v, bool) or not isinstance(v, (int, float))]
        if bad:
            raise InputError(_opt(spec), f"{name} values must be numbers, got {bad[0]!r}")
        ax.values = [float(v) for v in values]
    if name == "gamma":
        ax.kind, ax.paths = "gamma", _gamma_paths(base["steps"], ["steps"])
        if not ax.paths:
            raise InputError(_opt(spec), "the config has no compress (gamma > 0) or p1 step")
    elif name == "mu" and base.get("model") is None:
        ax.kind = "mu"
    elif name == "mu":
        from spongemem.models.protocol import KINDS
        kind = base["model"]["kind"]
        params = base["model"]["params"]
        if "mu" not in inspect.signature(KINDS[kind].__init__).parameters:
            raise InputError(_opt(spec), f"a {kind} model has no mu")
        if "mu_f" in params or "mu_beta" in params:
            raise InputError(_opt(spec), "model.params give the fitted products mu_f / mu_beta; "
                             "give mu, f_plate and beta to sweep mu")
        ax.kind, ax.paths = "model_mu", [["model", "params", "mu"]]
    else:
        if name == "network.seed":
            raise InputError(_opt(spec), "seeds are set with --seeds")
        try:
            toks = _path_tokens(name)
            _walk(base, toks, name)
        except ValueError as exc:
            raise InputError(_opt(spec), f"unknown parameter ({exc}; names: gamma, mu or a "
                             "config path such as contact.mu, steps[2].gamma)") from None
        ax.paths = [toks]
        node, last = _walk(base, toks, name)
        old = node[last] if (isinstance(last, int) or last in node) else None
        if isinstance(old, int) and not isinstance(old, bool):   # integer field: 4.0 -> 4
            ax.values = [int(v) if isinstance(v, float) and v.is_integer() else v
                         for v in values]
    return ax


@dataclass
class Point:
    """One task of the sweep: grid values, seed, id and the validated config (as a dict)."""

    id: str
    params: dict
    seed: int
    config: dict
    hash: str


def _slug(v) -> str:
    s = repr(v) if isinstance(v, float) else str(v)
    return re.sub(r"[^A-Za-z0-9.+-]+", "-", s)


def point_id(params: dict, seed: int) -> str:
    """Directory name of a point, from its parameters: ``gamma=0.3_mu=0.5_seed=1``."""
    parts = [f"{re.sub(r'[^A-Za-z0-9._-]+', '', k.replace('[', '.'))}={_slug(v)}"
             for k, v in params.items()]
    return "_".join(parts + [f"seed={seed}"])


def config_hash(config: dict) -> str:
    """Hash of a point's full config: a finished point is reused only if it matches."""
    text = json.dumps(config, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _culprit(base: dict, axes: list[Axis], combo: list) -> str:
    """The ``--grid`` option(s) whose value alone makes the config invalid (all of them when
    only the combination is invalid)."""
    bad = []
    for a, v in zip(axes, combo):
        data = copy.deepcopy(base)
        a.apply(data, v)
        try:
            parse_config(data)
        except InputError:
            bad.append(a)
    return ", ".join(_opt(a.spec) for a in (bad or axes)) or "config"


def build_points(cfg: RunConfig, specs: list[str], seeds: int = 1) -> tuple[list[Axis], list[Point]]:
    """Parse the ``--grid`` options, and every point of the grid times ``seeds`` seeds.

    Parameters
    ----------
    cfg : the validated base config.
    specs : the ``--grid`` option values, one per axis.
    seeds : replicates per grid point (network.seed = base seed + 0, 1, ...).

    Raises
    ------
    InputError
        Naming the ``--grid`` option (or ``--seeds``) for a bad option, an unknown name or a
        value that makes a config invalid.
    """
    if not isinstance(seeds, int) or seeds < 1:
        raise InputError("--seeds", f"must be an integer >= 1, got {seeds}")
    base = cfg.model_dump(mode="json")
    if base["solver"]["threads"] is None:
        base["solver"]["threads"] = 1
    axes: list[Axis] = []
    for spec in specs:
        name, values = parse_axis(spec)
        if any(a.name == name for a in axes):
            raise InputError(_opt(spec), f"'{name}' is given twice")
        axes.append(resolve_axis(name, values, spec, base))
    total = math.prod(len(a.values) for a in axes) * seeds
    if total > MAX_POINTS:
        raise InputError("--grid", f"{total} points is more than {MAX_POINTS}")
    combos = [[]]
    for a in axes:
        combos = [c + [v] for c in combos for v in a.values]
    s0 = base["network"]["seed"]
    points, seen = [], {}
    for combo in combos:
        params = {a.name: v for a, v in zip(axes, combo)}
        for k in range(seeds):
            data = copy.deepcopy(base)
            for a, v in zip(axes, combo):
                a.apply(data, v)
            data["network"]["seed"] = s0 + k
            pid = point_id(params, s0 + k)
            data["name"] = f"{base['name']}/{pid}"
            try:
                valid = parse_config(data).model_dump(mode="json")
            except InputError as exc:
                at = ", ".join(f"{n}={v}" for n, v in params.items())
                raise InputError(_culprit(base, axes, combo), f"the point {at} is not a valid "
                                 f"config ({exc})") from None
            if pid in seen:
                raise InputError("--grid", f"two points get the same id {pid}")
            seen[pid] = True
            points.append(Point(pid, params, s0 + k, valid, config_hash(valid)))
    return axes, points
