"""Analyse a rig record into the run directory, with the same functions as ``spongemem
analyse`` (:func:`spongemem.data.process.analyse_record`, :func:`spongemem.data.output.write_run`).

:func:`~spongemem.data.process.analyse_record` needs one strain for all the cycles of a record
(one depth zero).  A rig run may hold several plate moves (P1 erases and re-compresses before
every cycle; a run may go on to another strain or end with a release), so the record is cut
where each plate move starts - the sample indices the runner noted, or else the tops of the
strain (where a release starts) found by :func:`~spongemem.data.process.turning_points` with a
0.005 tolerance - and each piece that holds an indentation is analysed on its own (its own
baseline and zero, the same plate position at gamma = 0); pieces without one keep their samples
outside any cycle.  A record with one plate move is analysed exactly as ``spongemem analyse``
would.
"""
from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import numpy as np

from spongemem.data.calibration import RigConfig
from spongemem.data.process import Analysis, analyse_record, turning_points
from spongemem.data.rig import RigRecord, read_record
from spongemem.errors import InputError
from spongemem.results.rundir import PHASES


def _piece(rec: RigRecord, a: int, b: int) -> RigRecord:
    arrays = {f: getattr(rec, f)[a:b] for f in ("time", "plate", "indenter", "plate_voltage",
                                               "indenter_voltage", "lines")}
    return dataclasses.replace(rec, **arrays)


def analyse_rig_record(rec: RigRecord, cal: RigConfig, protocols=None, cuts=None) -> Analysis:
    """Analyse a rig record piece by piece (see the module docstring); ``protocols`` (one label
    per cycle started, from the runner) relabel the cycles when their number matches; ``cuts``
    (sample indices where plate moves start) replace the cuts found from the strain.

    Raises
    ------
    InputError
        When no piece holds an analysable indentation (the reason for the piece in which the
        indenter moved most).
    """
    g = cal.geometry
    p_L0 = g.plate_at_L0 if g.plate_at_L0 is not None else float(rec.plate[0])
    cal = cal.model_copy(update={"geometry": g.model_copy(update={"plate_at_L0": p_L0})})
    n = len(rec.time)
    s = 1.0 if g.plate_closing == "increasing" else -1.0
    L0 = g.L0
    if L0 is None:                      # let analyse_record find it (PyMeasure parameter)
        return analyse_record(rec, cal)
    gamma = s * (rec.plate - p_L0) / L0
    if cuts is None:
        cuts = [i for i, kind in turning_points(gamma, 0.005) if kind == +1]
    bounds = [0, *sorted({int(i) for i in cuts if 0 < i < n - 1}), n]
    parts, error, span = [], None, -1.0
    for a, b in zip(bounds, bounds[1:]):
        try:
            parts.append((a, b, analyse_record(_piece(rec, a, b), cal)))
        except InputError as exc:
            parts.append((a, b, str(exc)))
            moved = float(np.ptp(rec.indenter[a:b]))
            if moved > span:               # report the piece where the indenter moved most
                error, span = exc, moved
    if all(isinstance(p[2], str) for p in parts):
        raise error
    if len(parts) == 1:
        an = parts[0][2]
    else:
        an = _merge(rec, cal, gamma, parts)
    if protocols is not None and len(protocols) == len(an.cycles):
        for c, p in zip(an.cycles, protocols):
            c["protocol"] = p
    return an


def _merge(rec, cal, gamma, parts) -> Analysis:
    n = len(rec.time)
    F_ind = cal.sensors.indenter.force(rec.indenter_voltage)
    F_pl = cal.sensors.plate.force(rec.plate_voltage)
    area = cal.geometry.plate_area or cal.geometry.L0 ** 2
    z = rec.indenter if cal.geometry.indenter_axis == "up" else -rec.indenter
    depth = np.full(n, np.nan)
    phase = np.full(n, PHASES.index("idle"), np.int64)
    dg = np.diff(gamma, prepend=gamma[0])
    phase[dg > 0] = PHASES.index("compress")
    phase[dg < 0] = PHASES.index("release")
    cyc_of = np.full(n, -1, np.int64)
    cycles, compression, pieces = [], None, []
    for a, b, an in parts:
        if isinstance(an, str):
            pieces.append({"first": a, "last": b - 1, "analysed": False, "reason": an})
            continue
        F_ind[a:b], F_pl[a:b] = an.force, an.plate_force       # smoothed, if asked
        depth[a:b], phase[a:b] = an.depth, an.phase
        k0 = len(cycles)
        cyc_of[a:b] = np.where(an.cycle >= 0, an.cycle + k0, -1)
        for c in an.cycles:
            cycles.append({**c, "index": c["index"] + k0, "first": c["first"] + a,
                           "bottom": c["bottom"] + a, "last": c["last"] + a})
        if compression is None and an.compression.get("gamma_c") is not None:
            compression = an.compression
        pieces.append({"first": a, "last": b - 1, "analysed": True, **an.info})
    done = [p for p in pieces if p["analysed"]]
    info = {**{k: v for k, v in done[0].items() if k not in ("first", "last", "analysed")},
            "pieces": pieces}
    return Analysis(time=rec.time, gamma=gamma, plate_force=F_pl, sigma_plate=F_pl / area, z=z,
                    depth=depth, force=F_ind, phase=phase, cycle=cyc_of, cycles=cycles,
                    compression=compression or {"gamma_c": None, "plateau_stress": None,
                                                "densification_gamma": None},
                    info=info)


def write_rig_run(record_path, cal: RigConfig, out, protocols=None, cuts=None,
                  extra: dict | None = None) -> Analysis:
    """Read the streamed record, analyse it and write ``results.h5`` and ``summary.json`` into
    ``out`` (beside the record), as ``spongemem analyse`` does; ``extra`` goes into the
    embedded config.  Plots and report: :func:`spongemem.cli._plot`."""
    from spongemem.data.output import write_run

    out = Path(out)
    rec = read_record(record_path, cal.columns, "pymeasure")
    an = analyse_rig_record(rec, cal, protocols, cuts)
    tmp = out / ".analysis"
    if tmp.exists():
        shutil.rmtree(tmp)
    write_run(an, rec, cal, tmp, extra=extra)
    try:
        for item in tmp.iterdir():
            dest = out / item.name
            if dest.is_dir():
                shutil.rmtree(dest)
            item.replace(dest)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return an
