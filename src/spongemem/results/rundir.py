"""The run directory (CONVENTIONS.md): ``results.h5``, ``summary.json``, ``snapshots/``,
``plots/`` and ``report.md``; written as the run goes.

``summary.json`` is rewritten atomically after every finished cycle, so an interrupted run
always leaves the cycles it finished readable there and in ``results.h5``.
"""
from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from spongemem import __version__
from spongemem.results.h5 import Column, SeriesFile, read_attrs, read_coord, read_group

CYCLE_KEYS = ("index", "protocol", "gamma", "mu", "I_c", "I_d_force", "I_d_surface",
              "dissipated_energy", "D", "F_max", "F_min")
COMPRESSION_KEYS = ("gamma_c", "plateau_stress", "densification_gamma")
ENERGIES = ("kinetic", "stretch", "bend", "contact_normal", "contact_tangential", "gravity",
            "dissipated_friction", "dissipated_viscous", "work_bodies")
PHASES = ("idle", "load", "unload", "compress", "release", "hold", "relax")


def series_columns(K: int, B: int) -> dict:
    """Columns of the ``series`` group for K indenters and B profile bins."""
    c = Column
    return {
        "time": c((), ("record",), "s", "simulated (or measured) time"),
        "gamma": c((), ("record",), "1", "global strain (L0 - L) / L0"),
        "step": c((), ("record",), "", "index of the config step", "i8"),
        "cycle": c((), ("record",), "", "cycle index, -1 outside cycles", "i8"),
        "phase": c((), ("record",), "", "index into the 'phases' attribute", "i8"),
        "plate_force": c((2, 2), ("record", "plate", "component"), "N",
                         "force of the sample on each plate"),
        "sigma_plate": c((), ("record",), "Pa", "mean plate normal stress, compression > 0"),
        "indenter_position": c((K, 2), ("record", "indenter", "component"), "m",
                               "indenter tip (lowest point)"),
        "depth": c((K,), ("record", "indenter"), "m", "indentation depth I, NaN before a zero"),
        "indenter_force": c((K, 2), ("record", "indenter", "component"), "N",
                            "force of the sample on the indenter; [..., 1] is F_ind"),
        "energy": c((len(ENERGIES),), ("record", "energy"), "J", "energies of the layer"),
        "contacts": c((3,), ("record", "contact_kind"), "", "rod-rod contacts", "i8"),
        "max_overlap": c((), ("record",), "1", "largest contact overlap / r"),
        "residual": c((), ("record",), "1", "largest free nodal force over the tolerance of "
                      "the relaxation before the record (<= 1: in equilibrium; NaN: none, "
                      "moving at a rate, or measured)"),
        "profile": c((B,), ("record", "x"), "m", "top-surface height h(x)"),
    }


def cycle_columns() -> dict:
    c = Column
    return {
        "index": c((), ("cycle",), "", "cycle number", "i8"),
        "protocol": c((), ("cycle",), "", "P1, P2 or indent", "str"),
        "indenter": c((), ("cycle",), "", "indenter name", "str"),
        "gamma": c((), ("cycle",), "1", "strain during the cycle"),
        "mu": c((), ("cycle",), "1", "rod-rod friction coefficient"),
        "motion": c((), ("cycle",), "", "how the indenter moved: rate, quasistatic, mixed "
                    "('' for a rig's or a reduced model's record)", "str"),
        "I_c": c((), ("cycle",), "m", "maximum depth"),
        "I_d_force": c((), ("cycle",), "m", "depth where F_ind returns to 0 (NaN: never)"),
        "I_d_surface": c((), ("cycle",), "m", "residual dent below the reference profile"),
        "dissipated_energy": c((), ("cycle",), "J", "loop area of F_ind dI"),
        "D": c((), ("cycle",), "m", "decay length, h = I_c exp(-x/D) at maximum depth"),
        "D_err": c((), ("cycle",), "m", "standard error of D"),
        "D_free": c((), ("cycle",), "m", "decay length with a free amplitude"),
        "D_free_err": c((), ("cycle",), "m", "standard error of D_free"),
        "A_free": c((), ("cycle",), "m", "amplitude of the free fit"),
        "F_max": c((), ("cycle",), "N", "largest F_ind"),
        "F_min": c((), ("cycle",), "N", "smallest F_ind (grip < 0)"),
        "x": c((), ("cycle",), "m", "indenter position along x"),
        "half_width": c((), ("cycle",), "m", "footprint half-width at I_c"),
        "first_record": c((), ("cycle",), "", "first series record of the cycle", "i8"),
        "last_record": c((), ("cycle",), "", "last series record of the cycle", "i8"),
        "profile_max": c(("B",), ("cycle", "x"), "m", "surface at maximum depth"),
        "profile_after": c(("B",), ("cycle", "x"), "m", "surface after withdrawal"),
        "reference": c(("B",), ("cycle", "x"), "m", "reference surface (same gamma, unindented)"),
    }


def erase_columns() -> dict:
    c = Column
    return {
        "gamma": c((), ("erase",), "1", "strain re-compressed to"),
        "I_d_old_sites": c((), ("erase",), "m", "mean dent left at the old sites"),
        "rms": c((), ("erase",), "m", "RMS of new surface minus the old reference"),
        "sites": c((), ("erase",), "", "number of old dents", "i8"),
        "node_rms": c((), ("erase",), "m", "RMS node displacement from the pristine network "
                      "after the release (NaN: not measured)"),
        "record": c((), ("erase",), "", "series record at which the re-compression ended", "i8"),
        "since": c((), ("erase",), "", "series record at which the reference it is compared "
                   "with was taken", "i8"),
    }


PACKING_BANDS = 16     # height bands of the packing profile, over [0, 2 H0]


def packing_columns(B: int) -> dict:
    c = Column
    return {
        "gamma": c((), ("compression",), "1", "strain reached"),
        "phi": c((PACKING_BANDS,), ("compression", "band"), "1",
                 "rod area fraction per height band (bands of H0 / 8 from the floor)"),
        "surface": c((B,), ("compression", "x"), "m", "top-surface height h(x) after compression"),
        "bottom": c((), ("compression",), "m", "lowest rod surface above the floor"),
        "floor_gap": c((), ("compression",), "m", "largest height of the sample's underside "
                       "above the floor, over bands of 2 rod lengths"),
        "motion": c((), ("compression",), "", "how the plates moved: rate or quasistatic",
                    "str"),
    }


def _fix_bins(cols: dict, B: int) -> dict:
    out = {}
    for k, c in cols.items():
        tail = tuple(B if t == "B" else t for t in c.tail)
        out[k] = Column(tail, c.dims, c.unit, c.description, c.dtype)
    return out


def indenter_series(time, gamma, cycle, phase, depth, force, z, K: int = 1, *, step: int = -1,
                    tangential: float = np.nan) -> dict:
    """Series columns (for :meth:`RunWriter.record_many`) of a run that measures only the
    indenter: depth (m), F_ind (N) and the indenter height ``z`` (m) per record, the same for
    each of K indenters; everything a rig or a reduced model does not know is NaN (contact
    counts -1), on a single profile bin; ``tangential`` fills the indenter's x force (N)."""
    n = len(time)
    nan = np.full(n, np.nan)
    col = lambda a: np.asarray(a, float)[:, None].repeat(K, 1)  # noqa: E731
    return {"time": np.asarray(time, float), "gamma": np.broadcast_to(gamma, (n,)).astype(float),
            "step": np.full(n, step), "cycle": np.broadcast_to(cycle, (n,)),
            "phase": np.broadcast_to(phase, (n,)), "plate_force": np.full((n, 2, 2), np.nan),
            "sigma_plate": nan, "indenter_position": np.stack([nan, z], 1)[:, None, :].repeat(K, 1),
            "depth": col(depth),
            "indenter_force": np.stack([np.full(n, tangential), force], 1)[:, None, :].repeat(K, 1),
            "energy": np.full((n, len(ENERGIES)), np.nan), "contacts": np.full((n, 3), -1),
            "max_overlap": nan, "residual": nan, "profile": nan[:, None]}


def indenter_cycle(**known) -> dict:
    """A ``cycles`` row of a run without surface profiles: the given values, NaN for the
    profile-based ones (D and its fits, x, footprint) and single-bin NaN profiles."""
    one = np.array([np.nan])
    row = {"I_d_surface": np.nan, "D": np.nan, "D_err": np.nan, "D_free": np.nan,
           "D_free_err": np.nan, "A_free": np.nan, "x": np.nan, "half_width": np.nan,
           "mu": np.nan, "motion": "",
           "profile_max": one, "profile_after": one, "reference": one}
    row.update(known)
    return row


def _clean(v):
    if v is None:
        return None
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return None if not math.isfinite(float(v)) else float(v)
    return v


def write_json_atomic(path: Path, data) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(data, indent=2, allow_nan=False))
    os.replace(tmp, path)


class RunWriter:
    """Writes one run directory as the run goes.

    Parameters
    ----------
    out : directory (created; an existing ``results.h5`` is replaced).
    config : the validated config as a JSON-able dict (embedded in both files).
    indenters : names; ``bins`` : profile bin centres x (m).
    """

    def __init__(self, out, config: dict, indenters, bins, *, attrs: dict | None = None):
        self.dir = Path(out)
        self.dir.mkdir(parents=True, exist_ok=True)
        (self.dir / "plots").mkdir(exist_ok=True)
        self.config = config
        self.bins = np.asarray(bins, float)
        B = len(bins)
        groups = {"series": series_columns(len(indenters), B),
                  "cycles": _fix_bins(cycle_columns(), B), "erase": erase_columns(),
                  "packing": packing_columns(B)}
        coords = {"x": (np.asarray(bins, float), "m"), "plate": (np.array(["left", "right"]), ""),
                  "component": (np.array(["x", "y"]), ""), "indenter": (np.array(list(indenters)), ""),
                  "energy": (np.array(ENERGIES), ""),
                  "contact_kind": (np.array(["total", "sticking", "sliding"]), ""),
                  "band": (np.arange(PACKING_BANDS, dtype=float), "H0 / 8")}
        meta = {"version": __version__, "config": config, "phases": list(PHASES),
                "conventions": "shared/CONVENTIONS.md; SI units", **(attrs or {})}
        self.h5 = SeriesFile(self.dir / "results.h5", groups, coords, meta)
        self.cycles: list[dict] = []
        self.compression = {k: None for k in COMPRESSION_KEYS}
        self._summary()

    @property
    def records(self) -> int:
        return self.h5.n["series"]

    def record(self, row: dict) -> None:
        """One series row; it reaches the file with the next cycle, erase or packing row (any
        plain write) at the latest (rows of an unfinished cycle may be lost in a kill)."""
        self.h5.append("series", row, defer=True)

    def series(self):
        """The series group of ``results.h5`` with every recorded row in it."""
        return self.h5.group("series")

    def record_many(self, columns: dict) -> None:
        """Append a block of series rows: {column: array with one row per record}."""
        self.h5.extend("series", columns)

    def cycle(self, row: dict) -> None:
        self.h5.append("cycles", {k: (np.nan if v is None else v) for k, v in row.items()})
        self.cycles.append({k: _clean(row[k]) for k in CYCLE_KEYS})
        self._summary()

    def erase(self, row: dict) -> None:
        self.h5.append("erase", row)

    def packing(self, row: dict) -> None:
        self.h5.append("packing", row)

    def set_compression(self, values: dict) -> None:
        self.compression = {k: _clean(values.get(k)) for k in COMPRESSION_KEYS}
        self._summary()

    def summary(self) -> dict:
        return {"version": __version__, "config": self.config, "cycles": self.cycles,
                "compression": self.compression}

    def _summary(self):
        write_json_atomic(self.dir / "summary.json", self.summary())

    def close(self, extra_attrs: dict | None = None) -> None:
        self._summary()
        self.h5.close({"compression": self.compression, **(extra_attrs or {})})


def _records(cyc, c):
    """The record range [a, b) of cycle ``c``."""
    return int(cyc["first_record"][c]), int(cyc["last_record"][c]) + 1


def cycle_series(run, c):
    """Depth (m), F_ind (N) and phase index of the records of cycle ``c`` of a loaded run, for
    the cycle's own indenter. See :func:`cycle_residual` for whether each is an equilibrium."""
    ser, cyc = run["series"], run["cycles"]
    a, b = _records(cyc, c)
    names = [i["name"] for i in run["summary"]["config"]["indenters"]]
    k = names.index(cyc["indenter"][c])
    return ser["depth"][a:b, k], ser["indenter_force"][a:b, k, 1], np.asarray(ser["phase"][a:b])


def cycle_residual(run, c):
    """Relaxation residual over tolerance of the records of cycle ``c`` (NaN where none was
    recorded: rate runs, measurements, files written before the column existed)."""
    a, b = _records(run["cycles"], c)
    res = run["series"].get("residual")
    return np.asarray(res[a:b], float) if res is not None else np.full(b - a, np.nan)


STORED = ("kinetic", "stretch", "bend", "contact_normal", "contact_tangential", "gravity")


def cycle_energy(run, c) -> dict:
    """Where the work of cycle ``c`` went, from the recorded energies over its records (J):
    ``friction`` and ``viscous`` dissipation (viscous: Kelvin-Voigt and the numerical
    damping), ``stored`` (the change of elastic, contact, gravity and kinetic energy of the
    sample: what a dent locks in, > 0, or releases, < 0), ``work`` of the bodies on the
    sample (NaN quasi-statically: jumps do no booked work) and ``unbooked`` = work - friction
    - viscous - stored, what the relaxations that end each move took out without a force
    booking it (FIRE quenching the velocities; 0 within the integration error for explicit
    steps alone). All NaN for a run without energy records (a measurement, a reduced model).
    The loop area Delta-epsilon is the indenter's share of ``work``."""
    E = run["series"].get("energy")
    nan = {k: float("nan") for k in ("friction", "viscous", "stored", "work", "unbooked")}
    if E is None:
        return nan
    a, b = _records(run["cycles"], c)
    d = np.asarray(E[b - 1], float) - np.asarray(E[a], float)
    i = {k: ENERGIES.index(k) for k in ENERGIES}
    out = {"friction": d[i["dissipated_friction"]], "viscous": d[i["dissipated_viscous"]],
           "stored": float(sum(d[i[k]] for k in STORED)), "work": d[i["work_bodies"]]}
    if str(run["cycles"].get("motion", [""] * (c + 1))[c]) == "quasistatic":
        out["work"] = float("nan")
    out["unbooked"] = out["work"] - out["friction"] - out["viscous"] - out["stored"]
    return {k: float(v) for k, v in out.items()}


def _optional_group(h5, name) -> dict:
    try:
        return read_group(h5, name)
    except KeyError:       # written before the group existed, or by a rig / model
        return {}


def load_run(path) -> dict:
    """Read a run directory: ``summary``, ``series``, ``cycles``, ``erase``, ``x``, ``attrs``."""
    p = Path(path)
    summary = json.loads((p / "summary.json").read_text())
    h5 = p / "results.h5"
    return {"summary": summary, "series": read_group(h5, "series"),
            "cycles": read_group(h5, "cycles"), "erase": read_group(h5, "erase"),
            "packing": _optional_group(h5, "packing"),
            "x": read_coord(h5, "x"), "attrs": read_attrs(h5), "dir": p}
