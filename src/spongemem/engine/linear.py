"""Linearised statics: the tangent stiffness matrix of a simulation and small-strain solves.

The stiffness K = -df/dx (N/m) is built column-group by column-group from central differences
of the force kernel itself, with a distance-2 colouring of the node interaction graph so that
only a few dozen force evaluations are needed whatever the network size. Tangential springs
of sticking contacts are included (they see the perturbation as a displacement).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from spongemem.engine.kernels import compute_forces


def _interaction_graph(sim) -> sp.csr_matrix:
    md = sim.model
    rows, cols = [], []
    for a, b in md.seg:
        rows += [a, b]
        cols += [b, a]
    for a, b, c in md.hinge:
        rows += [a, b, a, c, b, c]
        cols += [b, a, c, a, c, b]
    pairs, _, _ = sim.neighbors.pairs_in_contact()
    for i, j in pairs:
        for p in md.seg[i]:
            for q in md.seg[j]:
                rows += [p, q]
                cols += [q, p]
    N = md.n_nodes
    g = sp.coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(N, N)).tocsr()
    return (g + sp.identity(N, format="csr")).astype(bool).astype(np.int8)


def _colour(adj: sp.csr_matrix) -> np.ndarray:
    """Greedy distance-2 colouring: nodes of one colour share no neighbour."""
    two = (adj @ adj).tocsr()
    N = adj.shape[0]
    colour = -np.ones(N, np.int64)
    for n in range(N):
        nb = two.indices[two.indptr[n]:two.indptr[n + 1]]
        used = set(colour[nb][colour[nb] >= 0].tolist())
        c = 0
        while c in used:
            c += 1
        colour[n] = c
    return colour


def forces_at(sim, x: np.ndarray) -> np.ndarray:
    """Forces (N) at positions ``x`` (m) from the current state, at rest, without changing the
    simulation (contact history and statistics are copied)."""
    pl, mu_pl, ind, mu_in = sim._pack()
    args = list(sim._args(pl, mu_pl, ind, mu_in))
    nl = sim.neighbors
    for k, arr in enumerate(args):
        if arr is nl.xi or arr is nl.st or arr is nl.row or arr is sim.hist_pl or arr is sim.hst_pl \
                or arr is sim.hist_in or arr is sim.hst_in or arr is sim.stats_raw \
                or arr is sim.hist_inn or arr is sim.hst_inn \
                or arr is sim.fbuf:
            args[k] = arr.copy()
    f = np.zeros_like(x)
    compute_forces(x, sim.x, np.zeros_like(x), 0.0, f, *args)
    return f


def stiffness_matrix(sim, eps: float | None = None) -> sp.csr_matrix:
    """Tangent stiffness K = -df/dx (2N x 2N, N/m; DOF 2n + d is node n, axis d)."""
    adj = _interaction_graph(sim)
    colour = _colour(adj)
    N = sim.model.n_nodes
    h = eps if eps is not None else 1e-6 * float(sim.model.seg_l0.min())
    rows, cols, vals = [], [], []
    for c in range(colour.max() + 1):
        nodes = np.nonzero(colour == c)[0]
        for d in range(2):
            xp = sim.x.copy()
            xm = sim.x.copy()
            xp[nodes, d] += h
            xm[nodes, d] -= h
            df = -(forces_at(sim, xp) - forces_at(sim, xm)) / (2 * h)
            for j in nodes:
                nb = adj.indices[adj.indptr[j]:adj.indptr[j + 1]]
                for dd in range(2):
                    rows.append(2 * nb + dd)
                    cols.append(np.full(len(nb), 2 * j + d))
                    vals.append(df[nb, dd])
    K = sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(2 * N, 2 * N)).tocsr()
    return K


def solve_displacements(K: sp.csr_matrix, prescribed: dict[int, float]) -> tuple[np.ndarray, np.ndarray]:
    """Solve K u = f_ext with f_ext = 0 on free DOFs and u given on ``prescribed`` DOFs (m).

    Returns (u, reactions): displacements (2N,) in m and the external forces (2N,) in N needed
    on the prescribed DOFs.
    """
    n = K.shape[0]
    fixed = np.array(sorted(prescribed), np.int64)
    free = np.setdiff1d(np.arange(n), fixed)
    up = np.array([prescribed[i] for i in fixed])
    u = np.zeros(n)
    u[fixed] = up
    Kff = K[free][:, free]
    rhs = -K[free][:, fixed] @ up
    u[free] = spla.spsolve(Kff.tocsc(), rhs)
    return u, K @ u
