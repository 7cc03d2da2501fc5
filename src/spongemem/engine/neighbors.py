"""Verlet list of candidate segment pairs from a cell list, O(N) per rebuild.

Rows are full (every candidate j of segment i, both ways) and sorted by j.

The list is rebuilt when a node has moved more than half the skin since the last build (then no
pair can have come into contact unseen). Tangential contact history lives on the list entries
and is carried over, pair by pair, to the new list.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from spongemem.engine.geometry import point_seg_param


@njit(cache=True)
def _dist(x, seg, i, j):
    """Distance of segments i and j over the nodes of each not shared with the other (in 2D
    the distance of non-crossing segments is attained at such an endpoint)."""
    best = 1e300
    i = np.int64(i)
    j = np.int64(j)
    for side in range(2):
        p, q = (i, j) if side == 0 else (j, i)
        c, d = seg[q, 0], seg[q, 1]
        for k in range(2):
            n = seg[p, k]
            if n == c or n == d:
                continue
            t = point_seg_param(x[n, 0], x[n, 1], x[c, 0], x[c, 1], x[d, 0], x[d, 1])
            dx = x[n, 0] - x[c, 0] - t * (x[d, 0] - x[c, 0])
            dy = x[n, 1] - x[c, 1] - t * (x[d, 1] - x[c, 1])
            dd = math.sqrt(dx * dx + dy * dy)
            if dd < best:
                best = dd
    return best


@njit(cache=True)
def _cells(x, seg, bound, skin):
    S = seg.shape[0]
    mid = np.empty((S, 2))
    rmax = 0.0
    for i in range(S):
        a, b = seg[i, 0], seg[i, 1]
        mid[i, 0] = 0.5 * (x[a, 0] + x[b, 0])
        mid[i, 1] = 0.5 * (x[a, 1] + x[b, 1])
        hl = 0.5 * math.sqrt((x[b, 0] - x[a, 0]) ** 2 + (x[b, 1] - x[a, 1]) ** 2) + bound[i]
        bound[i] = hl
        if hl > rmax:
            rmax = hl
    cell = 2.0 * rmax + skin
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
    return mid, cell, lo0, lo1, nc0, nc1, start, order


@njit(parallel=True, cache=True)
def _scan(x, seg, mid, bound, skin, cell, lo0, lo1, nc0, nc1, start, order, ptr, out_j, fill):
    S = seg.shape[0]
    for i in prange(S):
        c0 = int((mid[i, 0] - lo0) / cell)
        c1 = int((mid[i, 1] - lo1) / cell)
        k = ptr[i] if fill else 0
        for d0 in range(-1, 2):
            e0 = c0 + d0
            if e0 < 0 or e0 >= nc0:
                continue
            for d1 in range(-1, 2):
                e1 = c1 + d1
                if e1 < 0 or e1 >= nc1:
                    continue
                cc = e0 * nc1 + e1
                for q in range(start[cc], start[cc + 1]):
                    j = order[q]
                    if j == i:
                        continue
                    dx, dy = mid[i, 0] - mid[j, 0], mid[i, 1] - mid[j, 1]
                    rr = bound[i] + bound[j] + skin
                    if dx * dx + dy * dy > rr * rr:
                        continue
                    if fill:
                        out_j[k] = j
                    k += 1
        if not fill:
            ptr[i + 1] = k


@njit(parallel=True, cache=True)
def _finish(x, x0, seg, seg_r, seg_rod, ptr, nb_j, nb_dc, keep, rest_frac):
    S = seg.shape[0]
    for i in prange(S):
        for e in range(ptr[i], ptr[i + 1]):
            j = nb_j[e]
            # bonded neighbours inside a rod are held apart by bending, not by contact
            keep[e] = not (seg_rod[i] == seg_rod[j] and abs(i - j) == 1)
            dc = seg_r[i] + seg_r[j]
            # pairs that touch in the pristine network (near junctions) repel only once they
            # come closer than rest_frac of their pristine distance
            d0 = _dist(x0, seg, i, j)
            if rest_frac * d0 < dc:
                dc = rest_frac * d0
            nb_dc[e] = dc


@njit(cache=True)
def _compact(ptr, nb_j, nb_dc, keep):
    S = ptr.shape[0] - 1
    nptr = np.zeros(S + 1, np.int64)
    k = 0
    for i in range(S):
        for e in range(ptr[i], ptr[i + 1]):
            if keep[e]:
                nb_j[k] = nb_j[e]
                nb_dc[k] = nb_dc[e]
                k += 1
        nptr[i + 1] = k
    return nptr, nb_j[:k].copy(), nb_dc[:k].copy()


@njit(parallel=True, cache=True)
def _sort_rows(ptr, nb_j, nb_dc):
    """Sort each row by segment index, so that pieces of one rod are contiguous."""
    for i in prange(ptr.shape[0] - 1):
        a, b = ptr[i], ptr[i + 1]
        o = np.argsort(nb_j[a:b])
        nb_j[a:b] = nb_j[a:b][o]
        nb_dc[a:b] = nb_dc[a:b][o]


@njit(parallel=True, cache=True)
def _carry(optr, oj, oxi, ost, ptr, nb_j, xi, stt):
    S = ptr.shape[0] - 1
    for i in prange(S):
        for e in range(ptr[i], ptr[i + 1]):
            j = nb_j[e]
            xi[e, :] = 0.0
            stt[e, :] = 0
            for q in range(optr[i], optr[i + 1]):
                if oj[q] == j:
                    xi[e, :] = oxi[q, :]
                    stt[e, :] = ost[q, :]
                    break


class NeighborList:
    """Candidate rod-rod contact pairs with per-pair contact distance and tangential history.

    Parameters
    ----------
    skin : float
        Verlet skin in m.
    rest_frac : float
        Fraction of the pristine distance below which pairs touching in the pristine state repel.
    """

    def __init__(self, seg, seg_r, seg_rod, x0, skin, rest_frac=0.9):
        self.seg, self.seg_r, self.seg_rod, self.x0 = seg, seg_r, seg_rod, x0
        self.skin = float(skin)
        self.rest_frac = float(rest_frac)
        S = seg.shape[0]
        self.ptr = np.zeros(S + 1, np.int64)
        self.j = np.zeros(0, np.int64)
        self.dc = np.zeros(0)
        self.xi = np.zeros((0, 2))       # tangential spring of the owner's two nodes, m
        self.st = np.zeros((0, 2), np.int8)
        self.x_build = None
        self.builds = 0

    def build(self, x):
        """Rebuild from positions ``x`` (m), carrying tangential history over."""
        S = self.seg.shape[0]
        bound = self.seg_r.copy()
        mid, cell, lo0, lo1, nc0, nc1, start, order = _cells(x, self.seg, bound, self.skin)
        ptr = np.zeros(S + 1, np.int64)
        _scan(x, self.seg, mid, bound, self.skin, cell, lo0, lo1, nc0, nc1, start, order, ptr,
              np.zeros(0, np.int64), False)
        ptr = np.cumsum(ptr)
        nb_j = np.empty(ptr[-1], np.int64)
        _scan(x, self.seg, mid, bound, self.skin, cell, lo0, lo1, nc0, nc1, start, order, ptr,
              nb_j, True)
        nb_dc = np.empty(len(nb_j))
        keep = np.empty(len(nb_j), np.bool_)
        _finish(x, self.x0, self.seg, self.seg_r, self.seg_rod, ptr, nb_j, nb_dc, keep,
                self.rest_frac)
        ptr, nb_j, nb_dc = _compact(ptr, nb_j, nb_dc, keep)
        _sort_rows(ptr, nb_j, nb_dc)
        xi = np.empty((len(nb_j), 2))
        stt = np.empty((len(nb_j), 2), np.int8)
        _carry(self.ptr, self.j, self.xi, self.st, ptr, nb_j, xi, stt)
        self.ptr, self.j, self.dc, self.xi, self.st = ptr, nb_j, nb_dc, xi, stt
        self.x_build = x.copy()
        self.builds += 1

    def pairs_in_contact(self):
        """Segment pairs (i, j) in contact, with the state (1 stick, 2 slide) and tangential
        spring (m) of each of their contacts (one row per node-segment contact)."""
        rows = np.repeat(np.arange(len(self.ptr) - 1), np.diff(self.ptr))
        e, slot = np.nonzero(self.st > 0)
        return np.stack([rows[e], self.j[e]], 1), self.st[e, slot], self.xi[e, slot]
