"""The sweep table: one row per cycle of every finished point (``DIR/table.csv``).

Columns: ``point`` (id), ``seed``, ``grid.<name>`` for each grid axis (the value the grid
set), the cycle keys of CONVENTIONS.md (``index``, ``protocol``, ``gamma``, ``mu``, ``I_c``,
``I_d_force``, ``I_d_surface``, ``dissipated_energy``, ``D``, ``F_max``, ``F_min``; SI) and the
point's compression keys (``gamma_c``, ``plateau_stress``, ``densification_gamma``). A point
without cycles gives one row with empty cycle columns. Empty cells are ``null`` values.
"""
from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path

from spongemem.results.rundir import COMPRESSION_KEYS, CYCLE_KEYS

TABLE = "table.csv"


def grid_column(name: str) -> str:
    return f"grid.{name}"


def columns(grid_names) -> list[str]:
    return ["point", "seed", *[grid_column(n) for n in grid_names], *CYCLE_KEYS,
            *COMPRESSION_KEYS]


def gather(out, manifest: dict) -> list[dict]:
    """Rows of the finished points of ``manifest`` (in grid order), read from their
    ``summary.json``."""
    out = Path(out)
    names = [g["name"] for g in manifest["grid"]]
    rows = []
    for p in manifest["points"]:
        if p["status"] != "done":
            continue
        s = json.loads((out / p["dir"] / "summary.json").read_text())
        head = {"point": p["id"], "seed": p["seed"],
                **{grid_column(n): p["params"][n] for n in names}}
        comp = {k: (s.get("compression") or {}).get(k) for k in COMPRESSION_KEYS}
        for c in s["cycles"] or [{}]:
            rows.append({**head, **{k: c.get(k) for k in CYCLE_KEYS}, **comp})
    return rows


def write_table(path, rows: list[dict], grid_names) -> Path:
    """Write ``rows`` as CSV (atomically); ``None`` and NaN are empty cells."""
    path = Path(path)
    tmp = path.with_suffix(".csv.tmp")
    cols = columns(grid_names)
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in rows:
            w.writerow(["" if _missing(r.get(c)) else (repr(r[c]) if isinstance(r[c], float)
                                                        else r[c]) for c in cols])
    os.replace(tmp, path)
    return path


def _missing(v) -> bool:
    return v is None or (isinstance(v, float) and not math.isfinite(v))


def read_table(path) -> list[dict]:
    """Read a sweep table back: numbers as float (``seed``, ``index`` as int), empty as None."""
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            row = {}
            for k, v in r.items():
                if v == "":
                    row[k] = None
                elif k in ("point", "protocol"):
                    row[k] = v
                elif k in ("seed", "index"):
                    row[k] = int(v)
                else:
                    try:
                        row[k] = float(v)
                    except ValueError:
                        row[k] = v
            rows.append(row)
    return rows
