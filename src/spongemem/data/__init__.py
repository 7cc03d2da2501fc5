"""Measured rig data: import, calibration, processing into a run directory.

* :mod:`~spongemem.data.calibration` - the calibration/mapping TOML (pydantic, strict).
* :mod:`~spongemem.data.rig` - plain CSV and PyMeasure records, validated on reading.
* :mod:`~spongemem.data.process` - forces, strain, depth zero, cycles, observables.
* :mod:`~spongemem.data.output` - the run directory (same layout as a simulated run).
* :mod:`~spongemem.data.synthetic` - SYNTHETIC records from reduced models (tests, examples).
"""
from spongemem.data.calibration import RigConfig, load_calibration, parse_rig_config
from spongemem.data.process import Analysis, analyse_record
from spongemem.data.rig import RigRecord, read_record


def analyse_file(data, calibration, fmt: str = "auto", overrides: dict | None = None):
    """Read, validate and process a rig record; writes nothing.

    Returns (record, config, analysis) for :func:`spongemem.data.output.write_run`.
    """
    cfg = load_calibration(calibration, overrides)
    rec = read_record(data, cfg.columns, fmt)
    return rec, cfg, analyse_record(rec, cfg)


__all__ = ["Analysis", "RigConfig", "RigRecord", "analyse_file", "analyse_record",
           "load_calibration", "parse_rig_config", "read_record"]
