"""Write an analysed rig record as a run directory (CONVENTIONS.md), atomically.

The same files as a simulated run: ``results.h5`` (series and cycles groups), ``summary.json``
and, drawn afterwards by the CLI, ``plots/`` and ``report.md``.  What a rig does not measure is
NaN: profiles, energies, contact counts (-1), I_d (surface), D; mu is unknown (NaN).
The directory is built under a temporary name next to ``out`` and renamed when complete, so an
error never leaves a half-written run behind.
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np

from spongemem.data.calibration import RigConfig
from spongemem.data.process import Analysis
from spongemem.data.rig import RigRecord
from spongemem.errors import InputError
from spongemem.results.rundir import RunWriter, indenter_cycle, indenter_series

INDENTER = "indenter"


def run_config(rec: RigRecord, cfg: RigConfig, an: Analysis) -> dict:
    """The JSON-able config embedded in the run: source, calibration and processing."""
    label = "SYNTHETIC rig record" if rec.synthetic else "rig record"
    return {"name": f"{label} {Path(rec.source).name}", "measured": not rec.synthetic,
            "synthetic": rec.synthetic,
            "source": {"file": str(Path(rec.source).resolve()), "format": rec.format,
                       "procedure": rec.procedure, "parameters": rec.parameters,
                       "headers": rec.headers, "comments": rec.comments,
                       "samples": int(len(rec.time))},
            "calibration": cfg.model_dump(mode="json"),
            "indenters": [{"name": INDENTER, "radius": cfg.geometry.indenter_radius}],
            "analysis": an.info}


def check_out(out, replace: bool = False) -> Path:
    """Refuse an existing non-empty ``out`` unless ``replace`` (and then only a run directory)."""
    out = Path(out)
    if out.exists():
        if not out.is_dir():
            raise InputError("out", f"{out} exists and is not a directory")
        if any(out.iterdir()):
            if not replace:
                raise InputError("out", f"{out} exists and is not empty (use --force to replace)")
            if not (out / "summary.json").is_file():
                raise InputError("out", f"{out} is not a run directory; not replacing it")
    return out


def write_run(an: Analysis, rec: RigRecord, cfg: RigConfig, out, replace: bool = False,
              extra: dict | None = None) -> Path:
    """Write the run directory ``out`` from an :class:`Analysis`; returns its path.
    ``extra`` (JSON-able) is added to the embedded config (e.g. the rig run's own config)."""
    out = check_out(out, replace)
    tmp = out.parent / f".{out.name}.partial-{os.getpid()}"
    if tmp.exists():
        shutil.rmtree(tmp)
    config = {**run_config(rec, cfg, an), **(extra or {})}
    try:
        w = RunWriter(tmp, config, [INDENTER], np.array([np.nan]),
                      attrs={"measured": "rig", "indenter_position": "vertical stage coordinate"
                             " (up); x not measured"})
        series = indenter_series(an.time, an.gamma, an.cycle, an.phase, an.depth, an.force, an.z)
        series["plate_force"][:, 1, 0] = an.plate_force   # the moving plate; the fixed one has no sensor
        series["sigma_plate"] = an.sigma_plate
        w.record_many(series)
        for c in an.cycles:
            w.cycle(indenter_cycle(
                index=c["index"], protocol=c["protocol"], indenter=INDENTER, gamma=c["gamma"],
                I_c=c["I_c"], I_d_force=c["I_d_force"], dissipated_energy=c["dissipated_energy"],
                F_max=c["F_max"], F_min=c["F_min"],
                half_width=cfg.geometry.indenter_radius or np.nan,
                first_record=c["first"], last_record=c["last"]))
        w.set_compression(an.compression)
        w.close({"analysis": an.info})
        if out.exists():
            shutil.rmtree(out)
        os.replace(tmp, out)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return out
