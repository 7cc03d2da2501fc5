"""Network snapshots for ParaView: one VTU file per snapshot (rods as line cells) and a
``snapshots.pvd`` collection of them in the order they were taken.

The collection's ``timestep`` is the snapshot's number (0, 1, 2, ...): ParaView's time axis
needs distinct, increasing values, and the simulated clock gives neither (each branch of a
run starts again at t = 0 after its reset, and quasi-static moves take no time). The
simulated time (s) is the field ``TimeValue`` of each VTU file.

Per segment (cell data): ``contact_state`` (0 free, 1 sticking, 2 sliding: the worst of its
rod-rod contacts), ``tension`` (axial force, N, positive in tension), ``rod`` (rod index);
per node (point data): ``radius`` (m). Coordinates in m, z = 0.
"""
from __future__ import annotations

from pathlib import Path
from xml.etree import ElementTree

import meshio
import numpy as np


def segment_state(n_segments: int, pairs: np.ndarray, states: np.ndarray) -> np.ndarray:
    """Contact state per segment from the contacting segment pairs and their states."""
    out = np.zeros(n_segments, np.int8)
    if len(pairs):
        for col in (0, 1):
            np.maximum.at(out, pairs[:, col], states.astype(np.int8))
    return out


def segment_tension(x, seg, l0, k) -> np.ndarray:
    """Axial force k (|x_b - x_a| - l0) per segment (N)."""
    d = np.linalg.norm(x[seg[:, 1]] - x[seg[:, 0]], axis=1)
    return k * (d - l0)


class SnapshotWriter:
    """Writes ``snapshots/NNNN_label.vtu`` and keeps ``snapshots/snapshots.pvd`` current."""

    def __init__(self, directory):
        self.dir = Path(directory)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.entries: list[str] = []

    def write(self, label: str, time: float, x, seg, node_r, state, tension, rod) -> Path:
        """Write snapshot ``label`` at simulated ``time`` (s); returns its path."""
        name = f"{len(self.entries):04d}_{label}.vtu"
        pts = np.column_stack([x, np.zeros(len(x))])
        mesh = meshio.Mesh(pts, [("line", np.asarray(seg, np.int64))],
                           point_data={"radius": np.asarray(node_r, float)},
                           cell_data={"contact_state": [np.asarray(state, np.int32)],
                                      "tension": [np.asarray(tension, float)],
                                      "rod": [np.asarray(rod, np.int32)]})
        path = self.dir / name
        mesh.write(path, file_format="vtu", binary=True)
        _add_time(path, float(time))
        self.entries.append(name)
        self._pvd()
        return path

    def adopt(self, directory) -> None:
        """Move the snapshots of another writer's folder (a branch run's, see
        :mod:`spongemem.protocol.branches`) into this one, after its own, renumbered."""
        src = Path(directory)
        pvd = src / "snapshots.pvd"
        if not pvd.is_file():
            return
        for ds in ElementTree.parse(pvd).getroot().iter("DataSet"):
            old = ds.get("file")
            name = f"{len(self.entries):04d}_{old.split('_', 1)[1]}"
            (src / old).replace(self.dir / name)
            self.entries.append(name)
        self._pvd()

    def _pvd(self):
        rows = "\n".join(f'    <DataSet timestep="{k}" file="{n}"/>'
                         for k, n in enumerate(self.entries))
        (self.dir / "snapshots.pvd").write_text(
            '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
            f'  <Collection>\n{rows}\n  </Collection>\n</VTKFile>\n')


def _add_time(path: Path, time: float) -> None:
    """Put ``time`` (s) into the VTU file as the field ``TimeValue`` (meshio writes no field
    data): an ASCII data array at the head of the grid."""
    text = path.read_text()
    field = (f'<FieldData><DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" '
             f'format="ascii">{time:.17g}</DataArray></FieldData>')
    head = text.index("<UnstructuredGrid>") + len("<UnstructuredGrid>")
    path.write_text(text[:head] + field + text[head:])


def snapshot_time(path) -> float:
    """The simulated time (s) of a snapshot written by :class:`SnapshotWriter`."""
    root = ElementTree.parse(path).getroot()
    return float(root.find("./UnstructuredGrid/FieldData/DataArray[@Name='TimeValue']").text)
