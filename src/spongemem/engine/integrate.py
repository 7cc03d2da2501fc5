"""Time stepping and quasi-static relaxation loops (numba), run in blocks between list rebuilds.

Both loops return ``(steps_done, code)``: 0 finished (or converged), 1 a node moved more than
half the Verlet skin (the caller rebuilds the list and continues), 2 the pass-through guard
fired, 3 the relaxation hit its iteration limit.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from spongemem.engine.kernels import compute_forces, D_FRIC, D_VISC, GUARD_I, BODY0

DONE, REBUILD, GUARD, MAXITER = 0, 1, 2, 3


@njit(cache=True)
def _after_eval(x, xp, x_build, half_skin, stats, pl, ind, acc):
    """Book-keeping after a force evaluation: dissipation, work of the bodies on the sample,
    guard and skin checks. Returns a code."""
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
    N = x.shape[0]
    dmax2 = 0.0
    for n in range(N):
        xp[n, 0] = x[n, 0]
        xp[n, 1] = x[n, 1]
        d2 = (x[n, 0] - x_build[n, 0]) ** 2 + (x[n, 1] - x_build[n, 1]) ** 2
        if d2 > dmax2:
            dmax2 = d2
    if code == DONE and dmax2 > half_skin * half_skin:
        code = REBUILD
    return code


@njit(cache=True)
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


@njit(cache=True)
def verlet_block(nmax, dt, x, xp, v, f, free, vpres, x_build, half_skin, acc,
                 fbuf, stats, m, m_grav, gvec, fext, node_r, node_E, eta,
                 seg, seg_l0, seg_k, seg_c, seg_r, seg_E, seg_m, seg_next, seg_rod, deg,
                 owner,
                 hinge, h_th0, h_k, h_c, nb_ptr, nb_j, nb_dc, hist_xi, hist_st, cp,
                 pl, pl_mu, hist_pl, hst_pl, ind, ind_mu, hist_in, hst_in, hist_inn, hst_inn):
    """Velocity Verlet for up to ``nmax`` steps of ``dt`` (s); fixed DOFs follow ``vpres``."""
    N = x.shape[0]
    for step in range(nmax):
        for n in range(N):
            for d in range(2):
                if free[n, d]:
                    v[n, d] += 0.5 * dt * f[n, d] / m[n]
                else:
                    v[n, d] = vpres[n, d]
                x[n, d] += dt * v[n, d]
        _move_bodies(pl, ind, dt)
        compute_forces(x, xp, v, dt, f, fbuf, stats, m, m_grav, gvec, fext, node_r, node_E, eta,
                       seg, seg_l0, seg_k, seg_c, seg_r, seg_E, seg_m, seg_next, seg_rod, deg,
                 owner,
                       hinge, h_th0, h_k, h_c, nb_ptr, nb_j, nb_dc, hist_xi, hist_st,
                       cp, pl, pl_mu, hist_pl, hst_pl, ind, ind_mu, hist_in, hst_in, hist_inn,
                       hst_inn)
        for n in range(N):
            for d in range(2):
                if free[n, d]:
                    v[n, d] += 0.5 * dt * f[n, d] / m[n]
        code = _after_eval(x, xp, x_build, half_skin, stats, pl, ind, acc)
        if code != DONE:
            return step + 1, code
    return nmax, DONE


@njit(cache=True)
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


@njit(cache=True)
def fire_block(nmax, fs, ftol, x, xp, v, f, free, x_build, half_skin, acc,
               fbuf, stats, m, m_grav, gvec, fext, node_r, node_E, eta,
               seg, seg_l0, seg_k, seg_c, seg_r, seg_E, seg_m, seg_next, seg_rod, deg,
                 owner,
               hinge, h_th0, h_k, h_c, nb_ptr, nb_j, nb_dc, hist_xi, hist_st, cp,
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
        P = 0.0
        for n in range(N):
            for d in range(2):
                if free[n, d]:
                    P += f[n, d] * v[n, d]
        if P > 0.0:
            npos += 1
            if npos > 5:
                dt = min(dt * 1.1, dtmax)
                alpha *= 0.99
        else:
            npos = 0
            dt = max(dt * 0.5, dtmin)
            alpha = 0.25
            for n in range(N):
                for d in range(2):
                    if free[n, d]:
                        x[n, d] -= 0.5 * dt * v[n, d]
                    v[n, d] = 0.0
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
        compute_forces(x, xp, v, dt, f, fbuf, stats, m, m_grav, gvec, fext, node_r, node_E, eta,
                       seg, seg_l0, seg_k, seg_c, seg_r, seg_E, seg_m, seg_next, seg_rod, deg,
                 owner,
                       hinge, h_th0, h_k, h_c, nb_ptr, nb_j, nb_dc, hist_xi, hist_st,
                       cp, pl, pl_mu, hist_pl, hst_pl, ind, ind_mu, hist_in, hst_in, hist_inn,
                       hst_inn)
        code = _after_eval(x, xp, x_build, half_skin, stats, pl, ind, acc)
        if code != DONE:
            fs[0], fs[1], fs[2] = dt, alpha, npos
            return it + 1, code
    fs[0], fs[1], fs[2] = dt, alpha, npos
    return nmax, MAXITER


@njit(cache=True)
def kinetic_energy(v, m):
    e = 0.0
    for n in range(v.shape[0]):
        e += 0.5 * m[n] * (v[n, 0] ** 2 + v[n, 1] ** 2)
    return e
