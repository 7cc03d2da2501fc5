"""Verlet list of candidate node-segment contacts from a cell list, O(N) per rebuild.

Contact in 2D is node-against-rod (see :func:`~spongemem.engine.contact.node_rod_contacts`), so
the list is kept per node: row n holds every segment j that node n can touch before the next
rebuild, sorted by j so that the pieces of one rod are contiguous. A segment enters the row when
its distance to n is below the pair's contact distance plus the skin; segments containing n, and
the rod neighbours of n's owner segment (held apart by bending, not contact), never do.

The list is rebuilt when a node has moved more than half the skin since the last build (then the
distance of any node-segment pair changed by less than the skin, and no pair can have come into
contact unseen). Tangential contact history lives on the list entries and is carried over,
entry by entry, to the new list. Per-entry contact constants (contact distance, normal stiffness
and dashpots) are computed once per build.
"""
from __future__ import annotations

import math

import numpy as np
from numba import prange

from spongemem.engine.geometry import END_WINDOW, end_flat, point_seg_offset
from spongemem.engine.jit import kernel

# columns of the per-entry constants; NB_DC holds the sum of the radii, negative for pairs
# whose pristine distance may cut it (see _cand_dc)
NB_DC, NB_KN, NB_GN, NB_GT = range(4)
# columns of the per-node row data: the node's position at the build (m), the row's smallest
# clearance then (m; -inf where an entry holds tangential history), the largest squared
# distance (m^2) the node has been from there since (kept by the force kernels)
NB_XB, NB_YB, NB_GAP, NB_D2 = range(4)
# the clearance is taken this fraction of the contact distance short (rounding)
GAP_ROUND = 1e-9
# rest_distance is the sum of the radii wherever rest d0 >= 1.1 cap (its blend ends there):
# pairs whose pristine distance keeps clear of that, with a margin, are never cut
CUT_BLEND = 1.2
# samples along a segment of the clearance of a pair with a cut contact distance
REST_SAMPLES = 8


@kernel()
def _cells(x, seg, seg_r, skin):
    """Cell list of segment midpoints; a cell is wide enough that every segment a node can
    touch within the skin has its midpoint in the node's 3 x 3 block of cells."""
    S = seg.shape[0]
    mid = np.empty((S, 2))
    hl = np.empty(S)
    hmax = 0.0
    rmax = 0.0
    for i in range(S):
        a, b = seg[i, 0], seg[i, 1]
        mid[i, 0] = 0.5 * (x[a, 0] + x[b, 0])
        mid[i, 1] = 0.5 * (x[a, 1] + x[b, 1])
        hl[i] = 0.5 * math.sqrt((x[b, 0] - x[a, 0]) ** 2 + (x[b, 1] - x[a, 1]) ** 2)
        hmax = max(hmax, hl[i])
        rmax = max(rmax, seg_r[i])
    cell = hmax + 2.0 * rmax + skin
    lo0, lo1 = mid[:, 0].min(), mid[:, 1].min()
    hi0, hi1 = mid[:, 0].max(), mid[:, 1].max()
    nc0 = int((hi0 - lo0) / cell) + 1
    nc1 = int((hi1 - lo1) / cell) + 1
    while nc0 * nc1 > 4 * S + 16:      # a blown-up configuration must not allocate a huge grid
        cell *= 2.0
        nc0 = int((hi0 - lo0) / cell) + 1
        nc1 = int((hi1 - lo1) / cell) + 1
    cid = np.empty(S, np.int64)
    count = np.zeros(nc0 * nc1 + 1, np.int64)
    for i in range(S):
        c0 = int((mid[i, 0] - lo0) / cell)
        c1 = int((mid[i, 1] - lo1) / cell)
        cid[i] = c0 * nc1 + c1
        count[cid[i] + 1] += 1
    start = np.cumsum(count)
    order = np.empty(S, np.int64)
    fill = start[:-1].copy()
    for i in range(S):
        order[fill[cid[i]]] = i
        fill[cid[i]] += 1
    return mid, hl, cell, lo0, lo1, nc0, nc1, start, order


@kernel(inline="always")
def _cand_dc(x0, seg, seg_r, seg_rod, n, i, j, rest):
    """Largest contact distance (m) of node n (owner segment i) against segment j, negative
    where the pair's pristine distance may cut it somewhere along j (then
    :func:`~spongemem.engine.contact.rest_distance` gives the distance; the kernels skip
    that for every other pair), or 0 if the pair is never a contact candidate."""
    c, d = seg[j, 0], seg[j, 1]
    if n == c or n == d:
        return 0.0
    if seg_rod[i] == seg_rod[j] and abs(i - j) == 1:
        return 0.0
    cap = seg_r[i] + seg_r[j]
    _, dx, dy = point_seg_offset(x0[n, 0], x0[n, 1], x0[c, 0], x0[c, 1], x0[d, 0], x0[d, 1])
    if rest * math.sqrt(dx * dx + dy * dy) < CUT_BLEND * cap:
        return -cap
    return cap


@kernel(parallel=True)
def _scan(x, x0, seg, seg_r, seg_rod, owner, skin, rest, mid, hl, cell, lo0, lo1, nc0, nc1, start,
          order, ptr, out_j, out_dc, fill):
    N = x.shape[0]
    for n in prange(N):
        i = owner[n]
        k = ptr[n] if fill else 0
        if i >= 0:
            c0 = min(max(int((x[n, 0] - lo0) / cell), -1), nc0)
            c1 = min(max(int((x[n, 1] - lo1) / cell), -1), nc1)
            for e0 in range(max(c0 - 1, 0), min(c0 + 2, nc0)):
                for e1 in range(max(c1 - 1, 0), min(c1 + 2, nc1)):
                    cc = e0 * nc1 + e1
                    for q in range(start[cc], start[cc + 1]):
                        j = order[q]
                        rr = seg_r[i] + seg_r[j] + skin
                        mx, my = x[n, 0] - mid[j, 0], x[n, 1] - mid[j, 1]
                        if mx * mx + my * my >= (rr + hl[j]) ** 2:
                            continue
                        c, d = seg[j, 0], seg[j, 1]
                        _, dx, dy = point_seg_offset(x[n, 0], x[n, 1], x[c, 0], x[c, 1],
                                                     x[d, 0], x[d, 1])
                        if dx * dx + dy * dy >= rr * rr:
                            continue
                        dc = _cand_dc(x0, seg, seg_r, seg_rod, n, i, j, rest)
                        if dc == 0.0 or dx * dx + dy * dy >= (abs(dc) + skin) ** 2:
                            continue
                        if fill:
                            out_j[k] = j
                            out_dc[k] = dc
                        k += 1
        if not fill:
            ptr[n + 1] = k
        else:                       # insertion sort of the (short) row by segment index
            for u in range(ptr[n] + 1, k):
                jj, dd = out_j[u], out_dc[u]
                w = u - 1
                while w >= ptr[n] and out_j[w] > jj:
                    out_j[w + 1] = out_j[w]
                    out_dc[w + 1] = out_dc[w]
                    w -= 1
                out_j[w + 1] = jj
                out_dc[w + 1] = dd


@kernel(parallel=True)
def _constants(ptr, nb_j, nb_p, owner, seg_E, seg_m, kfac, ktr, zeta):
    for n in prange(ptr.shape[0] - 1):
        i = owner[n]
        for e in range(ptr[n], ptr[n + 1]):
            j = nb_j[e]
            Eeff = 2.0 * seg_E[i] * seg_E[j] / (seg_E[i] + seg_E[j])
            kn = kfac * Eeff
            meff = seg_m[i] * seg_m[j] / (seg_m[i] + seg_m[j])
            nb_p[e, NB_KN] = kn
            nb_p[e, NB_GN] = 2.0 * zeta * math.sqrt(kn * meff)
            nb_p[e, NB_GT] = 2.0 * zeta * math.sqrt(ktr * kn * meff)


@kernel(inline="always")
def _rest_clearance(x, x0, n, c, d, rest):
    """A lower bound (m) over t in [0, 1] of |x_n - s(t)| - rest d0(S(t)), with s(t) the point at
    t of segment c-d, d0 the pristine distance to n and S the material point's parameter
    (:func:`~spongemem.engine.geometry.end_flat`): the clearance of a pair whose contact
    distance is cut by the pristine one (it is at most rest d0(S(t)), see
    :func:`~spongemem.engine.contact.rest_distance`). The first term changes by at most
    |d - c| per unit t, the second by at most rest |d0 - c0| / (1 - END_WINDOW) (the largest
    slope of S), so their difference by L; sampled at REST_SAMPLES + 1 points, the minimum is
    the least sample less L / (2 samples)."""
    ux, uy = x[n, 0] - x[c, 0], x[n, 1] - x[c, 1]
    wx, wy = x[d, 0] - x[c, 0], x[d, 1] - x[c, 1]
    ax, ay = x0[n, 0] - x0[c, 0], x0[n, 1] - x0[c, 1]
    bx, by = x0[d, 0] - x0[c, 0], x0[d, 1] - x0[c, 1]
    g = np.inf
    for k in range(REST_SAMPLES + 1):
        t = k / REST_SAMPLES
        sm = end_flat(t)[0]
        h = math.sqrt((ux - t * wx) ** 2 + (uy - t * wy) ** 2) \
            - rest * math.sqrt((ax - sm * bx) ** 2 + (ay - sm * by) ** 2)
        g = min(g, h)
    L = math.sqrt(wx * wx + wy * wy) + rest * math.sqrt(bx * bx + by * by) / (1.0 - END_WINDOW)
    return g - L / (2.0 * REST_SAMPLES)


@kernel(parallel=True)
def _rows(x, x0, seg, ptr, nb_j, nb_p, stt, rest, row):
    for n in prange(ptr.shape[0] - 1):
        row[n, NB_XB] = x[n, 0]
        row[n, NB_YB] = x[n, 1]
        row[n, NB_D2] = 0.0
        g = np.inf
        for e in range(ptr[n], ptr[n + 1]):
            if stt[e] != 0:
                g = -np.inf
                break
            c, d = seg[nb_j[e], 0], seg[nb_j[e], 1]
            _, dx, dy = point_seg_offset(x[n, 0], x[n, 1], x[c, 0], x[c, 1], x[d, 0], x[d, 1])
            dc = abs(nb_p[e, NB_DC])
            ge = math.sqrt(dx * dx + dy * dy) - (1.0 + GAP_ROUND) * dc
            if nb_p[e, NB_DC] < 0.0:
                # the contact distance is also at most rest d0(t): most such pairs (rods
                # beside a junction, the rod's own farther segments on thick rods) sit well
                # inside the sum of the radii, and the first bound alone never clears them
                ge = max(ge, _rest_clearance(x, x0, n, c, d, rest) - GAP_ROUND * dc)
            g = min(g, ge)
        row[n, NB_GAP] = g


@kernel(parallel=True)
def _carry(optr, oj, oxi, ost, ptr, nb_j, xi, stt):
    for n in prange(ptr.shape[0] - 1):
        q = optr[n]
        q1 = optr[n + 1]
        for e in range(ptr[n], ptr[n + 1]):   # both rows are sorted: merge
            j = nb_j[e]
            while q < q1 and oj[q] < j:
                q += 1
            if q < q1 and oj[q] == j:
                xi[e] = oxi[q]
                stt[e] = ost[q]
            else:
                xi[e] = 0.0
                stt[e] = 0


class NeighborList:
    """Candidate node-segment contacts with per-entry contact constants and tangential history.

    Parameters
    ----------
    seg, seg_r, seg_rod : ndarray
        Segments (node pairs), their radii (m) and rods.
    owner : ndarray
        For each node the one segment whose rod-neighbours it never contacts (-1: none).
    x0 : ndarray
        Pristine node positions (m).
    skin : float
        Verlet skin in m.
    seg_E, seg_m : ndarray
        Young's modulus (Pa) and mass (kg) of each segment.
    cp : ndarray
        Contact parameters (see :mod:`spongemem.engine.contact`): k_n = cp[0] * E_eff (N/m),
        k_t / k_n, damping ratio.
    """

    def __init__(self, seg, seg_r, seg_rod, owner, x0, skin, seg_E, seg_m, cp):
        self.seg, self.seg_r, self.seg_rod, self.owner, self.x0 = seg, seg_r, seg_rod, owner, x0
        self.seg_E, self.seg_m, self.cp = seg_E, seg_m, cp
        self.skin = float(skin)
        N = x0.shape[0]
        self.ptr = np.zeros(N + 1, np.int64)
        self.j = np.zeros(0, np.int64)
        self.p = np.zeros((0, 4))        # contact distance (m), k_n (N/m), g_n, g_t (N s/m)
        self.xi = np.zeros(0)            # tangential spring of each entry, m
        self.st = np.zeros(0, np.int8)   # 0 open, 1 stick, 2 slide
        self.row = np.zeros((N, 4))      # per node: see NB_XB ... NB_D2
        self.x_build = None
        self.body_build = np.zeros((0, 2))
        self.builds = 0

    @property
    def dc(self) -> np.ndarray:
        """Largest contact distance of each entry (m): the sum of the radii."""
        return np.abs(self.p[:, NB_DC])

    def build(self, x, bodies=None):
        """Rebuild from positions ``x`` (m), carrying tangential history over. ``bodies``
        (B, 2) are the positions (m) of bodies whose candidate lists follow this one."""
        N = x.shape[0]
        mid, hl, cell, lo0, lo1, nc0, nc1, start, order = _cells(x, self.seg, self.seg_r,
                                                                 self.skin)
        ptr = np.zeros(N + 1, np.int64)
        from spongemem.engine.contact import CP_REST
        args = (x, self.x0, self.seg, self.seg_r, self.seg_rod, self.owner, self.skin,
                float(self.cp[CP_REST]), mid, hl, cell, lo0, lo1, nc0, nc1, start, order)
        _scan(*args, ptr, np.zeros(0, np.int64), np.zeros(0), False)
        ptr = np.cumsum(ptr)
        nb_j = np.empty(ptr[-1], np.int64)
        nb_p = np.empty((ptr[-1], 4))
        dc = np.empty(ptr[-1])
        _scan(*args, ptr, nb_j, dc, True)
        nb_p[:, NB_DC] = dc
        _constants(ptr, nb_j, nb_p, self.owner, self.seg_E, self.seg_m, float(self.cp[0]),
                   float(self.cp[1]), float(self.cp[2]))
        xi = np.empty(len(nb_j))
        stt = np.empty(len(nb_j), np.int8)
        _carry(self.ptr, self.j, self.xi, self.st, ptr, nb_j, xi, stt)
        self.ptr, self.j, self.p, self.xi, self.st = ptr, nb_j, nb_p, xi, stt
        self.row = np.empty((N, 4))
        _rows(x, self.x0, self.seg, ptr, nb_j, nb_p, stt, float(self.cp[CP_REST]), self.row)
        self.x_build = x.copy()
        if bodies is not None:
            self.body_build = np.array(bodies, float).reshape(-1, 2)
        self.builds += 1

    def pairs_in_contact(self):
        """Segment pairs (i, j) in contact, with the state (1 stick, 2 slide) and tangential
        spring (m) of each of their contacts (one row per node-segment contact; i is the owner
        segment of the node)."""
        rows = np.repeat(self.owner[:len(self.ptr) - 1], np.diff(self.ptr))
        e = np.nonzero(self.st > 0)[0]
        return np.stack([rows[e], self.j[e]], 1), self.st[e], self.xi[e]
