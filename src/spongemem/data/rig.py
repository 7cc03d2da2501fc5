"""Read (and write) the rig's records: plain CSV with a column mapping, or PyMeasure results.

A record has five columns (names from :class:`~spongemem.data.calibration.Columns`):
time (s), plate-stage position (m), indenter-stage position (m, vertical), and the two
force-sensor voltages (V).  A header may carry units, ``Time (s)``, ``Plate position (mm)``;
values are converted to SI, and an unknown unit or one of the wrong kind is an error.

PyMeasure writes (``pymeasure.experiment.results``)::

    #Procedure: <module.ClassName>
    #Parameters:
    #\tSample width: 0.1 m
    #Data:
    Time (s),Plate position (mm),...
    0.0,0.0,...

Its parameters (and a ``#Metadata:`` block, written by newer versions) are parsed into
:attr:`RigRecord.parameters`.  Plain CSV may start with ``#`` comment lines, which are kept.

Everything is validated while reading, before anything is written anywhere: a missing column,
a non-numeric or NaN value (line and column named), a row with the wrong number of fields, a
file cut off mid-line (no final newline), time that does not increase (line named).
Line numbers are those of the file, counting from 1.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from spongemem.data.calibration import ROLES, Columns, split_unit, unit_factor
from spongemem.errors import InputError

_NAN_TEXT = {"", "nan", "-nan", "+nan", "na", "n/a", "none", "null"}


@dataclass
class RigRecord:
    """One raw rig record in SI units (s, m, m, V, V), one entry per sample."""

    time: np.ndarray
    plate: np.ndarray
    indenter: np.ndarray
    plate_voltage: np.ndarray
    indenter_voltage: np.ndarray
    lines: np.ndarray                      # file line number of each sample (for messages)
    source: str = ""
    format: str = "csv"
    headers: dict = field(default_factory=dict)     # role -> header text as in the file
    parameters: dict = field(default_factory=dict)  # PyMeasure parameters/metadata (text)
    procedure: str | None = None
    comments: list = field(default_factory=list)

    @property
    def synthetic(self) -> bool:
        """True when the file says it was generated (see :mod:`spongemem.data.synthetic`)."""
        text = " ".join(self.comments) + " " + " ".join(f"{k} {v}" for k, v in self.parameters.items())
        return "SYNTHETIC" in text.upper()


def detect_format(text: str) -> str:
    head = text.lstrip("\ufeff")[:4096]
    return "pymeasure" if head.startswith(("#Procedure:", "#Parameters:")) else "csv"


def _parse_header(comments: list[str], name: str):
    """PyMeasure header -> (procedure, {parameter: text}); ``comments`` without the '#'."""
    procedure, params, block, seen = None, {}, None, set()
    for c in comments:
        s = c.strip()
        if s.startswith("Procedure:"):
            procedure = s[len("Procedure:"):].strip().strip("<>")
        elif s in ("Parameters:", "Metadata:", "Data:"):
            block = s[:-1]
            seen.add(block)
        elif block in ("Parameters", "Metadata") and ":" in s:
            key, _, value = s.partition(":")
            params[key.strip()] = value.strip()
    if "Parameters" not in seen:
        raise InputError(name, "not a PyMeasure results file (no '#Parameters:' header)")
    return procedure, params


def read_record(path, columns: Columns | None = None, fmt: str = "auto") -> RigRecord:
    """Read and validate a rig record.

    Parameters
    ----------
    path : the data file.
    columns : names of the five columns (defaults of :class:`Columns` if None).
    fmt : ``"csv"``, ``"pymeasure"`` or ``"auto"`` (PyMeasure when the file starts with its
        ``#Procedure:`` / ``#Parameters:`` header).

    Raises
    ------
    InputError
        One line naming the file, the line and/or the column at fault.
    """
    columns = columns or Columns()
    p = Path(path)
    name = p.name
    if fmt not in ("csv", "pymeasure", "auto"):
        raise InputError("format", f"must be csv, pymeasure or auto, not '{fmt}'")
    if not p.is_file():
        raise InputError("data", f"no such file: {p}")
    try:
        text = p.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(name, f"not a UTF-8 text file ({exc.reason} at byte {exc.start})") from None
    if not text.strip():
        raise InputError(name, "the file is empty")
    if fmt == "auto":
        fmt = detect_format(text)
    raw = text.split("\n")
    if raw[-1] != "":
        # every writer (PyMeasure included) ends a row with a newline: a missing one means
        # the acquisition stopped mid-line, and the last value may be truncated
        raise InputError(f"{name} line {len(raw)}", "the file ends mid-line (cut off?); a "
                         "complete record ends with a newline")
    raw = [ln.rstrip("\r") for ln in raw[:-1]]
    k = 0
    comments = []
    while k < len(raw) and (raw[k].startswith("#") or not raw[k].strip()):
        if raw[k].startswith("#"):
            comments.append(raw[k][1:])
        k += 1
    procedure, params = _parse_header(comments, name) if fmt == "pymeasure" else (None, {})
    if k == len(raw):
        raise InputError(name, "no column header line")
    header = [h.strip() for h in next(csv.reader([raw[k]]))]
    header_line = k + 1
    index, factors, headers = {}, {}, {}
    bare = [split_unit(h)[0].casefold() for h in header]
    for h, b in zip(header, bare):
        if bare.count(b) > 1:
            raise InputError(f"{name} column '{h}'", "appears more than once")
    for role, dim in ROLES.items():
        want = split_unit(getattr(columns, role))[0].casefold()
        if want not in bare:
            raise InputError(f"{name} column '{getattr(columns, role)}'",
                             f"missing ({role}); the file has: {', '.join(header)}")
        q = bare.index(want)
        index[role], headers[role] = q, header[q]
        factors[role] = unit_factor(split_unit(header[q])[1], dim, f"{name} column '{header[q]}'")
    values = {role: [] for role in ROLES}
    lines = []
    ncol = len(header)
    for ln, line in enumerate(raw[k + 1:], start=header_line + 1):
        if not line.strip() or line.startswith("#"):
            continue
        fields = next(csv.reader([line]))
        if len(fields) != ncol:
            raise InputError(f"{name} line {ln}", f"{len(fields)} fields, expected {ncol} "
                             "(a row cut off or a stray delimiter)")
        for role, q in index.items():
            t = fields[q].strip()
            where = f"{name} line {ln}, column '{header[q]}'"
            if t.casefold() in _NAN_TEXT:
                raise InputError(where, f"missing value ('{t}')" if t else "missing value")
            try:
                v = float(t)
            except ValueError:
                raise InputError(where, f"not a number: '{t}'") from None
            if not math.isfinite(v):
                raise InputError(where, f"value is {t} (NaN or infinite)")
            values[role].append(v)
        lines.append(ln)
    if len(lines) < 2:
        raise InputError(name, f"{len(lines)} data rows; a record needs at least 2")
    arr = {role: np.asarray(v, float) * factors[role] for role, v in values.items()}
    lines = np.asarray(lines)
    dt = np.diff(arr["time"])
    bad = np.nonzero(~(dt > 0))[0]
    if bad.size:
        q = int(bad[0]) + 1
        raise InputError(f"{name} line {lines[q]}", f"time {values['time'][q]:g} is not after "
                         f"the previous row's {values['time'][q - 1]:g} (time must increase)")
    return RigRecord(**arr, lines=lines, source=str(p), format=fmt, headers=headers,
                     parameters=params, procedure=procedure, comments=comments)


# ------------------------------------------------------------------------------- writing
_TO_UNIT = {"s": 1.0, "ms": 1e3, "m": 1.0, "mm": 1e3, "um": 1e6, "V": 1.0, "mV": 1e3}


def _table(data: dict, columns: Columns, units: dict) -> list[str]:
    roles = list(ROLES)
    head = [f"{getattr(columns, r)} ({units[r]})" for r in roles]
    cols = [np.asarray(data[r], float) * _TO_UNIT[units[r]] for r in roles]
    rows = [",".join(head)]
    rows += [",".join(f"{c[i]:.10g}" for c in cols) for i in range(len(cols[0]))]
    return rows


_DEFAULT_UNITS = {"time": "s", "plate": "mm", "indenter": "mm", "plate_voltage": "V",
                  "indenter_voltage": "V"}


def write_csv(path, data: dict, columns: Columns | None = None, units: dict | None = None,
              comments=()) -> Path:
    """Write ``data`` ({role: SI array}) as plain CSV with units in the header; ``comments``
    become leading ``#`` lines."""
    columns, units = columns or Columns(), {**_DEFAULT_UNITS, **(units or {})}
    lines = [f"# {c}" for c in comments] + _table(data, columns, units)
    Path(path).write_text("\n".join(lines) + "\n")
    return Path(path)


def write_pymeasure(path, data: dict, parameters: dict, columns: Columns | None = None,
                    units: dict | None = None, procedure: str = "rig.IndentationProcedure") -> Path:
    """Write ``data`` as a PyMeasure results file (its ``#Procedure/#Parameters/#Data`` header)."""
    columns, units = columns or Columns(), {**_DEFAULT_UNITS, **(units or {})}
    head = [f"#Procedure: <{procedure}>", "#Parameters:"]
    head += [f"#\t{k}: {v}" for k, v in parameters.items()] + ["#Data:"]
    Path(path).write_text("\n".join(head + _table(data, columns, units)) + "\n")
    return Path(path)
