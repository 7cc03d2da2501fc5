"""Solver properties: Kelvin-Voigt viscosity, quasi-static increments, time step, mass scaling."""
import math

import numpy as np
import pytest

import spongemem as sm
from spongemem.engine import Contact, Floor, Simulation


@pytest.mark.parametrize("tau", [0.0, 4e-5])
def test_kelvin_voigt_stretch_force(tau):
    """A rod pulled at constant rate v carries EA/L (dL + tau v) (Kelvin-Voigt), not more."""
    L, r, E = 1e-3, 5e-5, 1e6
    net = sm.single_rod(L, r=r, segments=4, material=sm.Material(E=E, tau=tau), y=1e-3)
    sim = Simulation(net, floor=None, plates=False, gravity=0.0, damping=0.0,
                     viscosity="explicit")     # the dashpot force is then in sim.f
    n = net.n_nodes
    vel = 0.05                                    # m/s
    sim.fix([0])
    sim.fix([n - 1], velocity=(vel, 0.0))
    # start on the steady, uniform stretching flow so that no elastic wave is launched
    sim.v[:, 0] = vel * (net.nodes[:, 0] - net.nodes[0, 0]) / L
    sim.run(int(4e-4 / sim.dt))
    dL = sim.x[n - 1, 0] - net.nodes[n - 1, 0]
    k = E * math.pi * r * r / L
    F = -sim.f[n - 1, 0]
    assert F == pytest.approx(k * (dL + tau * vel), rel=1e-3)
    assert F - k * dL == pytest.approx(k * tau * vel, rel=0.05, abs=1e-4 * k * dL)


@pytest.mark.parametrize("method, increments", [("fire", (2, 12)), ("precon", (24, 96))])
def test_quasistatic_independent_of_increment(method, increments):
    """Frictionless compression to gamma = 0.12, just past the onset of buckling, in few or in
    many increments ends in the same state within the relaxation tolerance. Near buckling the
    honeycomb has several stable states: FIRE on the physical masses lands on the same one
    from 2 and 12 increments (but on another from 24), the preconditioned relaxation follows
    one branch from 24 increments on (0.34 % off it from 2, 0.09 % from 12)."""
    forces = []
    for n_inc in increments:
        net = sm.honeycomb(6, 4, perturbation=0.03, seed=2)
        sim = Simulation(net, contact=Contact(mu=0.0), floor=Floor(mu=0.0))
        sim.relax(method=method)
        for k in range(1, n_inc + 1):
            sim.set_gamma(0.12 * k / n_inc)
            res = sim.relax(rtol=1e-6, method=method)
            assert res.converged
        forces.append(sim.plates[1].normal_force)
    assert forces[0] == pytest.approx(forces[1], rel=1e-3)


def _sheared_honeycomb(method):
    """An 8 x 6 honeycomb held by its edge nodes (left edge fixed, right edge moved by 1 % of
    the width in x and 2 % in y; no plates, floor or gravity): a unique equilibrium."""
    net = sm.honeycomb(8, 6, perturbation=0.03, seed=3)
    sim = Simulation(net, contact=Contact(mu=0.0), floor=None, plates=False, gravity=0.0)
    x = net.nodes[:, 0]
    left = np.flatnonzero(x < x.min() + 0.5 * net.rod_radius.max())
    right = np.flatnonzero(x > x.max() - 0.5 * net.rod_radius.max())
    sim.fix(left)
    sim.fix(right)
    sim.x[right] += (-0.01 * net.width, 0.02 * net.width)
    return sim, sim.relax(rtol=1e-7, method=method)


def test_preconditioned_relaxation_finds_the_same_equilibrium_with_5x_fewer_evaluations():
    """FIRE on dynamic-relaxation masses and FIRE preconditioned by the factorised stiffness
    must agree on a unique equilibrium, and the preconditioned one must need at least 5x fewer
    force evaluations."""
    (a, ra), (b, rb) = (_sheared_honeycomb(m) for m in ("dr", "precon"))
    assert ra.converged and rb.converged
    r = float(a.network.rod_radius.mean())
    print("force evaluations: dr", ra.force_evaluations, "precon", rb.force_evaluations,
          "largest difference", np.abs(a.x - b.x).max() / r, "r")
    assert np.abs(a.x - b.x).max() < 1e-3 * r
    assert 5 * rb.force_evaluations <= ra.force_evaluations


def test_restored_checkpoint_replays_bit_for_bit():
    """A preconditioned relaxation that stalls far from equilibrium hands over to FIRE from the
    state it began in (``relaxation.checkpoint`` / ``restore``). Restoring must bring back
    every mutable part of the state: positions, the tangential histories of rod-rod, plate,
    floor and indenter contacts, the neighbour list and the energy accounts, so that the same
    steps from it give the same bits (a part left out would carry the first run's end state
    into the second)."""
    from spongemem.engine import Indenter, Plate
    from spongemem.engine.relaxation import checkpoint, restore
    net = sm.honeycomb(10, 5, l=5e-4, r=8e-5, perturbation=0.05, seed=1)
    top = float(net.nodes[:, 1].max())
    ind = Indenter(0.5 * net.width, top + 3e-4, shape="round", diameter=8e-4, mu=0.5)
    sim = Simulation(net, contact=Contact(mu=0.5), floor=Floor(mu=0.5), indenters=[ind],
                     plates=(Plate(0.0, "left", mu=0.5), Plate(net.width, "right", mu=0.5)))
    sim.plates[1].velocity[:] = (-2.0, 0.0)
    sim.run(3000)
    sim.plates[1].velocity[:] = 0.0
    sim.v[:] = 0.0
    start = checkpoint(sim)
    builds, runs = sim.neighbors.builds, []
    for _ in range(2):
        restore(sim, start)
        sim.run(3000)
        runs.append([sim.x.copy(), sim.f.copy(), sim.neighbors.xi.copy(), sim.hist_pl.copy(),
                     sim.hist_in.copy(), sim.hist_inn.copy(), sim.acc.copy()])
    cs = sim.contact_summary()
    # the runs rebuilt the list, kept contacts and slid (friction dissipated energy)
    assert sim.neighbors.builds > builds + 2 and cs["sticking"] > 0
    assert runs[0][6][0] > start[1][0]
    assert np.any(sim.hist_pl != 0) and (np.any(sim.hist_in != 0) or np.any(sim.hist_inn != 0))
    assert np.abs(runs[0][0] - start[0]).max() > 1e-3 * float(net.rod_radius.mean())
    for a, b in zip(*runs):
        np.testing.assert_array_equal(a, b)


def test_preconditioner_solves_with_the_factors_of_the_free_block():
    """lu_solve with SuperLU's factors (row and column permutations) equals a dense solve of
    the free-free block of a symmetric definite matrix, and leaves fixed DOFs at 0; the
    matrix arrives as the assembly gives it: shuffled triplets with duplicates to be summed
    and explicit zeros."""
    from spongemem.engine.precon import Preconditioner, lu_solve
    rng = np.random.default_rng(1)
    n = 40
    B = rng.standard_normal((2 * n, 2 * n)) * (rng.random((2 * n, 2 * n)) < 0.1)
    A = B @ B.T + np.eye(2 * n)
    free = np.ones((n, 2), bool)
    free[3, 1] = free[7, 0] = free[7, 1] = False
    pre = Preconditioner(free)
    rows, cols = np.nonzero(A)
    w = rng.random(rows.size)
    vals = np.concatenate([w * A[rows, cols], (1 - w) * A[rows, cols], np.zeros(50)])
    extra = rng.integers(0, 2 * n, 50)
    rows, cols = np.concatenate([rows, rows, extra]), np.concatenate([cols, cols, extra[::-1]])
    order = rng.permutation(rows.size)
    pre.refresh(rows[order], cols[order], vals[order], 2 * n)
    f = rng.standard_normal((n, 2))
    out = np.zeros((n, 2))
    lu_solve(f, out, pre.idx, pre.work, *pre.factors)
    idx = pre.idx
    ref = np.zeros(2 * n)
    ref[idx] = np.linalg.solve(A[np.ix_(idx, idx)], f.ravel()[idx])
    # the factorised matrix carries the definite shift of 1e-8 of its largest diagonal
    assert np.abs(out.ravel() - ref).max() < 1e-6 * np.abs(ref).max()
    assert np.all(out[~free] == 0.0)


def test_mass_scaling_reports_inertial_number():
    net = sm.honeycomb(4, 3)
    a = Simulation(net)
    b = Simulation(net, mass_scale=100.0)
    assert b.dt == pytest.approx(10 * a.dt, rel=1e-9)
    assert b.inertial_number(1.0) == pytest.approx(10 * a.inertial_number(1.0), rel=1e-9)
    assert a.inertial_number(1.0) < 1e-3       # 1/s loading of 0.5 mm struts is quasi-static


def _stretched_rod(tau, viscosity):
    L, r, E = 1e-3, 5e-5, 1e6
    net = sm.single_rod(L, r=r, segments=4, material=sm.Material(E=E, tau=tau), y=1e-3)
    sim = Simulation(net, floor=None, plates=False, gravity=0.0, damping=0.0, viscosity=viscosity)
    sim.fix([0])
    x0 = net.nodes.copy()
    sim.x[:, 0] = x0[0, 0] + (x0[:, 0] - x0[0, 0]) * 1.01       # 1 % uniform stretch, at rest
    sim._evaluate(0.0)
    return sim, x0, 0.01 * L


def test_implicit_kelvin_voigt_creeps_back_as_exp_minus_t_over_tau():
    """A stretched rod with tau = 2 ms far above its elastic period is overdamped: released, its
    extension decays as exp(-t / tau) (every mode of a Kelvin-Voigt rod with one tau has the
    slow rate 1 / tau). The implicit scheme runs at the elastic step, thousands of times the
    explicit one, and books all the elastic energy as viscous dissipation."""
    tau = 2e-3
    sim, x0, d0 = _stretched_rod(tau, "implicit")
    explicit = Simulation(sim.network, floor=None, plates=False, gravity=0.0, viscosity="explicit")
    assert sim.viscosity == "implicit" and sim.dt > 1000 * explicit.dt
    e0 = sim.energies()["stretch"]
    for t_end in (0.5 * tau, tau):
        sim.run(int(round((t_end - sim.time) / sim.dt)))
        d = sim.x[-1, 0] - x0[-1, 0]
        assert d / d0 == pytest.approx(math.exp(-sim.time / tau), rel=0.01)
    e = sim.energies()
    assert e["stretch"] + e["kinetic"] + e["dissipated_viscous"] == pytest.approx(e0, rel=1e-3)


def test_implicit_and_explicit_kelvin_voigt_agree():
    """Where the explicit step is affordable (tau = 20 us, underdamped), both schemes follow
    the same damped ringing of the released rod."""
    out = []
    for mode in ("explicit", "implicit"):
        sim, x0, d0 = _stretched_rod(2e-5, mode)
        trace = []
        for t in np.linspace(1e-5, 6e-5, 6):
            sim.run(int(round((t - sim.time) / sim.dt)))
            trace.append((sim.x[-1, 0] - x0[-1, 0]) / d0)
        out.append(np.array(trace))
    assert np.max(np.abs(out[0] - out[1])) < 0.02


def test_fire_after_a_stall_gives_up_only_when_it_chatters():
    """FIRE after a preconditioned stall runs in windows (``relaxation.fire_watched``): on a
    relaxation that converges the windows change nothing (same iterations, same bits as one
    uninterrupted run), and one that cannot get nearer equilibrium (here a tolerance below
    rounding) is given up after about ``precon.CHATTER_ITER`` iterations, not the budget."""
    import spongemem.engine.integrate as ig
    import spongemem.engine.precon as pc
    from spongemem.engine.relaxation import _fire_block, checkpoint, fire_watched, restore
    net = sm.honeycomb(6, 4, perturbation=0.05, seed=2)
    sim = Simulation(net, contact=Contact(mu=0.5), floor=Floor(mu=0.5))
    sim.set_gamma(0.08)
    sim._static = True
    sim._evaluate(0.0)
    start = checkpoint(sim)
    tol = 1e-4 * sim.force_scale
    h = sim.dt_static
    runs = []
    for watched in (False, True):
        restore(sim, start)
        fs = np.array([h, 0.25, 0.0, 2.0 * h, 0.02 * h])
        if watched:
            its = fire_watched(sim, 50_000, fs, tol)
        else:
            its = sum(sim._loop(_fire_block(sim), 50_000, fs, tol))
        assert sim.last_code == ig.DONE
        runs.append((its, sim.x.copy()))
    assert runs[0][0] == runs[1][0] > pc.STALL_ITER
    np.testing.assert_array_equal(runs[0][1], runs[1][1])
    assert sim.fire_given_up == 0
    # down to rounding (the best residual halves in every window on the way), then stuck
    fs = np.array([h, 0.25, 0.0, 2.0 * h, 0.02 * h])
    first = fire_watched(sim, 50_000, fs, 1e-30)
    assert sim.last_code == ig.MAXITER and sim.fire_given_up == 1 and first < 50_000
    its = fire_watched(sim, 50_000, fs, 1e-30)
    assert sim.last_code == ig.MAXITER and sim.fire_given_up == 2
    assert pc.CHATTER_ITER < its <= pc.CHATTER_ITER + 2 * pc.STALL_ITER
