"""The rod network: nodes, rods as node chains, welded junctions, per-rod section and material.

A :class:`Network` is pure geometry and topology in SI units. The engine derives its segments
(stretching springs) and hinges (bending springs, inside rods and across junctions) from it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np

from spongemem.errors import InputError
from spongemem.material import Material


@dataclass
class Network:
    """A planar network of rods.

    Attributes
    ----------
    nodes : (N, 2) float array
        Pristine (stress-free) node positions in m; axis 0 is the compression axis, axis 1 up.
    rod_ptr : (R + 1,) int array
        Rod ``k`` is the chain ``rod_nodes[rod_ptr[k]:rod_ptr[k + 1]]`` (>= 2 nodes).
    rod_nodes : int array
        Concatenated node chains.
    rod_radius : (R,) float array
        Radius of each rod in m.
    rod_E, rod_nu, rod_rho, rod_tau : (R,) float arrays
        Young's modulus (Pa), Poisson's ratio, density (kg/m^3), Kelvin-Voigt time (s).
    junction_ptr : (J + 1,) int array
        Junction ``q`` joins the rod ends ``junction_rods[junction_ptr[q]:junction_ptr[q+1]]``.
    junction_rods : int array
        Rod index of each rod end at a junction.
    junction_ends : int array
        0 if that rod starts at the junction, 1 if it ends there.
    junction_node : (J,) int array
        The shared node of each junction.
    width, height : float
        Sample width L0 (plate gap at gamma = 0) and height H0 in m.
    thickness : float
        Out-of-plane layer thickness b in m (default twice the mean rod radius).
    """

    nodes: np.ndarray
    rod_ptr: np.ndarray
    rod_nodes: np.ndarray
    rod_radius: np.ndarray
    rod_E: np.ndarray
    rod_nu: np.ndarray
    rod_rho: np.ndarray
    rod_tau: np.ndarray
    junction_ptr: np.ndarray
    junction_rods: np.ndarray
    junction_ends: np.ndarray
    junction_node: np.ndarray
    width: float
    height: float
    thickness: float
    meta: dict = field(default_factory=dict)

    # ------------------------------------------------------------------ derived views
    @property
    def n_nodes(self) -> int:
        return int(self.nodes.shape[0])

    @property
    def n_rods(self) -> int:
        return int(self.rod_ptr.shape[0] - 1)

    @property
    def n_junctions(self) -> int:
        return int(self.junction_node.shape[0])

    def rod(self, k: int) -> np.ndarray:
        """Node indices of rod ``k`` in chain order."""
        return self.rod_nodes[self.rod_ptr[k]:self.rod_ptr[k + 1]]

    def rod_lengths(self) -> np.ndarray:
        """Pristine arc length of every rod in m."""
        out = np.empty(self.n_rods)
        for k in range(self.n_rods):
            p = self.nodes[self.rod(k)]
            out[k] = np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1))
        return out

    def segments(self) -> np.ndarray:
        """(S, 2) node pairs of all segments, rod by rod (consecutive within a rod)."""
        parts = [np.stack([self.rod(k)[:-1], self.rod(k)[1:]], axis=1) for k in range(self.n_rods)]
        return np.concatenate(parts).astype(np.int64) if parts else np.zeros((0, 2), np.int64)

    def segment_rod(self) -> np.ndarray:
        """Rod index of every segment."""
        counts = np.diff(self.rod_ptr) - 1
        return np.repeat(np.arange(self.n_rods), counts).astype(np.int64)

    def junction_rest_angles(self) -> list[np.ndarray]:
        """For each junction, the rest angles (rad) of its rods' end tangents, pointing away."""
        out = []
        for q in range(self.n_junctions):
            angs = []
            for slot in range(self.junction_ptr[q], self.junction_ptr[q + 1]):
                k, end = self.junction_rods[slot], self.junction_ends[slot]
                chain = self.rod(k)
                a, b = (chain[0], chain[1]) if end == 0 else (chain[-1], chain[-2])
                d = self.nodes[b] - self.nodes[a]
                angs.append(math.atan2(d[1], d[0]))
            out.append(np.array(angs))
        return out

    def with_material(self, material: Material) -> "Network":
        """A copy in which every rod has ``material``."""
        R = self.n_rods
        return Network(self.nodes.copy(), self.rod_ptr.copy(), self.rod_nodes.copy(),
                       self.rod_radius.copy(), np.full(R, material.E), np.full(R, material.nu),
                       np.full(R, material.rho), np.full(R, material.tau), self.junction_ptr.copy(),
                       self.junction_rods.copy(), self.junction_ends.copy(),
                       self.junction_node.copy(), self.width, self.height, self.thickness,
                       dict(self.meta))

    # ------------------------------------------------------------------ files
    _ARRAYS = ("nodes", "rod_ptr", "rod_nodes", "rod_radius", "rod_E", "rod_nu", "rod_rho",
               "rod_tau", "junction_ptr", "junction_rods", "junction_ends", "junction_node")
    _UNITS = {"nodes": "m", "rod_radius": "m", "rod_E": "Pa", "rod_nu": "1", "rod_rho": "kg/m^3",
              "rod_tau": "s"}

    def write(self, group) -> None:
        """Write into an open ``h5py`` group (datasets with SI ``units`` attributes)."""
        for name in self._ARRAYS:
            ds = group.create_dataset(name, data=getattr(self, name))
            ds.attrs["units"] = self._UNITS.get(name, "index")
        group.attrs["width"] = self.width
        group.attrs["height"] = self.height
        group.attrs["thickness"] = self.thickness
        group.attrs["length_units"] = "m"
        for k, v in self.meta.items():
            group.attrs["meta_" + k] = v

    @classmethod
    def read(cls, group) -> "Network":
        """Read a network written by :meth:`write` from an ``h5py`` group."""
        try:
            arrays = {name: np.asarray(group[name][()]) for name in cls._ARRAYS}
            meta = {k[5:]: v for k, v in group.attrs.items() if k.startswith("meta_")}
            return cls(**arrays, width=float(group.attrs["width"]),
                       height=float(group.attrs["height"]),
                       thickness=float(group.attrs["thickness"]), meta=meta)
        except KeyError as exc:
            raise InputError("network", f"results file lacks network entry {exc}") from None
