"""Quasi-static relaxation: FIRE 2.0 on dynamic-relaxation (fictitious) masses, in numba.

Dynamic relaxation (Underwood 1983) finds a static equilibrium by running damped fictitious
dynamics whose masses are chosen for fast convergence, not for physics: the equilibrium
f(x) = 0 does not depend on them. Here each node gets the mass m_n = sum_j |K_nj| (its
Gershgorin row of the stiffness: stretching, bending, and the contacts it actually has, rod-rod
and with bodies), so that every node runs at its own stable step (omega_n^2 <= 1 in fictitious
time) instead of the whole network at the step of its stiffest, lightest node. The masses are
refreshed whenever a node has moved by half of ``mass_skin`` (the margin within which nearby
pairs already count as contacts), so a contact that closes finds its node already heavy.

What the relaxation preserves: only the end state is physical. Velocity-dependent forces
(Kelvin-Voigt, contact and numerical damping) are not applied (they vanish at rest), the
tangential springs see the true increments of relative displacement along the relaxation path
(friction history stays exact for that path), and bodies hold still. With Cundall-Strack
friction the path matters, so load in small increments; for frictionless contact the end state
is the same equilibrium as that of damped dynamics, within the force tolerance.
"""
from __future__ import annotations

import math

import numpy as np

from spongemem.engine.contact import punch_offset
from spongemem.engine.geometry import point_seg_offset
from spongemem.engine.integrate import DONE, MAXITER, REBUILD, _book, fire_adapt, residual
from spongemem.engine.jit import kernel
from spongemem.engine.kernels import CP_KN, CP_KT, CP_MUS, compute_forces
from spongemem.engine.neighbors import NB_DC, NB_KN

# FIRE 2.0 parameters in fictitious time (stable step 2)
FIRE_DR = {"dt0": 0.5, "dtmax": 1.2, "dtmin": 0.01, "nmin": 5.0, "finc": 1.1, "fdec": 0.5,
           "alpha0": 0.1, "falpha": 0.99, "alphamin": 0.0}


@kernel(inline="always")
def _body_dist(px, py, ind, k):
    """Distance (m) from a point to indenter k's surface."""
    if ind[k, 0] == 0.0:
        return math.sqrt((px - ind[k, 1]) ** 2 + (py - ind[k, 2]) ** 2) - ind[k, 3]
    dx, dy = punch_offset(px, py, ind, k)
    return math.sqrt(dx * dx + dy * dy)


@kernel(inline="always")
def _rowsum(u0, u1):
    return abs(u0) + abs(u1)


@kernel()
def dr_masses(x, margin, cp, pl_mu, seg, seg_k, seg_l0, hinge, h_k, h_th0, nb_ptr, nb_j, nb_p,
              seg_r, seg_E, node_r, node_E, pl, ind, out):
    """Fictitious masses per degree of freedom (N/m, per unit fictitious time squared): the
    Gershgorin row sums sum_j |K_ij| of the stiffness at ``x``, element by element. Stretching
    (with its geometric part |T|/L), bending (Gauss-Newton part and a bound on the curvature
    part), and every rod-rod or body contact closer than its contact distance plus ``margin``
    (m), with its tangential spring where friction can stick."""
    N = x.shape[0]
    kt = cp[CP_KT] if cp[CP_MUS] > 0.0 else 0.0
    out[:, :] = 0.0
    for q in range(seg.shape[0]):
        a, b = seg[q, 0], seg[q, 1]
        dx, dy = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1]
        L = math.sqrt(dx * dx + dy * dy)
        ux, uy = dx / L, dy / L
        k = seg_k[q]
        geo = 2.0 * abs(k * (L - seg_l0[q])) / L
        s = _rowsum(ux, uy)
        for nn in (a, b):
            out[nn, 0] += 2.0 * k * abs(ux) * s + 2.0 * geo
            out[nn, 1] += 2.0 * k * abs(uy) * s + 2.0 * geo
    for q in range(hinge.shape[0]):
        a, b, c = hinge[q, 0], hinge[q, 1], hinge[q, 2]
        e1x, e1y = x[b, 0] - x[a, 0], x[b, 1] - x[a, 1]
        e2x, e2y = x[c, 0] - x[b, 0], x[c, 1] - x[b, 1]
        cs, sn = h_th0[q, 0], h_th0[q, 1]
        rx, ry = cs * e1x - sn * e1y, sn * e1x + cs * e1y
        dth = math.atan2(rx * e2y - ry * e2x, rx * e2x + ry * e2y)
        i1 = 1.0 / (e1x * e1x + e1y * e1y)
        i2 = 1.0 / (e2x * e2x + e2y * e2y)
        gax, gay = -e1y * i1, e1x * i1
        gcx, gcy = -e2y * i2, e2x * i2
        gbx, gby = -gax - gcx, -gay - gcy
        tot = _rowsum(gax, gay) + _rowsum(gbx, gby) + _rowsum(gcx, gcy)
        kb = h_k[q]
        curv = 4.0 * abs(kb * dth) * (i1 + i2)
        out[a, 0] += kb * abs(gax) * tot + curv
        out[a, 1] += kb * abs(gay) * tot + curv
        out[b, 0] += kb * abs(gbx) * tot + curv
        out[b, 1] += kb * abs(gby) * tot + curv
        out[c, 0] += kb * abs(gcx) * tot + curv
        out[c, 1] += kb * abs(gcy) * tot + curv
    for n in range(N):
        for e in range(nb_ptr[n], nb_ptr[n + 1]):
            j = nb_j[e]
            c, d = seg[j, 0], seg[j, 1]
            _, dx, dy = point_seg_offset(x[n, 0], x[n, 1], x[c, 0], x[c, 1], x[d, 0], x[d, 1])
            lim = abs(nb_p[e, NB_DC]) + margin
            dd = dx * dx + dy * dy
            if dd < lim * lim:
                kn = nb_p[e, NB_KN]
                if dd > 0.0:
                    r = math.sqrt(dd)
                    nx, ny = dx / r, dy / r
                else:
                    nx, ny = 1.0, 1.0
                s = _rowsum(nx, ny)
                w0 = 2.0 * (kn * abs(nx) * s + kt * kn * abs(ny) * s)
                w1 = 2.0 * (kn * abs(ny) * s + kt * kn * abs(nx) * s)
                for nn in (n, c, d):
                    out[nn, 0] += w0
                    out[nn, 1] += w1
    for n in range(N):
        kw = 2.0 * cp[CP_KN] * node_E[n]
        for p in range(pl.shape[0]):
            gap = (x[n, 0] - pl[p, 0]) * pl[p, 2] + (x[n, 1] - pl[p, 1]) * pl[p, 3]
            if gap < node_r[n] + margin:
                nx, ny = pl[p, 2], pl[p, 3]
                ktp = cp[CP_KT] if pl_mu[p, 0] > 0.0 else 0.0
                s = _rowsum(nx, ny)
                out[n, 0] += kw * (abs(nx) * s + ktp * abs(ny) * s)
                out[n, 1] += kw * (abs(ny) * s + ktp * abs(nx) * s)
    for k in range(ind.shape[0]):
        for i in range(seg.shape[0]):
            a, b = seg[i, 0], seg[i, 1]
            hl = 0.5 * math.sqrt((x[b, 0] - x[a, 0]) ** 2 + (x[b, 1] - x[a, 1]) ** 2)
            dmin = min(_body_dist(x[a, 0], x[a, 1], ind, k), _body_dist(x[b, 0], x[b, 1], ind, k))
            if dmin - hl < seg_r[i] + margin:   # some point of the segment may touch
                kw = 2.0 * (1.0 + cp[CP_KT]) * 2.0 * 2.0 * cp[CP_KN] * seg_E[i]
                for nn in (a, b):
                    out[nn, 0] += kw
                    out[nn, 1] += kw
    for n in range(N):   # a node without elements keeps a finite mass
        for d in range(2):
            if out[n, d] <= 0.0:
                out[n, d] = 1e-300


@kernel()
def _sync2(x, xp, x_build, x_mass):
    """xp = x; the largest squared displacements (m^2) since the list build and since the last
    mass update."""
    d1 = 0.0
    d2 = 0.0
    for n in range(x.shape[0]):
        xp[n, 0] = x[n, 0]
        xp[n, 1] = x[n, 1]
        d1 = max(d1, (x[n, 0] - x_build[n, 0]) ** 2 + (x[n, 1] - x_build[n, 1]) ** 2)
        d2 = max(d2, (x[n, 0] - x_mass[n, 0]) ** 2 + (x[n, 1] - x_mass[n, 1]) ** 2)
    return d1, d2


@kernel()
def fire_dr_block(nmax, fs, ftol, x, xp, v, f, free, x_build, half_skin, acc, mdr, x_mass,
                  margin, vzero, fbuf, frange, stats, m, m_grav, gvec, fext, node_r, node_E, eta,
                  seg, seg_l0, seg_k, seg_c, seg_r, seg_E, seg_m, seg_next, seg_rod, deg, owner,
                  hinge, h_th0, h_k, h_c, nb_ptr, nb_j, nb_p, nb_row, x0, hist_xi, hist_st, cp,
                  pl, pl_mu, hist_pl, hst_pl, ind, ind_mu, hist_in, hst_in, hist_inn, hst_inn):
    """FIRE 2.0 (Guenole et al., Comput. Mater. Sci. 175, 109584, 2020) on the fictitious
    masses ``mdr`` (see the module docstring) until the largest free nodal force is below
    ``ftol`` (N). ``fs`` = [dt, alpha, n_positive, dt_max, dt_min, n_min, f_inc, f_dec,
    alpha0, f_alpha] is the persistent minimiser state, times in units where the stiffest
    mode of every node has omega <= 1. Forces are evaluated at rest (``vzero``)."""
    N = x.shape[0]
    dt, alpha, npos, dtmax, dtmin = fs[0], fs[1], fs[2], fs[3], fs[4]
    nmin, finc, fdec, alpha0, falpha, amin = fs[5], fs[6], fs[7], fs[8], fs[9], fs[10]
    dr_masses(x, margin, cp, pl_mu, seg, seg_k, seg_l0, hinge, h_k, h_th0, nb_ptr, nb_j, nb_p,
              seg_r, seg_E, node_r, node_E, pl, ind, mdr)
    x_mass[:, :] = x
    hm2 = 0.25 * margin * margin
    for it in range(nmax):
        if residual(f, free) < ftol:
            fs[0], fs[1], fs[2] = dt, alpha, npos
            return it, DONE
        dt, alpha, npos, _ = fire_adapt(x, v, f, free, dt, alpha, npos, nmin, finc, fdec, dtmax,
                                        dtmin, alpha0, falpha, amin)
        vn2 = 0.0
        an2 = 0.0
        for n in range(N):
            for d in range(2):
                if free[n, d]:
                    a = f[n, d] / mdr[n, d]
                    v[n, d] += dt * a
                    vn2 += v[n, d] * v[n, d]
                    an2 += a * a
        if an2 > 0.0:
            sc = alpha * math.sqrt(vn2 / an2)
            for n in range(N):
                for d in range(2):
                    if free[n, d]:
                        v[n, d] = (1.0 - alpha) * v[n, d] + sc * f[n, d] / mdr[n, d]
                        x[n, d] += dt * v[n, d]
        compute_forces(x, xp, vzero, 0.0, f, fbuf, frange, stats, m, m_grav, gvec, fext, node_r,
                       node_E, 0.0, seg, seg_l0, seg_k, seg_c, seg_r, seg_E, seg_m, seg_next,
                       seg_rod, deg, owner, hinge, h_th0, h_k, h_c, nb_ptr, nb_j, nb_p, nb_row, x0, hist_xi,
                       hist_st, cp, pl, pl_mu, hist_pl, hst_pl, ind, ind_mu, hist_in, hst_in,
                       hist_inn, hst_inn)
        code = _book(stats, pl, ind, acc)
        d1, d2 = _sync2(x, xp, x_build, x_mass)
        if code == DONE and d1 > half_skin * half_skin:
            code = REBUILD
        if code != DONE:
            fs[0], fs[1], fs[2] = dt, alpha, npos
            return it + 1, code
        if d2 > hm2:
            dr_masses(x, margin, cp, pl_mu, seg, seg_k, seg_l0, hinge, h_k, h_th0, nb_ptr, nb_j,
                      nb_p, seg_r, seg_E, node_r, node_E, pl, ind, mdr)
            x_mass[:, :] = x
    fs[0], fs[1], fs[2] = dt, alpha, npos
    return nmax, MAXITER
