"""Time stepping and quasi-static relaxation loops (numba), run in blocks between list rebuilds.

Both loops return ``(steps_done, code)``: 0 finished (or converged), 1 a node moved more than
half the Verlet skin (the caller rebuilds the list and continues), 2 the pass-through guard
fired, 3 the relaxation hit its iteration limit.
"""
from __future__ import annotations

import math

import numpy as np
from numba import prange

from spongemem.engine.jit import kernel
from spongemem.engine.kernels import (BODY0, D_FRIC, D_VISC, E_GRAV, GUARD_I, add_buffers,
                                      compute_forces, element_forces, nodal_force,
                                      node_share)
from spongemem.engine.neighbors import NB_D2, NB_XB, NB_YB

DONE, REBUILD, GUARD, MAXITER = 0, 1, 2, 3


@kernel()
def _book(stats, pl, ind, acc):
    """Book-keeping after a force evaluation: dissipation and work of the bodies on the sample
    (J) into ``acc``; clears the body displacements. Returns GUARD if the guard fired."""
    C = stats.shape[0]
    P = pl.shape[0]
    code = DONE
    for c in range(C):
        acc[0] += stats[c, D_FRIC]
        acc[1] += stats[c, D_VISC]
        if stats[c, GUARD_I] >= 0.0:
            code = GUARD
        for p in range(P):
            acc[2] -= stats[c, BODY0 + 2 * p] * pl[p, 4] + stats[c, BODY0 + 2 * p + 1] * pl[p, 5]
        for k in range(ind.shape[0]):
            q = BODY0 + 2 * P + 2 * k
            acc[2] -= stats[c, q] * ind[k, 5] + stats[c, q + 1] * ind[k, 6]
    for p in range(P):
        pl[p, 4] = 0.0
        pl[p, 5] = 0.0
    for k in range(ind.shape[0]):
        ind[k, 5] = 0.0
        ind[k, 6] = 0.0
    return code


@kernel()
def _guarded(stats):
    for c in range(stats.shape[0]):
        if stats[c, GUARD_I] >= 0.0:
            return True
    return False


@kernel()
def _sync(x, xp, x_build):
    """xp = x; returns the largest squared displacement since the list build (m^2)."""
    dmax2 = 0.0
    for n in range(x.shape[0]):
        xp[n, 0] = x[n, 0]
        xp[n, 1] = x[n, 1]
        d2 = (x[n, 0] - x_build[n, 0]) ** 2 + (x[n, 1] - x_build[n, 1]) ** 2
        if d2 > dmax2:
            dmax2 = d2
    return dmax2


@kernel(inline="always")
def _vclose(n, dt, x, v, f, free, m, m_grav, gx, gy, fext, eta):
    """Node n's total force (its chunk buffers already summed into ``f``) and second half
    kick; returns h = dt / (2 m_n) (s/kg), its gravity energy (J) and numerical damping
    dissipation over dt (J). One division per node: the arrays may alias, so numba reloads
    m[n] after every store, and dividing by it at each use set the pass's pace."""
    h = 0.5 * dt / m[n]
    eg, dv = nodal_force(n, dt, x, v, f, m, m_grav, gx, gy, fext, eta)
    for d in range(2):
        if free[n, d]:
            v[n, d] += h * f[n, d]
    return h, eg, dv


@kernel(inline="always")
def _vdrift(n, h, dt, x, xp, v, f, free, vpres, nb_row):
    """Node n's first half kick, h = dt / (2 m_n) (s/kg; fixed DOFs take ``vpres``), and
    drift; keeps its largest squared displacement since the list build (m^2) in ``nb_row``
    (see :func:`~spongemem.engine.kernels.build_displacement`) and returns it."""
    for d in range(2):
        if free[n, d]:
            v[n, d] += h * f[n, d]
        else:
            v[n, d] = vpres[n, d]
        xp[n, d] = x[n, d]
        x[n, d] += dt * v[n, d]
    dn = (x[n, 0] - nb_row[n, NB_XB]) ** 2 + (x[n, 1] - nb_row[n, NB_YB]) ** 2
    if dn > nb_row[n, NB_D2]:
        nb_row[n, NB_D2] = dn
    return nb_row[n, NB_D2]


@kernel()
def _vchunk(lo, hi, mode, C, dt, x, xp, v, f, fbuf, frange, free, vpres, m, m_grav, gx, gy, fext,
            eta, nb_row, st):
    """Nodes lo..hi of the Verlet node pass (see :func:`_verlet_nodes`) into statistics row
    ``st``; returns their largest squared displacement since the list build (m^2), over
    every drift since (kept in ``nb_row``).

    One loop per mode, with no test of the mode inside (with it, this function compiled on its
    own ran 20x slower; not traced further), over unsigned indices: numba tests every access
    by a signed index it cannot prove non-negative for wraparound, and the pass ran 2x slower.
    The other chunks' buffers are added in loops of their own; energies are summed in
    registers."""
    lo, hi = np.uint64(lo), np.uint64(hi)
    d2 = 0.0
    eg = 0.0
    dv = 0.0
    if mode != 0:
        add_buffers(lo, hi, C, f, fbuf, frange)
    if mode == 0:
        for n in range(lo, hi):
            d2 = max(d2, _vdrift(n, 0.5 * dt / m[n], dt, x, xp, v, f, free, vpres, nb_row))
    elif mode == 1:
        for n in range(lo, hi):
            _, a, b = _vclose(n, dt, x, v, f, free, m, m_grav, gx, gy, fext, eta)
            eg += a
            dv += b
            xp[n, 0] = x[n, 0]
            xp[n, 1] = x[n, 1]
    else:
        for n in range(lo, hi):
            h, a, b = _vclose(n, dt, x, v, f, free, m, m_grav, gx, gy, fext, eta)
            eg += a
            dv += b
            d2 = max(d2, _vdrift(n, h, dt, x, xp, v, f, free, vpres, nb_row))
    st[E_GRAV] += eg
    st[D_VISC] += dv
    return d2


@kernel(parallel=True)
def _verlet_nodes(mode, dt, x, xp, v, f, fbuf, frange, stats, free, vpres, m, m_grav, gvec, fext,
                  eta, nb_row, d2c):
    """Node pass of velocity Verlet. mode 0: first half kick and drift; 1: complete the forces
    and second half kick; 2: both, fused (second half kick of this step, first half kick and
    drift of the next). Returns the largest squared displacement of any node since the list
    build (m^2), over every drift since; 0 in mode 1."""
    C = stats.shape[0]
    N = x.shape[0]
    gx, gy = gvec[0], gvec[1]
    if C == 1:      # (a parallel region of one chunk: 70-90 us more per 16 k node step)
        return _vchunk(0, N, mode, 1, dt, x, xp, v, f, fbuf, frange, free, vpres, m, m_grav, gx,
                       gy, fext, eta, nb_row, stats[0])
    # equal shares of the nodes (the element pass's ranges balance its contacts: on the 10 k
    # benchmark packing 5777 and 4098 nodes, and this pass gained 1.6x instead of 1.85x)
    for c in prange(C):
        lo, hi = node_share(N, c, C)
        d2c[c] = _vchunk(lo, hi, mode, C, dt, x, xp, v, f, fbuf, frange, free, vpres, m, m_grav,
                         gx, gy, fext, eta, nb_row, stats[c])
    return d2c.max()


@kernel()
def _move_bodies(pl, ind, dt):
    for p in range(pl.shape[0]):
        pl[p, 4] = dt * pl[p, 6]
        pl[p, 5] = dt * pl[p, 7]
        pl[p, 0] += pl[p, 4]
        pl[p, 1] += pl[p, 5]
    for k in range(ind.shape[0]):
        ind[k, 5] = dt * ind[k, 7]
        ind[k, 6] = dt * ind[k, 8]
        ind[k, 1] += ind[k, 5]
        ind[k, 2] += ind[k, 6]


@kernel()
def verlet_block(nmax, dt, x, xp, v, f, free, vpres, half_skin, acc,
                 fbuf, frange, stats, m, m_grav, gvec, fext, node_r, node_E, eta,
                 seg, seg_l0, seg_k, seg_c, seg_r, seg_E, seg_m, seg_next, seg_rod, deg,
                 owner, hinge, h_th0, h_k, h_c, nb_ptr, nb_j, nb_p, nb_row, x0, hist_xi, hist_st, cp,
                 pl, pl_mu, hist_pl, hst_pl, ind, ind_mu, hist_in, hst_in, hist_inn, hst_inn):
    """Velocity Verlet for up to ``nmax`` steps of ``dt`` (s); fixed DOFs follow ``vpres``.

    Two passes per step: elements and contacts, then one fused node pass (force totals, second
    half kick, first half kick and drift of the next step). ``f`` must hold the forces at the
    current state on entry, and holds them at the final state on return."""
    if nmax == 0:
        return 0, DONE
    d2c = np.zeros(stats.shape[0])
    hs2 = half_skin * half_skin
    d2 = _verlet_nodes(np.int64(0), dt, x, xp, v, f, fbuf, frange, stats, free, vpres, m, m_grav,
                       gvec, fext, eta, nb_row, d2c)
    for step in range(nmax):
        _move_bodies(pl, ind, dt)
        element_forces(x, xp, v, dt, math.sqrt(d2), f, fbuf, frange, stats, m, node_r, node_E,
                       seg, seg_l0, seg_k,
                       seg_c, seg_r, seg_E, seg_m, seg_next, seg_rod, deg, owner, hinge, h_th0,
                       h_k, h_c, nb_ptr, nb_j, nb_p, nb_row, x0, hist_xi, hist_st, cp, pl, pl_mu, hist_pl,
                       hst_pl, ind, ind_mu, hist_in, hst_in, hist_inn, hst_inn)
        code = DONE
        if _guarded(stats):
            code = GUARD
        elif d2 > hs2:
            code = REBUILD
        last = code != DONE or step == nmax - 1
        d2 = _verlet_nodes(np.int64(1 if last else 2), dt, x, xp, v, f, fbuf, frange, stats, free,
                           vpres, m, m_grav, gvec, fext, eta, nb_row, d2c)
        _book(stats, pl, ind, acc)
        if last:
            return step + 1, code
    return nmax, DONE


@kernel()
def residual(f, free):
    """Largest nodal force norm over the free degrees of freedom (N)."""
    r2 = 0.0
    for n in range(f.shape[0]):
        q = 0.0
        for d in range(2):
            if free[n, d]:
                q += f[n, d] * f[n, d]
        if q > r2:
            r2 = q
    return math.sqrt(r2)


@kernel()
def uphill(x, v, free, dt):
    """FIRE's reaction to P <= 0: step back half a step and stop every node."""
    for n in range(x.shape[0]):
        for d in range(2):
            if free[n, d]:
                x[n, d] -= 0.5 * dt * v[n, d]
            v[n, d] = 0.0


@kernel(inline="always")
def fire_adapt(x, v, f, free, dt, alpha, npos, nmin, finc, fdec, dtmax, dtmin, alpha0, falpha,
               amin):
    """FIRE 2.0's reaction to the power P = F . v: after more than ``nmin`` downhill steps in
    a row the step grows by ``finc`` (to ``dtmax``) and the mixing decays by ``falpha`` (to
    ``amin``); uphill (P <= 0) the step shrinks by ``fdec`` (to ``dtmin``), the mixing resets
    to ``alpha0`` and the system steps back half a step and stops. Returns (dt, alpha,
    n_positive, went_uphill)."""
    if power(f, v, free) > 0.0:
        npos += 1
        if npos > nmin:
            dt = min(dt * finc, dtmax)
            alpha = max(alpha * falpha, amin)
        return dt, alpha, npos, False
    dt = max(dt * fdec, dtmin)
    uphill(x, v, free, dt)
    return dt, alpha0, 0, True


@kernel()
def power(f, v, free):
    """FIRE's power P = F . v over the free degrees of freedom."""
    P = 0.0
    for n in range(f.shape[0]):
        for d in range(2):
            if free[n, d]:
                P += f[n, d] * v[n, d]
    return P


@kernel()
def fire_block(nmax, fs, ftol, x, xp, v, f, free, x_build, half_skin, acc,
               fbuf, frange, stats, m, m_grav, gvec, fext, node_r, node_E, eta,
               seg, seg_l0, seg_k, seg_c, seg_r, seg_E, seg_m, seg_next, seg_rod, deg,
                 owner,
               hinge, h_th0, h_k, h_c, nb_ptr, nb_j, nb_p, nb_row, x0, hist_xi, hist_st, cp,
               pl, pl_mu, hist_pl, hst_pl, ind, ind_mu, hist_in, hst_in, hist_inn, hst_inn):
    """FIRE 2.0 (Guenole et al., Comput. Mater. Sci. 175, 109584, 2020) until the largest free
    nodal force is below ``ftol`` (N). ``fs`` = [dt, alpha, n_positive, dt_max, dt_min] is the
    persistent minimiser state. Bodies hold still; tangential springs see true displacements."""
    N = x.shape[0]
    dt, alpha, npos, dtmax, dtmin = fs[0], fs[1], fs[2], fs[3], fs[4]
    for it in range(nmax):
        if residual(f, free) < ftol:
            fs[0], fs[1], fs[2] = dt, alpha, npos
            return it, DONE
        dt, alpha, npos, _ = fire_adapt(x, v, f, free, dt, alpha, npos, 5, 1.1, 0.5, dtmax,
                                        dtmin, 0.25, 0.99, 0.0)
        vn2 = 0.0
        an2 = 0.0
        for n in range(N):
            for d in range(2):
                if free[n, d]:
                    v[n, d] += dt * f[n, d] / m[n]
                    vn2 += v[n, d] * v[n, d]
                    an2 += (f[n, d] / m[n]) ** 2
        if an2 > 0.0:
            sc = alpha * math.sqrt(vn2 / an2)
            for n in range(N):
                for d in range(2):
                    if free[n, d]:
                        v[n, d] = (1.0 - alpha) * v[n, d] + sc * f[n, d] / m[n]
                        x[n, d] += dt * v[n, d]
        compute_forces(x, xp, v, dt, f, fbuf, frange, stats, m, m_grav, gvec, fext, node_r, node_E, eta,
                       seg, seg_l0, seg_k, seg_c, seg_r, seg_E, seg_m, seg_next, seg_rod, deg,
                 owner,
                       hinge, h_th0, h_k, h_c, nb_ptr, nb_j, nb_p, nb_row, x0, hist_xi, hist_st,
                       cp, pl, pl_mu, hist_pl, hst_pl, ind, ind_mu, hist_in, hst_in, hist_inn,
                       hst_inn)
        code = _book(stats, pl, ind, acc)
        if code == DONE and _sync(x, xp, x_build) > half_skin * half_skin:
            code = REBUILD
        if code != DONE:
            fs[0], fs[1], fs[2] = dt, alpha, npos
            return it + 1, code
    fs[0], fs[1], fs[2] = dt, alpha, npos
    return nmax, MAXITER
