"""Minimal indenter depth paths (m) for the reduced models; the protocol layer lives elsewhere."""
from __future__ import annotations

import numpy as np

from spongemem.errors import require


def cycle(I_c: float, step: float, start: float = 0.0) -> np.ndarray:
    """Depths of one cycle ``start -> I_c -> 0`` sampled every ``step`` (m), end points included."""
    require(step > 0, "step", "must be > 0 m")
    require(I_c > start >= 0, "I_c", "must exceed the start depth")
    n_up = max(int(np.ceil((I_c - start) / step)), 1)
    n_dn = max(int(np.ceil(I_c / step)), 1)
    up = np.linspace(start, I_c, n_up + 1)[1:]
    down = np.linspace(I_c, 0.0, n_dn + 1)[1:]
    return np.concatenate([up, down])


def p2_path(I_c_list, step: float) -> np.ndarray:
    """P2 depth history: ``0 -> I_c^1 -> 0 -> I_c^2 -> 0 ...`` (m) with no erase; starts at 0."""
    I_c = np.asarray(I_c_list, dtype=float)
    require(I_c.size > 0 and np.all(I_c > 0), "I_c_list", "must be positive depths in m")
    return np.concatenate([[0.0]] + [cycle(float(c), step) for c in I_c])


def p1_paths(I_c_list, step: float) -> list[np.ndarray]:
    """P1: one separate path per cycle; call ``model.force(path, reset=True)`` on each (erase)."""
    return [np.concatenate([[0.0], cycle(float(c), step)]) for c in np.asarray(I_c_list, float)]


def cycle_slices(depth_path) -> list[slice]:
    """Slices of a path, one per cycle, each from a return to zero depth (or the start) to the next."""
    path = np.asarray(depth_path, dtype=float)
    zeros = np.nonzero(path <= 0.0)[0]
    # a cycle starts at the last zero before an indentation
    starts = [z for i, z in enumerate(zeros) if z + 1 < path.size and path[z + 1] > 0]
    ends = starts[1:] + [path.size - 1]
    return [slice(s, e + 1) for s, e in zip(starts, ends)]


def cycle_observables(depth, force) -> list[dict]:
    """Per-cycle I_c (m), I_d_force (m, first F <= 0 on withdrawal) and loop area (J)."""
    depth, force = np.asarray(depth, float), np.asarray(force, float)
    out = []
    for sl in cycle_slices(depth):
        I, F = depth[sl], force[sl]
        j = int(np.argmax(I))
        area = float(np.sum(0.5 * (F[1:] + F[:-1]) * np.diff(I)))
        back = np.nonzero(F[j:] <= 0.0)[0]
        I_d = float(I[j + back[0]]) if back.size else 0.0
        if back.size and back[0] > 0:       # interpolate the zero crossing for a smooth I_d
            a, b = j + back[0] - 1, j + back[0]
            if F[a] > 0 >= F[b]:
                I_d = float(I[a] + (I[b] - I[a]) * F[a] / (F[a] - F[b]))
        out.append({"I_c": float(I[j]), "I_d_force": I_d, "dissipated_energy": area})
    return out
