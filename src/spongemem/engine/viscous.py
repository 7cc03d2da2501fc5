"""Kelvin-Voigt viscosity integrated implicitly (backward Euler), at the elastic time step.

Explicitly, a dashpot of rate constant c on a spring of stiffness k limits the step to
about dt < 2 / (omega^2 tau) with tau = c / k: for a sponge rod (tau of milliseconds) that is
thousands of times below the elastic step. Here each step is a symplectic Euler step whose
viscous part is implicit: kick with the elastic, contact and body forces, then solve

    (M + dt C) v_new = M v,    C = sum_e c_e g_e g_e^T,

for the free degrees of freedom (``g_e``: the strain-rate gradient of element e, the unit axis
of a segment or d theta / dx of a hinge; ``c_e = tau k_e``), by Jacobi-preconditioned
conjugate gradients warm-started from v, then drift with v_new. For stiff dashpots
(c w dt >> 1) this gives the overdamped creep rate F / c, and with C proportional to the
stiffness (one tau for all rods) every mode decays as a damped oscillator that is stable for
omega dt < 2, so the elastic step holds. ``dt v C v`` is booked as viscous dissipation.
Equilibria are those of the elastic problem (C v = 0 at rest).
"""
from __future__ import annotations

import math

import numpy as np

from spongemem.engine.integrate import (DONE, GUARD, REBUILD, _book, _guarded, _move_bodies,
                                        power)
from spongemem.engine.jit import kernel
from spongemem.engine.kernels import compute_forces, hinge_gradient


@kernel()
def _gradients(x, seg, hinge):
    """Strain-rate gradients: unit axis of every segment (S, 2) and d theta / dx of the three
    nodes of every hinge (H, 3, 2), m^-1."""
    S, H = seg.shape[0], hinge.shape[0]
    u = np.empty((S, 2))
    for q in range(S):
        a, b = seg[q, 0], seg[q, 1]
        dx, dy = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1]
        L = math.sqrt(dx * dx + dy * dy)
        u[q, 0], u[q, 1] = dx / L, dy / L
    g = np.empty((H, 3, 2))
    for q in range(H):
        a, b, c = hinge[q, 0], hinge[q, 1], hinge[q, 2]
        e1x, e1y = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1]
        e2x, e2y = x[c, 0] - x[b, 0], x[c, 1] - x[b, 1]
        gax, gay, gbx, gby, gcx, gcy = hinge_gradient(e1x, e1y, e2x, e2y)
        g[q, 0, 0], g[q, 0, 1] = gax, gay
        g[q, 1, 0], g[q, 1, 1] = gbx, gby
        g[q, 2, 0], g[q, 2, 1] = gcx, gcy
    return u, g


@kernel()
def _viscous_apply(v, seg, seg_c, u, hinge, h_c, g, out):
    """out = C v: the Kelvin-Voigt damping matrix sum_e c_e g_e g_e^T applied to v (N)."""
    out[:, :] = 0.0
    for q in range(seg.shape[0]):
        c = seg_c[q]
        if c == 0.0:
            continue
        a, b = seg[q, 0], seg[q, 1]
        t = c * ((v[b, 0] - v[a, 0]) * u[q, 0] + (v[b, 1] - v[a, 1]) * u[q, 1])
        out[a, 0] -= t * u[q, 0]
        out[a, 1] -= t * u[q, 1]
        out[b, 0] += t * u[q, 0]
        out[b, 1] += t * u[q, 1]
    for q in range(hinge.shape[0]):
        c = h_c[q]
        if c == 0.0:
            continue
        rate = 0.0
        for k in range(3):
            n = hinge[q, k]
            rate += g[q, k, 0] * v[n, 0] + g[q, k, 1] * v[n, 1]
        for k in range(3):
            n = hinge[q, k]
            out[n, 0] += c * rate * g[q, k, 0]
            out[n, 1] += c * rate * g[q, k, 1]


@kernel()
def kv_damp(x, v, free, m, seg, seg_c, hinge, h_c, dt, rtol, max_iter):
    """Backward-Euler Kelvin-Voigt step: solve ``(M + dt C) v_new = M v`` for the free degrees
    of freedom (prescribed ones keep ``v``) by Jacobi-preconditioned conjugate gradients
    started from ``v``, to ``rtol`` of the right-hand side. ``v`` is overwritten. Returns
    (energy dissipated in J, iterations, converged)."""
    N = x.shape[0]
    u, g = _gradients(x, seg, hinge)
    # right-hand side M v - dt C v_fixed; unknowns: the free components
    vf = np.zeros((N, 2))
    for n in range(N):
        for d in range(2):
            if not free[n, d]:
                vf[n, d] = v[n, d]
    Cv = np.empty((N, 2))
    _viscous_apply(vf, seg, seg_c, u, hinge, h_c, g, Cv)
    rhs = np.empty((N, 2))
    diag = np.empty((N, 2))
    for n in range(N):
        for d in range(2):
            rhs[n, d] = m[n] * v[n, d] - dt * Cv[n, d]
            diag[n, d] = m[n]
    for q in range(seg.shape[0]):
        for k in range(2):
            n = seg[q, k]
            diag[n, 0] += dt * seg_c[q] * u[q, 0] ** 2
            diag[n, 1] += dt * seg_c[q] * u[q, 1] ** 2
    for q in range(hinge.shape[0]):
        for k in range(3):
            n = hinge[q, k]
            diag[n, 0] += dt * h_c[q] * g[q, k, 0] ** 2
            diag[n, 1] += dt * h_c[q] * g[q, k, 1] ** 2
    y = np.zeros((N, 2))          # free part of the iterate, fixed components zero
    for n in range(N):
        for d in range(2):
            if free[n, d]:
                y[n, d] = v[n, d]
    _viscous_apply(y, seg, seg_c, u, hinge, h_c, g, Cv)
    r = np.empty((N, 2))
    for n in range(N):
        for d in range(2):
            r[n, d] = rhs[n, d] - (m[n] * y[n, d] + dt * Cv[n, d]) if free[n, d] else 0.0
    bnorm = math.sqrt(power(rhs, rhs, free))
    z = r / diag
    p = z.copy()
    rz = power(r, z, free)
    it = 0
    ok = math.sqrt(power(r, r, free)) <= rtol * bnorm
    while not ok and it < max_iter:
        _viscous_apply(p, seg, seg_c, u, hinge, h_c, g, Cv)
        Ap = np.empty((N, 2))
        for n in range(N):
            for d in range(2):
                Ap[n, d] = m[n] * p[n, d] + dt * Cv[n, d] if free[n, d] else 0.0
        alpha = rz / power(p, Ap, free)
        y += alpha * p
        r -= alpha * Ap
        it += 1
        ok = math.sqrt(power(r, r, free)) <= rtol * bnorm
        z = r / diag
        rz_new = power(r, z, free)
        p = z + (rz_new / rz) * p
        rz = rz_new
    for n in range(N):
        for d in range(2):
            if free[n, d]:
                v[n, d] = y[n, d]
    # dissipated by the dashpots over the step: dt v C v (the kinetic energy the solve removes
    # also holds the O(dt^2 F^2 / m) overshoot of the explicit kick, which is not dissipation)
    _viscous_apply(v, seg, seg_c, u, hinge, h_c, g, Cv)
    diss = 0.0
    for n in range(N):
        diss += dt * (v[n, 0] * Cv[n, 0] + v[n, 1] * Cv[n, 1])
    return diss, it, ok


@kernel()
def _drift(dt, x, xp, v, x_build):
    """x += dt v after the kick (symplectic Euler); returns the largest squared displacement
    since the list build (m^2)."""
    d2 = 0.0
    for n in range(x.shape[0]):
        for d in range(2):
            xp[n, d] = x[n, d]
            x[n, d] += dt * v[n, d]
        d2 = max(d2, (x[n, 0] - x_build[n, 0]) ** 2 + (x[n, 1] - x_build[n, 1]) ** 2)
    return d2


@kernel()
def _kick(dt, v, f, free, vpres, m):
    for n in range(v.shape[0]):
        for d in range(2):
            v[n, d] = v[n, d] + dt * f[n, d] / m[n] if free[n, d] else vpres[n, d]


@kernel()
def euler_kv_block(nmax, dt, kv_seg_c, kv_h_c, kv_stats, x, xp, v, f, free, vpres, x_build, half_skin,
                   acc, fbuf, frange, stats, m, m_grav, gvec, fext, node_r, node_E, eta,
                   seg, seg_l0, seg_k, seg_c, seg_r, seg_E, seg_m, seg_next, seg_rod, deg,
                   owner, hinge, h_th0, h_k, h_c, nb_ptr, nb_j, nb_p, nb_row, x0, hist_xi, hist_st, cp,
                   pl, pl_mu, hist_pl, hst_pl, ind, ind_mu, hist_in, hst_in, hist_inn, hst_inn):
    """Symplectic Euler with implicit Kelvin-Voigt: kick with the elastic and contact forces
    (``seg_c``/``h_c`` zero), :func:`kv_damp` with ``kv_seg_c``/``kv_h_c``, drift. The drift
    must see the damped velocity (a Verlet half kick after the damping would move stiff
    elements at dt F / m instead of their terminal rate F / c). Same contract as
    :func:`~spongemem.engine.integrate.verlet_block`."""
    if nmax == 0:
        return 0, DONE
    hs2 = half_skin * half_skin
    for step in range(nmax):
        _kick(dt, v, f, free, vpres, m)
        de, its, ok = kv_damp(x, v, free, m, seg, kv_seg_c, hinge, kv_h_c, dt, 1e-10, 10_000)
        acc[1] += de
        kv_stats[0] += its
        if not ok:
            kv_stats[1] += 1
        _move_bodies(pl, ind, dt)
        d2 = _drift(dt, x, xp, v, x_build)
        compute_forces(x, xp, v, dt, f, fbuf, frange, stats, m, m_grav, gvec, fext, node_r, node_E, eta,
                       seg, seg_l0, seg_k, seg_c, seg_r, seg_E, seg_m, seg_next, seg_rod, deg,
                       owner, hinge, h_th0, h_k, h_c, nb_ptr, nb_j, nb_p, nb_row, x0, hist_xi, hist_st, cp,
                       pl, pl_mu, hist_pl, hst_pl, ind, ind_mu, hist_in, hst_in, hist_inn,
                       hst_inn)
        code = GUARD if _guarded(stats) else (REBUILD if d2 > hs2 else DONE)
        _book(stats, pl, ind, acc)
        if code != DONE:
            return step + 1, code
    return nmax, DONE
