"""Quasi-static relaxation: FIRE preconditioned by a sparse factorisation of the stiffness.

The soft bending modes of a rod network are many orders of magnitude softer than the stretching
of its short segments, so any explicit relaxation (damped dynamics, FIRE, dynamic relaxation
with diagonal masses) needs a number of force evaluations that grows with the ratio of the
sample size to the segment length. Here FIRE runs on the preconditioned force ``a = P^-1 f``
(as in Packwood et al., J. Chem. Phys. 144, 164109, 2016), with ``P`` a positive definite
approximation of the stiffness at the current state, assembled element by element and factorised
by SuperLU (scipy): stretching (with its geometric part where the segment is in tension),
bending (Gauss-Newton part), and every rod-rod or body contact closer than its contact distance
plus a margin, normal and, where friction can stick, tangential. With ``P`` equal to the
stiffness every mode has unit frequency in the fictitious time, so the relaxation needs tens of
evaluations instead of thousands; ``P`` is refreshed when a node has moved by half the margin
(contacts may have opened or closed) or when FIRE keeps stepping uphill.

What the relaxation preserves is what :mod:`spongemem.engine.relax` describes: only the end
state is physical, forces are taken at rest, the tangential springs see the true increments of
relative displacement along the relaxation path, and bodies hold still.
"""
from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from spongemem.engine.contact import indenter_probe, indenter_slots, punch_offset
from spongemem.engine.geometry import point_seg_offset
from spongemem.engine.integrate import DONE, MAXITER, REBUILD, _book, fire_adapt, residual
from spongemem.engine.jit import kernel
from spongemem.engine.kernels import CP_KN, CP_KT, CP_MUS, compute_forces, hinge_gradient
from spongemem.engine.neighbors import NB_DC, NB_KN
from spongemem.engine.relax import _sync2

# FIRE 2.0 parameters in preconditioned fictitious time (unit frequency when P = K)
FIRE_PRE = {"dt0": 0.2, "dtmax": 1.5, "dtmin": 1e-3, "nmin": 3.0, "finc": 1.1, "fdec": 0.5,
            "alpha0": 0.1, "falpha": 0.99}
# relative diagonal shift: keeps P definite where a body-free mode has no stiffness
SHIFT = 1e-8
# block return code: P should be rebuilt
REFRESH = 4
# FIRE steps uphill this many times on one P: refresh it
UPHILL_REFRESH = 3
# no halving of the residual in this many iterations: the relaxation has stalled
STALL_ITER = 500
STALL_GAIN = 0.5
# a stall with a residual above this many tolerances hands over to FIRE from the start
RESTART = 100.0
# FIRE after a stall (the hand-over and the restart) gives up when it is this many tolerances
# off equilibrium and its best residual has not halved over the last CHATTER_ITER iterations:
# it chatters on a crease of the contact energy (a frictionless packing beside a junction,
# session 14) or in a jammed packing, and 10 k more iterations leave it where it is
CHATTER = 1000.0
CHATTER_ITER = 2000
# a refresh for moved nodes waits this many iterations per unit of fill per degree of freedom
PAYBACK = 1.0
# largest move of a node in one iteration, in units of the smallest rod radius
MAX_STEP = 0.1
# contacts closer than their contact distance plus this fraction of the mass skin enter P:
# a wider margin makes nodes that are about to touch needlessly stiff
MARGIN = 0.3


@kernel(inline="always")
def _put(rows, cols, vals, k, i, j, v):
    if k >= rows.shape[0]:     # the capacity is an upper bound: reaching it is a bug
        raise IndexError("stiffness_triplets: triplet buffer full")
    rows[k] = i
    cols[k] = j
    vals[k] = v
    return k + 1


@kernel()
def _outer(rows, cols, vals, k, nodes, w, nx, ny, s):
    """Add s (w (x) n)(w (x) n)^T over the nodes ``nodes`` with weights ``w``."""
    for p in range(nodes.shape[0]):
        for q in range(nodes.shape[0]):
            c = s * w[p] * w[q]
            ip, iq = 2 * nodes[p], 2 * nodes[q]
            k = _put(rows, cols, vals, k, ip, iq, c * nx * nx)
            k = _put(rows, cols, vals, k, ip, iq + 1, c * nx * ny)
            k = _put(rows, cols, vals, k, ip + 1, iq, c * ny * nx)
            k = _put(rows, cols, vals, k, ip + 1, iq + 1, c * ny * ny)
    return k


@kernel()
def stiffness_triplets(x, margin, cp, pl_mu, ind_mu, seg, seg_k, seg_l0, hinge, h_k, nb_ptr,
                       nb_j, nb_p, seg_r, seg_E, node_r, node_E, pl, ind):
    """COO triplets (rows, cols, values in N/m) of a positive semi-definite approximation of the
    stiffness at ``x``: see the module docstring. Degrees of freedom are ``2 node + axis``."""
    N, S, H = x.shape[0], seg.shape[0], hinge.shape[0]
    E = nb_j.shape[0]
    P, K = pl.shape[0], ind.shape[0]
    # at most: 2 x 16 per segment (axial, and across it when taut), 36 per hinge, 2 x 36 per
    # contact entry, 2 x 4 per node and plane, 2 x 16 per segment and slot (2) and 2 x 4 per
    # node of each indenter; the contact part alone once left no room for taut segments
    cap = 32 * S + 36 * H + 2 * 36 * E + 2 * 4 * N * P + 2 * K * (32 * S + 4 * N) + 2 * N
    rows = np.empty(cap, np.int64)
    cols = np.empty(cap, np.int64)
    vals = np.empty(cap)
    k = np.int64(0)
    two = np.empty(2, np.int64)
    three = np.empty(3, np.int64)
    w2 = np.empty(2)        # a segment's ends: stretching (1, -1)
    wt = np.empty(2)        # a point at t along a segment: (1 - t, t)
    w3 = np.empty(3)
    w2[0], w2[1] = 1.0, -1.0
    one = np.empty(1, np.int64)
    w1 = np.ones(1)
    for q in range(S):
        a, b = seg[q, 0], seg[q, 1]
        dx, dy = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1]
        L = math.sqrt(dx * dx + dy * dy)
        ux, uy = dx / L, dy / L
        two[0], two[1] = a, b
        k = _outer(rows, cols, vals, k, two, w2, ux, uy, seg_k[q])
        T = seg_k[q] * (L - seg_l0[q])
        if T > 0.0:       # geometric stiffness of a taut segment, across it
            k = _outer(rows, cols, vals, k, two, w2, -uy, ux, T / L)
    for q in range(H):
        a, b, c = hinge[q, 0], hinge[q, 1], hinge[q, 2]
        gax, gay, gbx, gby, gcx, gcy = hinge_gradient(x[b, 0] - x[a, 0], x[b, 1] - x[a, 1],
                                                      x[c, 0] - x[b, 0], x[c, 1] - x[b, 1])
        g = (gax, gay, gbx, gby, gcx, gcy)
        nd = (a, a, b, b, c, c)
        for p in range(6):
            for r in range(6):
                k = _put(rows, cols, vals, k, 2 * nd[p] + p % 2, 2 * nd[r] + r % 2,
                         h_k[q] * g[p] * g[r])
    kt = cp[CP_KT]
    for n in range(N):
        for e in range(nb_ptr[n], nb_ptr[n + 1]):
            j = nb_j[e]
            c, d = seg[j, 0], seg[j, 1]
            t, dx, dy = point_seg_offset(x[n, 0], x[n, 1], x[c, 0], x[c, 1], x[d, 0], x[d, 1])
            lim = abs(nb_p[e, NB_DC]) + margin
            dd = dx * dx + dy * dy
            if dd >= lim * lim or dd <= 0.0:
                continue
            r = math.sqrt(dd)
            three[0], three[1], three[2] = n, c, d
            w3[0], w3[1], w3[2] = 1.0, -(1.0 - t), -t
            kn = nb_p[e, NB_KN]
            k = _outer(rows, cols, vals, k, three, w3, dx / r, dy / r, kn)
            if cp[CP_MUS] > 0.0:
                k = _outer(rows, cols, vals, k, three, w3, -dy / r, dx / r, kt * kn)
    for n in range(N):
        kw = 2.0 * cp[CP_KN] * node_E[n]
        one[0] = n
        for p in range(P):
            gap = (x[n, 0] - pl[p, 0]) * pl[p, 2] + (x[n, 1] - pl[p, 1]) * pl[p, 3]
            if gap < node_r[n] + margin:
                k = _outer(rows, cols, vals, k, one, w1, pl[p, 2], pl[p, 3], kw)
                if pl_mu[p, 0] > 0.0:
                    k = _outer(rows, cols, vals, k, one, w1, -pl[p, 3], pl[p, 2], kt * kw)
    for kk in range(K):
        fric = ind_mu[kk, 0] > 0.0
        for i in range(S):
            a, b = seg[i, 0], seg[i, 1]
            for slot in range(indenter_slots(ind, kk)):
                px, py, rad = indenter_probe(ind, kk, slot, seg_r[i])
                t, dx, dy = point_seg_offset(px, py, x[a, 0], x[a, 1], x[b, 0], x[b, 1])
                nx, ny = -dx, -dy
                dist = math.sqrt(nx * nx + ny * ny)
                if dist >= rad + margin or dist <= 0.0:
                    continue
                two[0], two[1] = a, b
                wt[0], wt[1] = 1.0 - t, t
                kn = 2.0 * cp[CP_KN] * seg_E[i]
                k = _outer(rows, cols, vals, k, two, wt, nx / dist, ny / dist, kn)
                if fric:
                    k = _outer(rows, cols, vals, k, two, wt, -ny / dist, nx / dist, kt * kn)
        if ind[kk, 0] != 1.0:
            continue
        for n in range(N):
            nx, ny = punch_offset(x[n, 0], x[n, 1], ind, kk)
            dist = math.sqrt(nx * nx + ny * ny)
            if dist >= node_r[n] + margin or dist <= 0.0:
                continue
            one[0] = n
            kn = 2.0 * cp[CP_KN] * node_E[n]
            k = _outer(rows, cols, vals, k, one, w1, nx / dist, ny / dist, kn)
            if fric:
                k = _outer(rows, cols, vals, k, one, w1, -ny / dist, nx / dist, kt * kn)
    return rows[:k], cols[:k], vals[:k]


class Preconditioner:
    """``P^-1`` over the free degrees of freedom of a simulation: SuperLU factors of ``P``
    (``Pr P Pc = L U``) as plain arrays, so that :func:`fire_pre_block` solves in numba."""

    def __init__(self, free: np.ndarray):
        self.idx = np.flatnonzero(free.ravel())
        self.factors = None
        self.factorisations = 0
        self.payback = 0
        self.work = np.zeros(self.idx.size)

    def refresh(self, rows, cols, vals, ndof):
        # the free DOFs' block summed straight into sorted CSC: slicing a full matrix and
        # letting scipy sum the duplicates (about 60 triplets per unknown) cost as much as
        # the factorisation
        pos = np.full(ndof, -1, np.int64)
        pos[self.idx] = np.arange(self.idx.size)
        n = self.idx.size
        indptr, indices, data = _free_csc(rows, cols, vals, pos, n, SHIFT)
        A = sp.csc_matrix((data, indices, indptr), shape=(n, n))
        A.has_sorted_indices = True
        A.has_canonical_format = True
        # P is symmetric and definite: minimum degree on its pattern with diagonal pivots
        # only keeps the ordering's fill (38-62 nonzeros per unknown on honeycombs of 1.6 k
        # to 16 k nodes, half of minimum degree on A^T A with pivoting)
        lu = splu(A, permc_spec="MMD_AT_PLUS_A",
                  options={"SymmetricMode": True, "DiagPivotThresh": 0.0})
        L, U = lu.L, lu.U
        Lp, Li, Lx = L.indptr.astype(np.int64), L.indices.astype(np.int64), L.data.copy()
        Up, Ui, Ux = U.indptr.astype(np.int64), U.indices.astype(np.int64), U.data.copy()
        # lu_solve needs each column's diagonal first in L and last in U, nothing more
        _diagonal_to(Lp, Li, Lx, True)
        _diagonal_to(Up, Ui, Ux, False)
        self.factors = (lu.perm_r.astype(np.int64), lu.perm_c.astype(np.int64),
                        Lp, Li, Lx, Up, Ui, Ux)
        self.factorisations += 1
        # iterations a factorisation costs, from its fill (deterministic, unlike a timing)
        self.payback = int(PAYBACK * (L.nnz + U.nnz) / max(1, self.idx.size))


@kernel()
def _free_csc(rows, cols, vals, pos, n, shift):
    """CSC arrays (indptr, sorted row indices, summed values) of the block of the triplets
    ``(rows, cols, vals)`` over the DOFs with ``pos >= 0`` (renumbered ``pos``; zero
    triplets skipped, so the pattern is that of the nonzero elements), plus
    ``shift`` x the largest diagonal on every diagonal and 1 on a diagonal nothing reaches."""
    cnt = np.zeros(n + 1, np.int64)
    for q in range(rows.shape[0]):
        if vals[q] != 0.0 and pos[rows[q]] >= 0 and pos[cols[q]] >= 0:
            cnt[pos[cols[q]] + 1] += 1
    for j in range(n):
        cnt[j + 1] += cnt[j] + 1          # + 1: room for the diagonal in every column
    start = cnt.copy()
    ri = np.empty(cnt[n], np.int64)
    rv = np.empty(cnt[n])
    fill = start[:n].copy()
    for j in range(n):                    # the diagonal first, so that it always exists
        ri[fill[j]], rv[fill[j]] = j, 0.0
        fill[j] += 1
    for q in range(rows.shape[0]):        # bucketed by column, in input order
        r, c = pos[rows[q]], pos[cols[q]]
        if vals[q] != 0.0 and r >= 0 and c >= 0:
            ri[fill[c]], rv[fill[c]] = r, vals[q]
            fill[c] += 1
    slot = np.full(n, -1, np.int64)
    indptr = np.zeros(n + 1, np.int64)
    indices = np.empty(cnt[n], np.int64)
    data = np.empty(cnt[n])
    diag = np.empty(n, np.int64)
    k, dmax = 0, 0.0
    for j in range(n):
        k0 = k
        for q in range(start[j], start[j + 1]):
            r = ri[q]
            if slot[r] < k0:
                slot[r] = k
                indices[k], data[k] = r, 0.0
                k += 1
            data[slot[r]] += rv[q]
        for q in range(k0 + 1, k):        # insertion sort: a column has tens of entries
            r, v = indices[q], data[q]
            p = q - 1
            while p >= k0 and indices[p] > r:
                indices[p + 1], data[p + 1] = indices[p], data[p]
                p -= 1
            indices[p + 1], data[p + 1] = r, v
        for q in range(k0, k):
            slot[indices[q]] = q
        indptr[j + 1] = k
        diag[j] = slot[j]
        dmax = max(dmax, data[diag[j]])
    s = shift * dmax if n else 1.0
    for j in range(n):
        q = diag[j]
        data[q] += (1.0 if data[q] <= 0.0 else 0.0) + s
    return indptr, indices[:k].copy(), data[:k].copy()


@kernel()
def _diagonal_to(p, ind, val, first):
    """Swap each CSC column's diagonal entry to its first (``first``) or last slot, in place;
    raises if a column has none (a singular factor)."""
    for j in range(p.shape[0] - 1):
        lo, hi = p[j], p[j + 1]
        dest = lo if first else hi - 1
        q = lo
        while q < hi and ind[q] != j:
            q += 1
        if q == hi:
            raise ValueError("triangular factor without a diagonal entry")
        ind[q], ind[dest] = ind[dest], ind[q]
        val[q], val[dest] = val[dest], val[q]


@kernel()
def lu_solve(f, out, idx, z, perm_r, perm_c, Lp, Li, Lx, Up, Ui, Ux):
    """out = P^-1 f from the factors of ``Pr P Pc = L U`` (CSC, sorted rows), over the degrees
    of freedom ``idx`` of the (N, 2) arrays f and out."""
    n = idx.shape[0]
    for i in range(n):
        k = idx[i]
        z[perm_r[i]] = f[k // 2, k % 2]
    for j in range(n):            # L, lower triangular, diagonal first in each column
        zj = z[j] / Lx[Lp[j]]
        z[j] = zj
        for q in range(Lp[j] + 1, Lp[j + 1]):
            z[Li[q]] -= Lx[q] * zj
    for j in range(n - 1, -1, -1):   # U, upper triangular, diagonal last in each column
        zj = z[j] / Ux[Up[j + 1] - 1]
        z[j] = zj
        for q in range(Up[j], Up[j + 1] - 1):
            z[Ui[q]] -= Ux[q] * zj
    out[:, :] = 0.0
    for i in range(n):
        k = idx[i]
        out[k // 2, k % 2] = z[perm_c[i]]


@kernel()
def fire_pre_block(nmax, fs, ftol, x, xp, v, f, free, x_build, half_skin, acc, a, x_mass,
                   margin, vzero, idx, z, perm_r, perm_c, Lp, Li, Lx, Up, Ui, Ux,
                   fbuf, frange, stats, m, m_grav, gvec, fext, node_r, node_E, eta,
                   seg, seg_l0, seg_k, seg_c, seg_r, seg_E, seg_m, seg_next, seg_rod, deg, owner,
                   hinge, h_th0, h_k, h_c, nb_ptr, nb_j, nb_p, nb_row, x0, hist_xi, hist_st, cp,
                   pl, pl_mu, hist_pl, hst_pl, ind, ind_mu, hist_in, hst_in, hist_inn, hst_inn):
    """FIRE 2.0 on the preconditioned force ``a = P^-1 f`` (m) with the forces taken at rest,
    for up to ``nmax`` iterations. ``fs`` = [dt, alpha, n_positive, dt_max, dt_min, n_min,
    f_inc, f_dec, alpha0, f_alpha, uphill_count, moved, max_step, since, payback] is the
    persistent state: ``moved`` is set when a node has moved by half of ``margin`` (m) since
    ``x_mass``, the state ``P`` was built at; ``max_step`` (m) caps any node's move in one
    iteration; ``since`` counts the iterations on this ``P``. Returns (evaluations, code) as
    the other blocks do, and REFRESH when ``P`` should be rebuilt: after ``UPHILL_REFRESH``
    uphill steps on it, or when a node has moved and ``payback`` iterations have passed."""
    N = x.shape[0]
    dt, alpha, npos, dtmax, dtmin = fs[0], fs[1], fs[2], fs[3], fs[4]
    nmin, finc, fdec, alpha0, falpha = fs[5], fs[6], fs[7], fs[8], fs[9]
    hm2 = 0.25 * margin * margin
    for it in range(nmax):
        if residual(f, free) < ftol:
            fs[0], fs[1], fs[2] = dt, alpha, npos
            return it, DONE
        if fs[10] >= UPHILL_REFRESH or (fs[11] > 0.0 and fs[13] >= fs[14]):
            fs[0], fs[1], fs[2] = dt, alpha, npos
            return it, REFRESH
        lu_solve(f, a, idx, z, perm_r, perm_c, Lp, Li, Lx, Up, Ui, Ux)
        dt, alpha, npos, up = fire_adapt(x, v, f, free, dt, alpha, npos, nmin, finc, fdec,
                                         dtmax, dtmin, alpha0, falpha, 0.0)
        if up:
            fs[10] += 1.0
        vn2 = 0.0
        an2 = 0.0
        for n in range(N):
            for d in range(2):
                if free[n, d]:
                    v[n, d] += dt * a[n, d]
                    vn2 += v[n, d] * v[n, d]
                    an2 += a[n, d] * a[n, d]
        if an2 > 0.0:
            sc = alpha * math.sqrt(vn2 / an2)
            step2 = 0.0
            for n in range(N):
                for d in range(2):
                    if free[n, d]:
                        v[n, d] = (1.0 - alpha) * v[n, d] + sc * a[n, d]
                step2 = max(step2, v[n, 0] * v[n, 0] + v[n, 1] * v[n, 1])
            # no node moves more than ``max_step`` in one iteration: a soft mode must not
            # carry a rod through a neighbour that P does not know is near
            step = dt * math.sqrt(step2)
            cut = fs[12] / step if step > fs[12] else 1.0
            for n in range(N):
                for d in range(2):
                    if free[n, d]:
                        v[n, d] *= cut
                        x[n, d] += dt * v[n, d]
        compute_forces(x, xp, vzero, 0.0, f, fbuf, frange, stats, m, m_grav, gvec, fext, node_r,
                       node_E, 0.0, seg, seg_l0, seg_k, seg_c, seg_r, seg_E, seg_m, seg_next,
                       seg_rod, deg, owner, hinge, h_th0, h_k, h_c, nb_ptr, nb_j, nb_p,
                       nb_row, x0, hist_xi, hist_st, cp, pl, pl_mu, hist_pl, hst_pl, ind, ind_mu, hist_in,
                       hst_in, hist_inn, hst_inn)
        fs[13] += 1.0
        code = _book(stats, pl, ind, acc)
        d1, d2 = _sync2(x, xp, x_build, x_mass)
        if d2 > hm2:
            fs[11] = 1.0
        if code == DONE and d1 > half_skin * half_skin:
            code = REBUILD
        if code != DONE:
            fs[0], fs[1], fs[2] = dt, alpha, npos
            return it + 1, code
    fs[0], fs[1], fs[2] = dt, alpha, npos
    return nmax, MAXITER
