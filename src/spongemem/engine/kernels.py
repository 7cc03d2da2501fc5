"""Force kernels: stretching, bending (inside rods and across welded junctions), Kelvin-Voigt
viscosity, rod-rod capsule contact and contact with rigid bodies, in one parallel pass.

Work is split into ``C`` contiguous chunks (one per thread) of segments, hinges and nodes. One
chunk adds into the force array itself; of several, each adds into its own buffer
``fbuf[c]`` over only the range of nodes it writes, so that no two threads write the same node
and little data moves between their caches; a node pass then sums the buffers and adds
gravity, applied forces and numerical damping. The integrators fuse that node pass with their
position and velocity updates (:func:`element_forces` + their own node loop);
:func:`compute_forces` is the plain two-pass evaluation. Loops run over unsigned indices where
they can: numba tests every array access by a signed index it cannot prove non-negative for
wraparound, and that test cost a quarter of the stretching and bending loops. Every kernel
works on plain arrays in SI units.
"""
from __future__ import annotations

import math

import numpy as np
from numba import prange

from spongemem.engine.contact import (BODY0, CP_GUARD, CP_KN, CP_KT, CP_MUK, CP_MUS,  # noqa: F401
                                      CP_ZETA, D_FRIC, D_VISC, E_BEND, E_CN, E_CT, E_GRAV,
                                      E_STRETCH, GUARD_I, GUARD_J, MAX_OVL, MIN_DRATIO, N_CONT,
                                      N_SLIDE, N_STICK, _indenters, _planes, contact_law,
                                      node_rod_contacts)
from spongemem.engine.jit import kernel
from spongemem.engine.neighbors import NB_D2, NB_XB, NB_YB

# hinges per tile of the bending loop (its buffers stay in L1)
TILE = 128
# Cephes atan coefficients (S. L. Moshier), relative error about 1e-16 for |t| <= 0.66
_P0, _P1, _P2, _P3, _P4 = (-8.750608600031904122785e-1, -1.615753718733365076637e1,
                           -7.500855792314704667340e1, -1.228866684490136173410e2,
                           -6.485021904942025371773e1)
_Q0, _Q1, _Q2, _Q3, _Q4 = (2.485846490142306297962e1, 1.650270098316988542046e2,
                           4.328810604912902668951e2, 4.853903996359136964868e2,
                           1.945506571482613964425e2)


@kernel(inline="always")
def atan2_branchless(y, x):
    """atan2(y, x) in rad, within 5e-16 of ``math.atan2`` over the whole circle, without
    branches or calls (so that a loop of it vectorises): octant reduction to |u| <= tan(pi/8)
    and the Cephes rational for atan(u). Returns +pi for y = +-0, x < 0: a turning angle
    never wraps there (see :func:`_bend`)."""
    ax, ay = abs(x), abs(y)
    swap = ay > ax
    mn = ax if swap else ay
    mx = ay if swap else ax
    red = mn > 0.41421356237309503 * mx        # tan(pi/8)
    u = (mn - mx if red else mn) / (mn + mx if red else mx)
    z = u * u
    p = (((_P0 * z + _P1) * z + _P2) * z + _P3) * z + _P4
    q = ((((z + _Q0) * z + _Q1) * z + _Q2) * z + _Q3) * z + _Q4
    r = u + u * (z * p / q) + (0.7853981633974483 if red else 0.0)
    r = 1.5707963267948966 - r if swap else r
    r = math.pi - r if x < 0.0 else r
    return -r if y < 0.0 else r


@kernel(inline="always")
def hinge_gradient(e1x, e1y, e2x, e2y):
    """d(theta)/dx of the three nodes a, b, c of a hinge with edges e1 = b - a, e2 = c - b
    (1/m): (gax, gay, gbx, gby, gcx, gcy), from perp(e) = (-e_y, e_x)."""
    i1 = 1.0 / (e1x * e1x + e1y * e1y)
    i2 = 1.0 / (e2x * e2x + e2y * e2y)
    gax, gay = -e1y * i1, e1x * i1
    gcx, gcy = -e2y * i2, e2x * i2
    return gax, gay, -gax - gcx, -gay - gcy, gcx, gcy


@kernel()
def _stretch(x, v, seg, l0, k, c, fb, lo, hi, st, dt):
    es = 0.0
    dv = 0.0
    for q in range(np.uint64(lo), np.uint64(hi)):
        a, b = np.uint64(seg[q, 0]), np.uint64(seg[q, 1])
        dx, dy = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1]
        L = math.sqrt(dx * dx + dy * dy)
        ux, uy = dx / L, dy / L
        ext = L - l0[q]
        T = k[q] * ext
        if c[q] != 0.0:     # most runs are elastic: no velocity gather
            rate = (v[b, 0] - v[a, 0]) * ux + (v[b, 1] - v[a, 1]) * uy
            T += c[q] * rate
            dv += c[q] * rate * rate
        fb[a, 0] += T * ux
        fb[a, 1] += T * uy
        fb[b, 0] -= T * ux
        fb[b, 1] -= T * uy
        es += 0.5 * k[q] * ext * ext
    st[E_STRETCH] += es
    st[D_VISC] += dv * dt


@kernel()
def _bend(x, v, hinge, th0, kb, cb, fb, lo, hi, st, dt):
    # Per tile of hinges: gather the edges, compute the angles and gradients in a plain loop
    # over contiguous arrays (LLVM vectorises it; with the gathers in it, it does not, and
    # this loop ran 1.6x slower), scatter the moments. th0 holds (cos, sin) of each rest
    # turning angle.
    eb = 0.0
    dv = 0.0
    e1x, e1y = np.empty(TILE), np.empty(TILE)
    e2x, e2y = np.empty(TILE), np.empty(TILE)
    cs, sn = np.empty(TILE), np.empty(TILE)
    dth = np.empty(TILE)
    ga0, ga1 = np.empty(TILE), np.empty(TILE)
    gc0, gc1 = np.empty(TILE), np.empty(TILE)
    for t0 in range(lo, hi, TILE):
        m = min(TILE, hi - t0)
        for k in range(m):
            q = np.uint64(t0 + k)
            a, b, c = np.uint64(hinge[q, 0]), np.uint64(hinge[q, 1]), np.uint64(hinge[q, 2])
            e1x[k], e1y[k] = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1]
            e2x[k], e2y[k] = x[c, 0] - x[b, 0], x[c, 1] - x[b, 1]
            cs[k], sn[k] = th0[q, 0], th0[q, 1]
        for k in range(m):
            # deviation from the rest turning angle, measured from e1 rotated by th0: it
            # wraps only if the hinge is bent by pi away from rest, never at a turning angle
            # of +-pi
            rx = cs[k] * e1x[k] - sn[k] * e1y[k]
            ry = sn[k] * e1x[k] + cs[k] * e1y[k]
            dth[k] = atan2_branchless(rx * e2y[k] - ry * e2x[k], rx * e2x[k] + ry * e2y[k])
            ga0[k], ga1[k], _, _, gc0[k], gc1[k] = hinge_gradient(e1x[k], e1y[k], e2x[k],
                                                                  e2y[k])
        for k in range(m):
            q = np.uint64(t0 + k)
            a, b, c = np.uint64(hinge[q, 0]), np.uint64(hinge[q, 1]), np.uint64(hinge[q, 2])
            gax, gay, gcx, gcy = ga0[k], ga1[k], gc0[k], gc1[k]
            gbx, gby = -gax - gcx, -gay - gcy
            M = kb[q] * dth[k]
            if cb[q] != 0.0:
                rate = gax * v[a, 0] + gay * v[a, 1] + gbx * v[b, 0] + gby * v[b, 1] \
                    + gcx * v[c, 0] + gcy * v[c, 1]
                M += cb[q] * rate
                dv += cb[q] * rate * rate
            fb[a, 0] -= M * gax
            fb[a, 1] -= M * gay
            fb[b, 0] -= M * gbx
            fb[b, 1] -= M * gby
            fb[c, 0] -= M * gcx
            fb[c, 1] -= M * gcy
            eb += 0.5 * kb[q] * dth[k] * dth[k]
    st[E_BEND] += eb
    st[D_VISC] += dv * dt


@kernel()
def _chunk(c, C, dmax, x, xp, v, dt, fb, zlo, zhi, nlo, nhi, st, m, node_r, node_E,
           seg, seg_l0, seg_k, seg_c, seg_r, seg_E, seg_m, seg_next, seg_rod, deg, owner,
           hinge, h_th0, h_k, h_c, nb_ptr, nb_j, nb_p, nb_row, x0, hist_xi, hist_st, cp,
           pl, pl_mu, hist_pl, hst_pl, ind, ind_mu, hist_in, hst_in, hist_inn, hst_inn):
    N = x.shape[0]
    S = seg.shape[0]
    H = hinge.shape[0]
    P = pl.shape[0]
    fb[zlo:zhi, :] = 0.0        # the nodes this chunk writes (see Simulation.touched_ranges)
    st[:] = 0.0
    st[GUARD_I] = -1.0
    st[GUARD_J] = -1.0
    st[MIN_DRATIO] = 1e300
    slo, shi = (S * c) // C, (S * (c + 1)) // C
    _stretch(x, v, seg, seg_l0, seg_k, seg_c, fb, slo, shi, st, dt)
    _bend(x, v, hinge, h_th0, h_k, h_c, fb, (H * c) // C, (H * (c + 1)) // C, st, dt)
    node_rod_contacts(x, xp, v, seg, seg_r, seg_rod, seg_next, deg, owner, nb_ptr, nb_j, nb_p,
                      nb_row, dmax, x0, hist_xi, hist_st, cp, fb, nlo, nhi, st, dt)
    _planes(x, xp, v, node_r, node_E, m, pl, pl_mu, hist_pl, hst_pl, cp, fb, nlo, nhi, st, dt)
    if ind.shape[0] > 0:
        _indenters(x, xp, v, seg, seg_r, seg_E, seg_m, deg, node_r, node_E, m, ind, ind_mu,
                   hist_in, hst_in, hist_inn, hst_inn, cp, fb, slo, shi, nlo, nhi, st,
                   BODY0 + 2 * P, dt)


@kernel()
def build_displacement(x, nb_row):
    """Largest distance (m) any node has been from where it was when the Verlet list was
    built, over every evaluation since; keeps each node's own in ``nb_row``."""
    d2 = 0.0
    for n in range(x.shape[0]):
        dn = (x[n, 0] - nb_row[n, NB_XB]) ** 2 + (x[n, 1] - nb_row[n, NB_YB]) ** 2
        if dn > nb_row[n, NB_D2]:
            nb_row[n, NB_D2] = dn
        d2 = max(d2, nb_row[n, NB_D2])
    return math.sqrt(d2)


@kernel(parallel=True)
def element_forces(x, xp, v, dt, dmax, f, fbuf, frange, stats, m, node_r, node_E,
                   seg, seg_l0, seg_k, seg_c, seg_r, seg_E, seg_m, seg_next, seg_rod, deg, owner,
                   hinge, h_th0, h_k, h_c, nb_ptr, nb_j, nb_p, nb_row, x0, hist_xi, hist_st, cp,
                   pl, pl_mu, hist_pl, hst_pl, ind, ind_mu, hist_in, hst_in, hist_inn, hst_inn):
    """Element and contact forces (N). One chunk runs serially, into ``f``. Of C > 1 chunks,
    chunk c takes a contiguous range of segments and of hinges, the contacts and body
    contacts of nodes frange[c, 2]..frange[c, 3] (ranges balanced by their cost, see
    :meth:`~spongemem.engine.simulation.Simulation.touched_ranges`), and writes only nodes
    frange[c, 0]..frange[c, 1] of its own buffer ``fbuf[c]``: nodes, rods and hinges are
    numbered along the rods, so a thread's writes stay in its own cache and the chunks'
    ranges overlap only where they meet. The caller sums the buffers and adds the nodal
    forces (:func:`add_buffers`, :func:`nodal_force`). ``dmax`` (m) is the largest distance
    any node has been from its place at the list build, over every evaluation since, when the
    caller has kept ``nb_row`` up to date (the Verlet node pass does); pass -1 to have it
    computed here."""
    C = stats.shape[0]
    if dmax < 0.0:
        dmax = build_displacement(x, nb_row)
    if C == 1:
        # int64 chunk indices in both branches: literals and prange's unsigned index would
        # each compile _chunk (the whole contact code) once more
        N = np.int64(x.shape[0])
        _chunk(np.int64(0), np.int64(1), dmax, x, xp, v, dt, f, np.int64(0), N, np.int64(0), N,
               stats[0], m, node_r, node_E, seg,
               seg_l0, seg_k, seg_c, seg_r, seg_E, seg_m, seg_next, seg_rod, deg, owner, hinge,
               h_th0, h_k, h_c, nb_ptr, nb_j, nb_p, nb_row, x0, hist_xi, hist_st, cp, pl, pl_mu,
               hist_pl, hst_pl, ind, ind_mu, hist_in, hst_in, hist_inn, hst_inn)
        return
    for c in prange(C):
        _chunk(np.int64(c), np.int64(C), dmax, x, xp, v, dt, fbuf[c], frange[c, 0],
               frange[c, 1], frange[c, 2], frange[c, 3], stats[c], m, node_r, node_E, seg,
               seg_l0, seg_k, seg_c, seg_r, seg_E, seg_m, seg_next, seg_rod, deg, owner, hinge,
               h_th0, h_k, h_c, nb_ptr, nb_j, nb_p, nb_row, x0, hist_xi, hist_st, cp, pl, pl_mu,
               hist_pl, hst_pl, ind, ind_mu, hist_in, hst_in, hist_inn, hst_inn)


@kernel(inline="always")
def add_buffers(lo, hi, C, f, fbuf, frange):
    """Forces (N) of the element pass of C > 1 chunks at nodes lo..hi into ``f``: the sum, in
    chunk order, of the buffers whose range holds the node (unsigned lo, hi: see
    :func:`_node_totals`). One chunk wrote ``f`` itself."""
    if C == 1:
        return
    for n in range(lo, hi):
        f[n, 0] = 0.0
        f[n, 1] = 0.0
    for c in range(C):
        a = max(lo, np.uint64(frange[c, 0]))
        b = min(hi, np.uint64(frange[c, 1]))
        for n in range(a, b):
            f[n, 0] += fbuf[c, n, 0]
            f[n, 1] += fbuf[c, n, 1]


@kernel(inline="always")
def nodal_force(n, dt, x, v, f, m, m_grav, gx, gy, fext, eta):
    """Add gravity, the applied force and numerical damping into ``f[n]`` (N); returns node
    n's gravity energy (J) and its damping dissipation over dt (J)."""
    f[n, 0] += m_grav[n] * gx + fext[n, 0] - eta * m[n] * v[n, 0]
    f[n, 1] += m_grav[n] * gy + fext[n, 1] - eta * m[n] * v[n, 1]
    return -m_grav[n] * (gx * x[n, 0] + gy * x[n, 1]), \
        eta * m[n] * (v[n, 0] ** 2 + v[n, 1] ** 2) * dt


@kernel()
def _node_totals(lo, hi, C, dt, x, v, f, fbuf, frange, m, m_grav, gx, gy, fext, eta, st):
    """Total forces (N) of nodes lo..hi into ``f``, their gravity energy and damping
    dissipation into ``st``. Over unsigned indices: numba tests every access by a signed
    index it cannot prove non-negative for wraparound (2x slower here).

    The sums go into ``st`` node by node, not through local accumulators: LLVM vectorised
    those (a two-lane sum) in the copy of the parallel :func:`_node_pass` loaded from the
    cache and not in the process that compiled it, so the last bits of the gravity energy
    and of the damping dissipation depended on which process had compiled the kernels (a
    run's branches in parallel processes then differed from the sequential run). A store
    per node, which may alias ``f``, keeps the order."""
    lo, hi = np.uint64(lo), np.uint64(hi)
    add_buffers(lo, hi, C, f, fbuf, frange)
    for n in range(lo, hi):
        a, b = nodal_force(n, dt, x, v, f, m, m_grav, gx, gy, fext, eta)
        st[E_GRAV] += a
        st[D_VISC] += b


@kernel(inline="always")
def node_share(N, c, C):
    """Nodes [lo, hi) of chunk ``c`` of ``C`` in a node pass: equal shares, since a node costs
    the same there (the element pass's ranges balance its contacts instead)."""
    return (N * c) // C, (N * (c + 1)) // C


@kernel(parallel=True)
def _node_pass(x, v, dt, f, fbuf, frange, stats, m, m_grav, gvec, fext, eta):
    C = stats.shape[0]
    N = x.shape[0]
    for c in prange(C):
        lo, hi = node_share(N, c, C)
        _node_totals(lo, hi, C, dt, x, v, f, fbuf, frange, m, m_grav, gvec[0], gvec[1], fext,
                     eta, stats[c])


@kernel()
def compute_forces(x, xp, v, dt, f, fbuf, frange, stats,
                   m, m_grav, gvec, fext, node_r, node_E, eta,
                   seg, seg_l0, seg_k, seg_c, seg_r, seg_E, seg_m, seg_next, seg_rod, deg, owner,
                   hinge, h_th0, h_k, h_c,
                   nb_ptr, nb_j, nb_p, nb_row, x0, hist_xi, hist_st, cp,
                   pl, pl_mu, hist_pl, hst_pl,
                   ind, ind_mu, hist_in, hst_in, hist_inn, hst_inn):
    """Total force on every node (N) into ``f`` and per-chunk statistics into ``stats``.

    ``xp`` are the positions at the previous evaluation: tangential springs follow the actual
    relative displacement, so history stays exact for any integrator or minimiser.

    ``stats`` rows hold energies (J), dissipation increments over ``dt`` (J), contact counts,
    the guard's first offending pair and body reaction forces (N); see the ``E_*`` indices.
    """
    element_forces(x, xp, v, dt, -1.0, f, fbuf, frange, stats, m, node_r, node_E, seg, seg_l0,
                   seg_k, seg_c,
                   seg_r, seg_E, seg_m, seg_next, seg_rod, deg, owner, hinge, h_th0, h_k, h_c,
                   nb_ptr, nb_j, nb_p, nb_row, x0, hist_xi, hist_st, cp, pl, pl_mu, hist_pl, hst_pl, ind,
                   ind_mu, hist_in, hst_in, hist_inn, hst_inn)
    _node_pass(x, v, dt, f, fbuf, frange, stats, m, m_grav, gvec, fext, eta)


def reduce_stats(stats: np.ndarray) -> np.ndarray:
    """Combine per-chunk statistics: sums, except max overlap, min distance and the guard."""
    out = stats.sum(axis=0)
    out[MAX_OVL] = stats[:, MAX_OVL].max()
    out[MIN_DRATIO] = stats[:, MIN_DRATIO].min()
    hit = np.nonzero(stats[:, GUARD_I] >= 0)[0]
    out[GUARD_I] = stats[hit[0], GUARD_I] if len(hit) else -1.0
    out[GUARD_J] = stats[hit[0], GUARD_J] if len(hit) else -1.0
    return out
