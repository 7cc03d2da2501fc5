"""One rig run end to end: open the bench, run the protocol safely, analyse what was recorded.

The run directory ``out`` holds ``rig_record.csv`` (the streamed PyMeasure results file),
``calibration.toml`` (the calibration it was taken with, ``plate_at_L0`` fixed, so that
``spongemem analyse out/rig_record.csv --calibration out/calibration.toml`` repeats the
analysis), ``rig.json`` (status, samples, depth zeros, notes), and - when the record holds an
indentation - ``results.h5``, ``summary.json`` (the rig config and status under ``rig``) and,
drawn by the CLI, ``plots/`` and ``report.md``.
"""
from __future__ import annotations

import json
import shutil
from dataclasses import dataclass, field
from pathlib import Path

from spongemem.errors import InputError

RECORD = "rig_record.csv"


@dataclass
class RigResult:
    """What a rig run left behind (see :func:`run_rig`)."""

    out: Path
    record: Path
    samples: int
    fault: object = None              # None or a RigFault
    retracted: bool | None = None
    notes: list = field(default_factory=list)
    analysis: object = None           # data.process.Analysis or None
    analysis_error: str | None = None
    zeros: list = field(default_factory=list)

    @property
    def code(self) -> int:
        """Exit code: 0 completed, 130 interrupted, 1 any other fault."""
        return 0 if self.fault is None else self.fault.code

    @property
    def status(self) -> str:
        return "completed" if self.fault is None else f"stopped: {self.fault}"

    def message(self) -> str:
        """One line: why the run stopped and what was kept."""
        if self.fault is None:
            return f"completed: {self.samples} samples in {self.record}"
        kept = f"{self.samples} samples kept in {self.record}"
        kept += ", analysed into " + str(self.out) if self.analysis is not None else ""
        ret = "indenter retracted to park" if self.retracted else "RETRACT FAILED - check the rig"
        return f"{self.fault} ({ret}; plates stopped; {kept})"


def toml_of(tables: dict, prefix: str = "") -> str:
    """A TOML text of nested dicts of numbers, strings and booleans (None left out)."""
    lines, subs = [], []
    for k, v in tables.items():
        if isinstance(v, dict):
            subs.append((k, v))
        elif v is not None:
            lines.append(f"{k} = {json.dumps(v) if not isinstance(v, float) else repr(v)}")
    out = ([f"[{prefix}]"] if prefix and lines else []) + lines
    for k, v in subs:
        text = toml_of(v, f"{prefix}.{k}" if prefix else k)
        if text:
            out.append(text)
    return "\n".join(out)


def rig_config_json(cfg) -> dict:
    """The rig config as JSON (the steps as given, not the simulator's defaults)."""
    d = cfg.model_dump(mode="json", exclude={"protocol"})
    d["steps"] = cfg.protocol.model_dump(mode="json")["steps"]
    return d


def run_rig(cfg, out, progress=None, bench=None, force: bool = False) -> RigResult:
    """Run ``cfg`` on ``bench`` (default: :func:`~spongemem.rig.bench.open_bench`) into the run
    directory ``out`` (must not exist or be empty; ``force`` replaces a run directory).

    Raises :class:`InputError` (nothing moved, nothing kept) when the config does not fit the
    bench (a target outside the travel, ...) and
    :class:`~spongemem.rig.instruments.InstrumentError` when an instrument cannot be reached
    (nothing moved).  Every fault during the run is in the result instead (after the retract).
    """
    from spongemem.rig.analysis import write_rig_run
    from spongemem.rig.bench import open_bench
    from spongemem.rig.runner import RigRunner
    from spongemem.rig.simulated import NOTE

    out = Path(out)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        if not out.is_dir():
            raise InputError("out", f"{out} exists and is not a directory")
        if not force:
            raise InputError("out", f"{out} exists and is not empty (use --force to replace)")
        if not ((out / "rig.json").is_file() or (out / "summary.json").is_file()):
            raise InputError("out", f"{out} is not a run directory; not replacing it")
        shutil.rmtree(out)
    existed = out.exists()
    own = bench is None
    bench = bench or open_bench(cfg)
    g = cfg.calibration.geometry
    params = {"Sample width": f"{g.L0:g} m", "Rig config": cfg.name, "Backend": cfg.backend,
              "Indentation rate": f"{cfg.motion.indent_speed * 1e3:g} mm/s",
              "Sample interval": f"{cfg.motion.sample_interval:g} s"}
    if bench.simulated:
        params["Note"] = NOTE
    runner = RigRunner(cfg, bench, out / RECORD, progress, params)
    try:
        out.mkdir(parents=True, exist_ok=True)
        try:
            runner.preflight()
        except InputError:
            if not existed and not any(out.iterdir()):
                out.rmdir()
            raise
        runner.parameters["Plate at L0"] = f"{runner.p_L0 * 1e3:.6f} mm"
        runner.run()
    finally:
        if own:
            bench.close()
    cal = cfg.calibration.model_copy(update={"geometry": g.model_copy(
        update={"plate_at_L0": runner.p_L0})})
    (out / "calibration.toml").write_text(
        "# calibration of this rig run (spongemem rig run); plate_at_L0 = plate-stage "
        "position at gamma = 0\n" + toml_of(cal.model_dump(mode="json")) + "\n")
    res = RigResult(out=out, record=out / RECORD, samples=runner.samples, fault=runner.fault,
                    retracted=runner.retracted, notes=runner.notes, zeros=runner.zeros)
    info = {"status": res.status, "samples": res.samples, "retracted": res.retracted,
            "zeros": res.zeros, "notes": res.notes, "record": RECORD,
            "config": rig_config_json(cfg)}
    label = "SYNTHETIC rig run" if bench.simulated else "rig run"
    try:
        res.analysis = write_rig_run(res.record, cal, out, runner.cycle_protocols,
                                     runner.plate_moves,
                                     extra={"name": f"{label} {cfg.name}", "rig": info})
    except Exception as exc:                     # noqa: BLE001 - the record is kept anyway
        res.analysis_error = str(exc) if isinstance(exc, InputError) else \
            f"{type(exc).__name__}: {exc}"
    info["analysis_error"] = res.analysis_error
    (out / "rig.json").write_text(json.dumps(info, indent=2, default=str))
    return res
