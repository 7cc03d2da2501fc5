"""Append-only HDF5 time series with named dimensions and SI units, safe to interrupt.

Every dataset grows along its first dimension and is flushed after each write; the file is
written in SWMR mode (single writer, multiple readers), so a run killed at any point leaves
a file that opens, with every record written before the kill. Rows appended with
``defer=True`` wait in memory (at most ``DEFER_ROWS`` of them) until the next plain write to
any group, :meth:`SeriesFile.flush` or :meth:`SeriesFile.close`: row-wise writes cost about 6 ms a row
in h5py, a tenth of the demo's run time.
"""
from __future__ import annotations

from dataclasses import dataclass
import json
from pathlib import Path

import h5py
import numpy as np


@dataclass(frozen=True)
class Column:
    """One growing dataset: ``tail`` is the shape after the growing dimension, ``dims`` the
    names of all dimensions, ``unit`` an SI unit string ('' for counts and labels)."""

    tail: tuple
    dims: tuple
    unit: str
    description: str
    dtype: str = "f8"


DEFER_ROWS = 256


class SeriesFile:
    """Groups of growing columns in one HDF5 file.

    Parameters
    ----------
    path : path of the file (created, overwriting).
    groups : {group: {name: Column}}; each group grows along its own first dimension.
    coords : {dimension: (values, unit)} fixed coordinates (e.g. the profile bins x in m).
    attrs : root attributes (JSON-serialisable values are stored as JSON strings).
    """

    def __init__(self, path, groups: dict, coords: dict, attrs: dict):
        self.path = Path(path)
        self.f = h5py.File(self.path, "w", libver="latest")
        for k, v in attrs.items():
            self.f.attrs[k] = v if isinstance(v, (str, int, float)) else json.dumps(v)
        scales = {}
        for dim, (values, unit) in coords.items():
            values = np.asarray(values)
            if values.dtype.kind in "UO":
                d = self.f.create_dataset(dim, data=values.astype(object),
                                          dtype=h5py.string_dtype())
            else:
                d = self.f.create_dataset(dim, data=values)
            d.attrs["units"] = unit
            d.make_scale(dim)
            scales[dim] = d
        self.groups = groups
        self.n = {g: 0 for g in groups}          # rows, deferred ones included
        self._deferred = {g: [] for g in groups}
        for g, cols in groups.items():
            grp = self.f.create_group(g)
            for name, c in cols.items():
                dt = h5py.string_dtype() if c.dtype == "str" else c.dtype
                d = grp.create_dataset(name, shape=(0, *c.tail), maxshape=(None, *c.tail),
                                       dtype=dt, chunks=(256, *c.tail) if c.tail else (256,))
                d.attrs["units"] = c.unit
                d.attrs["description"] = c.description
                d.attrs["dimensions"] = ",".join(c.dims)
                for k, dim in enumerate(c.dims):
                    if dim in scales:
                        d.dims[k].attach_scale(scales[dim])
        self.f.swmr_mode = True

    def append(self, group: str, row: dict, defer: bool = False) -> None:
        """Append one row (a value for every column of ``group``) and flush; with ``defer``
        the row waits in memory (see the module docstring)."""
        if defer:
            self._deferred[group].append({name: np.array(row[name]) for name in self.groups[group]})
            self.n[group] += 1
            if len(self._deferred[group]) >= DEFER_ROWS:
                self.flush(group)
            return
        self.flush()
        self._write(group, {name: np.asarray(row[name])[None] for name in self.groups[group]}, 1)

    def extend(self, group: str, columns: dict) -> None:
        """Append many rows at once (``columns``: {name: array with the rows along axis 0},
        every column of ``group``) and flush once; far faster than row-wise :meth:`append`
        for long measured records."""
        lengths = {len(columns[name]) for name in self.groups[group]}
        if len(lengths) != 1:
            raise ValueError(f"{group}: columns of unequal length {sorted(lengths)}")
        self.flush()
        self._write(group, columns, lengths.pop())

    def flush(self, group: str | None = None) -> None:
        """Write the deferred rows of ``group`` (default: of every group)."""
        for g in (self.groups if group is None else [group]):
            rows = self._deferred[g]
            if rows:
                self._deferred[g] = []
                self.n[g] -= len(rows)
                self._write(g, {name: np.stack([r[name] for r in rows])
                                for name in self.groups[g]}, len(rows))

    def group(self, name: str):
        """The h5py group ``name``, its deferred rows written first."""
        self.flush(name)
        return self.f[name]

    def _write(self, group, columns, m):
        grp = self.f[group]
        k = self.n[group]
        for name, c in self.groups[group].items():
            d = grp[name]
            d.resize(k + m, axis=0)
            # h5py writes variable-length strings from objects, not from numpy's unicode
            d[k:k + m] = np.asarray(columns[name], dtype=object) if c.dtype == "str" \
                else columns[name]
        self.n[group] = k + m
        self.f.flush()

    def close(self, final_attrs: dict | None = None) -> None:
        """Close; ``final_attrs`` are written after leaving SWMR mode (attributes cannot be
        written while readers may be attached)."""
        if self.f.id.valid:
            self.flush()
            self.f.close()
        if final_attrs:
            with h5py.File(self.path, "a") as f:
                for k, v in final_attrs.items():
                    f.attrs[k] = v if isinstance(v, (str, int, float)) else json.dumps(v)


def read_group(path, group: str) -> dict:
    """All columns of ``group`` as numpy arrays (strings decoded)."""
    with h5py.File(path, "r", libver="latest", swmr=True) as f:
        out = {}
        for name, d in f[group].items():
            a = d[()]
            if d.dtype.kind == "O":
                a = np.array([s.decode() if isinstance(s, bytes) else s for s in a], dtype=object)
            out[name] = a
        return out


def read_attrs(path) -> dict:
    """Root attributes, JSON strings decoded where they parse."""
    with h5py.File(path, "r", libver="latest", swmr=True) as f:
        out = {}
        for k, v in f.attrs.items():
            if isinstance(v, bytes):
                v = v.decode()
            if isinstance(v, str):
                try:
                    v = json.loads(v)
                except ValueError:
                    pass
            out[k] = v
        return out


def read_coord(path, name: str) -> np.ndarray:
    with h5py.File(path, "r", libver="latest", swmr=True) as f:
        return f[name][()]
