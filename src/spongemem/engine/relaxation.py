"""Quasi-static relaxation of a :class:`~spongemem.engine.simulation.Simulation`: the
preconditioned path with its stall hand-over and restart, checkpoints of the mutable state, and
the FIRE and dynamic-relaxation paths (the kernels are in :mod:`~spongemem.engine.integrate`,
:mod:`~spongemem.engine.precon` and :mod:`~spongemem.engine.relax`)."""
from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from spongemem.errors import require
from spongemem.engine import integrate as ig
from spongemem.engine import precon as pc
from spongemem.engine import relax as rx


@dataclass
class RelaxResult:
    """Outcome of a quasi-static relaxation."""

    converged: bool
    iterations: int
    force_evaluations: int
    residual: float   # N
    tolerance: float  # N


def relax(sim, rtol, ftol, max_iter, method) -> RelaxResult:
    """See :meth:`Simulation.relax`."""
    tol = float(ftol) if ftol is not None else rtol * sim.force_scale
    require(tol > 0, "ftol", f"must be > 0 N, got {tol}")
    require(method in ("dr", "fire", "precon"), "method",
            f"must be 'dr', 'fire' or 'precon', got {method!r}")
    # a relaxation starts from rest; bodies that jumped are seen through their displacement
    sim.v[:] = 0.0
    its = 0
    ev0 = sim.force_evaluations
    sim._static = True
    try:
        sim._evaluate(0.0)
        loop, start = (), None
        if method == "precon":
            start = checkpoint(sim)
            its = _relax_precon(sim, tol, int(max_iter))
            if sim.last_code != ig.DONE and its < max_iter:
                # stalled (a jammed packing whose contact forces chatter): FIRE on the
                # physical masses, whose contact damping calms it, spends the rest
                sim.precon_stalls += 1
                sim.v[:] = 0.0
                method = "fire"
        if method == "fire":
            h = sim.dt_static
            fs = np.array([h, 0.25, 0.0, 2.0 * h, 0.02 * h])
            if start is None:
                loop = sim._loop(_fire_block(sim), int(max_iter) - its, fs, tol)
            else:
                its += fire_watched(sim, int(max_iter) - its, fs, tol)
                if sim.last_code != ig.DONE and \
                        ig.residual(sim.f, sim.free) > pc.RESTART * tol:
                    # still far from equilibrium: the preconditioned steps led the
                    # packing astray (contacts slid on their way; on the demo's erase
                    # check neither FIRE nor dynamic relaxation converged from where
                    # three stalls at 4e3 tolerances left it, FIRE from the start did
                    # in two): FIRE from the state the relaxation began in, with a
                    # budget of its own
                    sim.precon_restarts += 1
                    restore(sim, start)
                    its += fire_watched(sim, int(max_iter), fs, tol)
        elif method == "dr":
            p = rx.FIRE_DR
            fs = np.array([p["dt0"], p["alpha0"], 0.0, p["dtmax"], p["dtmin"], p["nmin"],
                           p["finc"], p["fdec"], p["alpha0"], p["falpha"], p["alphamin"]])
            N = sim.model.n_nodes
            sim._dr = (np.zeros((N, 2)), np.zeros((N, 2)), sim.mass_skin, np.zeros((N, 2)))
            loop = sim._loop(_fire_dr_block(sim), int(max_iter), fs, tol)
        for done in loop:
            its += done
    finally:
        sim._static = False
        sim.v[:] = 0.0
    res = float(ig.residual(sim.f, sim.free))
    return RelaxResult(sim.last_code == ig.DONE, its, sim.force_evaluations - ev0, res, tol)


def fire_watched(sim, n, fs, tol):
    """FIRE for up to ``n`` iterations in windows of ``precon.STALL_ITER``, given up (code
    MAXITER) once it chatters far from equilibrium (see ``precon.CHATTER``); returns the
    iterations done. The windows do not change the path: ``fs`` carries FIRE's state."""
    its, best, hist = 0, math.inf, []
    back = pc.CHATTER_ITER // pc.STALL_ITER        # windows in CHATTER_ITER
    while its < n:
        for done in sim._loop(_fire_block(sim), min(pc.STALL_ITER, n - its), fs, tol):
            its += done
        if sim.last_code == ig.DONE:
            break
        res = ig.residual(sim.f, sim.free)
        best = min(best, res)
        hist.append(best)
        if res > pc.CHATTER * tol and len(hist) > back and best > 0.5 * hist[-1 - back]:
            sim.last_code = ig.MAXITER
            sim.fire_given_up += 1
            break
    return its


def checkpoint(sim):
    """The positions, contact histories and energy accounts, for :func:`restore`."""
    nl = sim.neighbors
    # a list build replaces ptr, j, p and x_build; steps change xi, st and row in place
    return (sim.x.copy(), sim.acc.copy(), nl.ptr, nl.j, nl.p, nl.x_build, nl.body_build,
            nl.xi.copy(), nl.st.copy(), nl.row.copy(),
            [h.copy() for h in bodies_history(sim)])


def bodies_history(sim):
    """The tangential springs and states of the plate, floor and indenter contacts."""
    return (sim.hist_pl, sim.hst_pl, sim.hist_in, sim.hst_in, sim.hist_inn, sim.hst_inn)


def restore(sim, state):
    """Back to a :func:`checkpoint` (at rest; bodies must not have moved since)."""
    x, acc, ptr, j, p, xb, bb, xi, st, row, hist = state
    nl = sim.neighbors
    sim.x[:] = x
    sim.xp[:] = x              # (the tangential springs see x - xp as a slip increment)
    sim.v[:] = 0.0
    sim.acc[:] = acc
    nl.ptr, nl.j, nl.p, nl.x_build, nl.body_build = ptr, j, p, xb, bb
    nl.xi, nl.st, nl.row = xi.copy(), st.copy(), row.copy()
    nl.builds += 1              # the chunks' node ranges follow the list
    for h, h0 in zip(bodies_history(sim), hist):
        h[:] = h0
    sim._evaluate(0.0)


def _relax_precon(sim, tol, max_iter):
    """FIRE on the preconditioned force, refreshing P as it goes, until converged, stalled
    (no halving in ``precon.STALL_ITER`` iterations) or ``max_iter``; returns the iterations."""
    p = pc.FIRE_PRE
    fs = np.array([p["dt0"], p["alpha0"], 0.0, p["dtmax"], p["dtmin"], p["nmin"], p["finc"],
                   p["fdec"], p["alpha0"], p["falpha"], 0.0, 0.0,
                   pc.MAX_STEP * float(sim.model.seg_r.min()), 0.0, 0.0])
    N = sim.model.n_nodes
    a, x_mass, vzero = np.zeros((N, 2)), sim.x.copy(), np.zeros((N, 2))
    pre = pc.Preconditioner(sim.free)
    md, nl = sim.model, sim.neighbors
    its, best, at_best = 0, math.inf, 0
    sim.last_code = pc.REFRESH
    while sim.last_code in (pc.REFRESH, ig.MAXITER) and its < max_iter:
        res = ig.residual(sim.f, sim.free)
        if res < pc.STALL_GAIN * best:
            best, at_best = res, its
        elif its - at_best >= pc.STALL_ITER:
            break
        pl, mu_pl, ind, mu_in = sim._pack()
        pre.refresh(*pc.stiffness_triplets(
            sim.x, pc.MARGIN * sim.mass_skin, sim.cp, mu_pl, mu_in, md.seg, md.seg_k,
            md.seg_l0, md.hinge, md.h_k, nl.ptr, nl.j, nl.p, md.seg_r, md.seg_E,
            md.node_r, md.node_E, pl, ind), 2 * N)
        x_mass[:] = sim.x
        fs[10], fs[11], fs[13], fs[14] = 0.0, 0.0, 0.0, pre.payback
        for done in sim._loop(_fire_pre_block(sim), min(max_iter - its, pc.STALL_ITER), fs, tol,
                               a, x_mass, vzero, pre):
            its += done
    sim.precon_factorisations += pre.factorisations
    return its


def _fire_pre_block(sim):
    """Preconditioned FIRE as a block for :meth:`Simulation._loop`."""
    def block(n, fs, tol, a, x_mass, vzero, pre, x, xp, v, f, free, *args):
        return pc.fire_pre_block(n, fs, tol, x, xp, v, f, free, sim.neighbors.x_build,
                                 0.5 * sim.skin, sim.acc, a, x_mass, sim.mass_skin, vzero,
                                 pre.idx, pre.work, *pre.factors, *args)
    return block


def _fire_dr_block(sim):
    """FIRE on dynamic-relaxation masses as a block for :meth:`Simulation._loop`."""
    def block(n, fs, tol, x, xp, v, f, free, *args):
        return rx.fire_dr_block(n, fs, tol, x, xp, v, f, free, sim.neighbors.x_build,
                                0.5 * sim.skin, sim.acc, *sim._dr, *args)
    return block


def _fire_block(sim):
    """FIRE on the simulation's masses, as a block for :meth:`Simulation._loop`."""
    def block(n, fs, tol, x, xp, v, f, free, *args):
        return ig.fire_block(n, fs, tol, x, xp, v, f, free, sim.neighbors.x_build,
                             0.5 * sim.skin, sim.acc, *args)
    return block
