"""The rig's results file, streamed: a PyMeasure results CSV that ``spongemem analyse`` reads.

Header (PyMeasure's ``#Procedure:`` / ``#Parameters:`` / ``#Data:``), then one line of column
names with units, then one row per sample, each written whole and flushed at once (and synced
to disk every ``sync_every`` rows and on close), so a crash or a power cut loses at most the
row being written.  Columns: time (s), plate- and indenter-stage positions (mm), the two
multimeter voltages (V) - named by the calibration's ``[columns]`` so the same calibration
reads them back - and the converted forces (N) and the protocol step, which ``analyse``
ignores.
"""
from __future__ import annotations

import os
from pathlib import Path

from spongemem.data.calibration import Columns

# role -> (unit written, factor from SI)
UNITS = {"time": ("s", 1.0), "plate": ("mm", 1e3), "indenter": ("mm", 1e3),
         "plate_voltage": ("V", 1.0), "indenter_voltage": ("V", 1.0)}
EXTRA = (("plate_force", "Plate force (N)"), ("indenter_force", "Indenter force (N)"),
         ("step", "Step"))


class RecordStream:
    """Append-only writer of one rig record.

    Parameters
    ----------
    path : the file (must not exist).
    columns : column names of the five roles (the calibration's ``[columns]``).
    parameters : ``#Parameters:`` entries (text), e.g. ``{"Sample width": "0.1 m"}``.
    procedure : the ``#Procedure:`` class name.
    """

    def __init__(self, path, columns: Columns, parameters: dict,
                 procedure: str = "spongemem.rig.RigRunner", sync_every: int = 50):
        self.path = Path(path)
        self.roles = list(UNITS)
        head = [f"#Procedure: <{procedure}>", "#Parameters:"]
        head += [f"#\t{k}: {v}" for k, v in parameters.items()] + ["#Data:"]
        names = [f"{getattr(columns, r)} ({UNITS[r][0]})" for r in self.roles]
        names += [n for _, n in EXTRA]
        self.f = open(self.path, "x", encoding="utf-8", newline="\n")
        self.f.write("\n".join(head + [",".join(names)]) + "\n")
        self.rows, self.sync_every = 0, sync_every
        self._flush(sync=True)

    def write(self, sample: dict) -> None:
        """Append one sample ({role: SI value}, plus plate_force, indenter_force, step)."""
        vals = [f"{sample[r] * UNITS[r][1]:.10g}" for r in self.roles]
        vals += [f"{sample['plate_force']:.10g}", f"{sample['indenter_force']:.10g}",
                 str(int(sample["step"]))]
        self.f.write(",".join(vals) + "\n")
        self.rows += 1
        self._flush(sync=self.rows % self.sync_every == 0)

    def _flush(self, sync: bool):
        self.f.flush()
        if sync:
            os.fsync(self.f.fileno())

    def close(self) -> None:
        if not self.f.closed:
            self._flush(sync=True)
            self.f.close()
