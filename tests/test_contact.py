"""Coulomb stick and slip of the Cundall-Strack contact law, against floor, rod and indenter.

True stick: below mu F_n the contact point must not creep, i.e. the tangential displacement
stays at the elastic value F_t / k_t of the tangential spring, whatever the duration.
"""
import math

import numpy as np
import pytest

from spongemem import Material
from spongemem.engine import Contact, Floor, Indenter, Simulation
from spongemem.network import from_graph

from chains import chain_network

L = 1e-3          # segment length, m
R = 5e-5          # rod radius, m
MU = 0.5
FN = 1e-5         # normal load, N
MAT = Material(E=1e6)


def _net(points, edges):
    return from_graph(np.array(points, float), np.array(edges), rod_length=L, segments=1,
                      radius=R, material=MAT, width=10 * L, height=10 * L)


def _case(kind):
    """Build the set-up; returns (sim, loaded nodes, tangent unit vector, k_t per loaded node).

    Every rod here is one segment long except the rigidly held base rod of the "rod" case."""
    c = Contact(mu=MU, damping=0.3)
    b = 2 * R
    if kind == "floor":                  # a segment lying on the floor
        net = _net([(2 * L, R), (3 * L, R)], [(0, 1)])
        sim = Simulation(net, contact=c, floor=Floor(mu=MU), plates=False, gravity=0.0)
        nodes = list(net.rod(0))
        kt = c.tangential * 2 * c.stiffness * MAT.E * b
    elif kind == "rod":                  # a vertical segment standing on a fixed rod
        # between two of the rod's nodes (a touch of two nodes is counted from both), starting
        # 3 r clear of it (rods that touch in the pristine network repel only closer than
        # contact.rest_fraction of their pristine distance)
        net = _net([(0, 3 * L), (4 * L, 3 * L), (2.5 * L, 3 * L + 5 * R),
                    (2.5 * L, 4 * L + 5 * R)], [(0, 1), (2, 3)])
        sim = Simulation(net, contact=c, floor=None, plates=False, gravity=0.0)
        sim.fix(net.rod(0))              # the base rod is rigidly held, all its nodes
        nodes = [int(net.rod(1)[0])]
        kt = c.tangential * c.stiffness * MAT.E * b
    else:                                # a vertical segment pushed up against an indenter
        shape = "flat" if kind == "indenter" else "round"
        ind = Indenter(2 * L, 3 * L + R, shape=shape, diameter=2 * L, width=2 * L, mu=MU)
        net = _net([(2 * L, 2 * L), (2 * L, 3 * L)], [(0, 1)])
        sim = Simulation(net, contact=c, floor=None, plates=False, gravity=0.0, indenters=[ind])
        nodes = [int(net.rod(0)[-1])]
        kt = c.tangential * 2 * c.stiffness * MAT.E * b
    return sim, nodes, np.array([1.0, 0.0]), kt


@pytest.mark.parametrize("kind", ["floor", "rod", "indenter", "round"])
def test_true_stick_below_cap(kind):
    sim, nodes, t, kt = _case(kind)
    # a free segment standing on a contact can swing like a pendulum, and its inertial forces
    # would load the contact; mass-proportional damping (zero at rest) lets it settle
    sim.damping = 1e-3 / sim.dt
    n = len(nodes)
    sim.fext[nodes] = normal_load(kind) * FN / n
    sim.relax(ftol=1e-6 * FN)
    x0 = sim.x[nodes].copy()
    ft = 0.99 * MU * FN
    ramp = 20_000
    for k in range(200):                 # slow ramp of the tangential load
        sim.fext[nodes] = normal_load(kind) * FN / n + t * ft * (k + 1) / 200 / n
        sim.run(ramp // 200)
    slips = []
    for _ in range(10):                  # hold for 1e5 steps
        sim.run(10_000)
        u = (sim.x[nodes] - x0) @ t
        slips.append(np.max(np.abs(u - ft / n / kt)))
    if kind == "round":
        # on a curved surface the tangent turns as the spring stretches, so the x-displacement
        # differs from F_t / k_t by a geometric ~F_n F_t / (k_t^2 R); what must not happen is creep
        assert max(slips) < 1e-8 * L
        slips = [abs(s - slips[0]) for s in slips]
    assert max(slips) < 1e-9 * L, (kind, slips)
    # the contact really carries the tangential load and sticks
    assert sim.contact_summary()["sliding"] == 0


def normal_load(kind):
    return np.array([0.0, 1.0]) if kind in ("indenter", "round") else np.array([0.0, -1.0])


@pytest.mark.parametrize("kind", ["floor", "rod", "indenter"])
def test_slides_above_cap(kind):
    sim, nodes, t, kt = _case(kind)
    n = len(nodes)
    sim.fext[nodes] = normal_load(kind) * FN / n
    sim.relax(ftol=1e-6 * FN)
    x0 = sim.x[nodes].copy()
    sim.fext[nodes] += t * 1.01 * MU * FN / n
    sim.run(20_000)
    u = float(np.mean((sim.x[nodes] - x0) @ t))
    # far beyond the elastic displacement: it slides
    assert u > 100 * MU * FN / n / kt, (kind, u)


def test_history_rotates_and_drops():
    """A sticking rod-rod contact keeps its spring while the contact point moves along the
    segments and the normal turns, and the history is dropped when the contact opens."""
    sim, nodes, t, kt = _case("rod")
    sim.fext[nodes] = np.array([0.0, -FN])
    sim.relax(ftol=1e-6 * FN)            # settle onto the rod first (it starts 3 r above it)
    sim.fext[nodes] += t * 0.5 * MU * FN
    sim.run(20_000)
    pairs, state, xi = sim.neighbors.pairs_in_contact()
    assert len(pairs) == 1 and state[0] == 1
    assert abs(abs(xi[0]) * kt - 0.5 * MU * FN) < 1e-3 * MU * FN
    sim.fext[nodes] = np.array([0.0, 5 * FN])   # pull it off
    sim.run(5_000)
    pairs, state, xi = sim.neighbors.pairs_in_contact()
    assert len(pairs) == 0
    assert np.all(sim.neighbors.xi == 0.0)


def _tip_over(junction):
    """A straight rod along x through node 1 (two segments of length h) and a one-segment
    probe rod (nodes 3, 4) standing on it from below; with ``junction`` node 1 is a T
    junction: a third rod (node 1 to 5) leaves it upwards, away from the probe."""
    h = 2.5e-4
    nodes = [[-h, 0.0], [0.0, 0.0], [h, 0.0], [0.0, -5 * R], [0.0, -5 * R - h], [0.0, h]]
    if junction:
        net = chain_network(nodes, [[0, 1], [1, 2], [3, 4], [1, 5]],
                            [(1, [(0, 1), (1, 0), (3, 0)])], r=R, E=MAT.E)
    else:
        net = chain_network(nodes[:5], [[0, 1, 2], [3, 4]], r=R, E=MAT.E)
    return Simulation(net, contact=Contact(mu=0.0, damping=0.0), floor=None, plates=False,
                      gravity=0.0), h


def test_friction_on_a_junction_is_continuous():
    """A rod tip pressed on a T junction (0.1 r overlap) and shifted sideways by 1e-4 r since
    the last evaluation: the tangential spring force is that of one contact, k_t du, right
    over the junction node (three rods share the touch, 1/3 each) and just beside it (one rod
    touches between nodes and gives back 2/3 of the node's overlap; its friction weighs the
    same share less). Without that share its spring made the force jump to 5/3 k_t du."""
    from spongemem.engine.contact import CP_MUK, CP_MUS
    sim, h = _tip_over(True)
    sim.cp[CP_MUS] = sim.cp[CP_MUK] = 0.5
    kn, d, du = sim.cp[0] * MAT.E, 2 * R - 0.1 * R, 1e-4 * R
    for xp in (0.0, -1e-6 * R, 1e-6 * R):
        sim.x[3] = [xp, -d]
        sim.x[4] = [xp, -d - h]
        sim.neighbors.build(sim.x)
        sim.neighbors.xi[:] = 0.0
        sim.neighbors.st[:] = 0
        sim.xp[:] = sim.x
        sim.xp[3:5, 0] -= du
        sim._evaluate(0.0)
        Ft = (sim.f[3] + sim.f[4])[0]
        assert Ft == pytest.approx(-sim.cp[1] * kn * du, rel=1e-3), xp


@pytest.mark.parametrize("turn_deg", [40, 90, 120])
def test_two_corners_touch_once(turn_deg):
    """Two rods bent by ``turn_deg`` at an interior node, convex sides facing, the two nodes
    pressed together with an overlap of 0.1 r: each lies deep in the other's normal cone, both
    count the touch, and the weights share it out (1/2 each) to exactly one contact's force
    along the line of the nodes (a cone of an interior node taken for none dropped both
    touches: no force at all, and overlaps of 0.65 r in the demo's packing). Below a bend of
    about 30 degrees the nodes are no longer deep in each other's (narrow) cones at this
    distance, and the two touches weigh more than one together (at a straight rod, 2)."""
    h, th = 2.5e-4, np.radians(180 - turn_deg) / 2
    u = h * np.array([np.sin(th), -np.cos(th)])
    d = 2 * R - 0.1 * R
    nodes = np.array([[-u[0], u[1]], [0.0, 0.0], [u[0], u[1]],
                      [-u[0], d - u[1]], [0.0, d], [u[0], d - u[1]]])
    apart = nodes + np.repeat([[0.0, 0.0], [0.0, 10 * R]], 3, axis=0)  # pristine: clear
    net = chain_network(apart, [[0, 1, 2], [3, 4, 5]], r=R, E=MAT.E)
    sim = Simulation(net, contact=Contact(mu=0.0, damping=0.0), floor=None, plates=False,
                     gravity=0.0)
    sim.x[:] = nodes
    sim.xp[:] = sim.x
    sim.neighbors.build(sim.x)
    sim._evaluate(0.0)
    kn = sim.cp[0] * MAT.E
    F = sim.f[3:].sum(0)
    assert abs(F[1] / (kn * 0.1 * R) - 1) < 1e-9
    assert abs(F[0]) < 1e-9 * F[1]
    assert sim.energies()["contact_normal"] == pytest.approx(0.5 * kn * (0.1 * R) ** 2,
                                                             rel=1e-9)


@pytest.mark.parametrize("overlap", [0.02, 0.1])
@pytest.mark.parametrize("junction", [False, True])
def test_contact_uniform_along_a_rod(junction, overlap):
    """A rod tip pressed with a fixed overlap (in r) on a straight rod feels the same normal
    force, with no tangential part, wherever it is: also across the rod's interior node, where
    the node's own touch of the tip must not count as a second contact (it doubled the force
    within 0.28 r of the node at 0.02 r overlap, 0.6 r at 0.1 r), and across a junction of
    three rods, where the tip touches the node once and not once per rod (4 x the force right
    under the node: three end caps and the node's touch)."""
    sim, h = _tip_over(junction)
    kn, d = sim.cp[0] * MAT.E, 2 * R - overlap * R
    for xp in np.linspace(-1.0, 1.0, 17) * R:
        sim.x[3] = [xp, -d]
        sim.x[4] = [xp, -d - h]
        sim.xp[:] = sim.x
        sim.neighbors.build(sim.x)
        sim._evaluate(0.0)
        F = sim.f[3] + sim.f[4]
        assert abs(np.linalg.norm(F) / (kn * overlap * R) - 1) < 1e-9, xp
        assert abs(F[0]) < 1e-9 * abs(F[1]), xp
        assert np.abs(sim.f.sum(0)).max() < 1e-9 * abs(F[1])     # action and reaction
        if not junction:
            assert sim.contact_summary()["contacts"] == 1


def test_rest_clearance_bounds_the_cut_clearance():
    """The row skip's clearance of a pair with a cut contact distance is a lower bound of
    min_t |x_n - s(t)| - rest d0(S(t)) over the segment (S = geometry.end_flat, the material
    point the contact distance takes), and within L / REST_SAMPLES of it."""
    from spongemem.engine.geometry import END_WINDOW, end_flat
    from spongemem.engine.neighbors import REST_SAMPLES, _rest_clearance
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 1.0, 4001)
    for _ in range(300):
        x0 = rng.normal(size=(3, 2))
        x = x0 + 0.3 * rng.normal(size=(3, 2))
        rest = rng.uniform(0.2, 0.9)
        s = x[1] + t[:, None] * (x[2] - x[1])
        s0 = x0[1] + np.array([end_flat(v)[0] for v in t])[:, None] * (x0[2] - x0[1])
        h = np.linalg.norm(x[0] - s, axis=1) - rest * np.linalg.norm(x0[0] - s0, axis=1)
        L = np.linalg.norm(x[2] - x[1]) + rest * np.linalg.norm(x0[2] - x0[1]) / (1 - END_WINDOW)
        g = _rest_clearance(x, x0, 0, 1, 2, rest)
        assert g <= h.min() + 1e-12
        assert g >= h.min() - L / REST_SAMPLES


def _history(sim):
    """The arrays a force evaluation updates besides the forces: the previous positions and
    every contact's tangential spring and state."""
    nl = sim.neighbors
    return (sim.xp, nl.xi, nl.st, sim.hist_pl, sim.hst_pl, sim.hist_in, sim.hst_in,
            sim.hist_inn, sim.hst_inn)


def test_row_skip_changes_no_force():
    """Rows the force kernels skip (clear of contact since the list build, by the bound on
    how far their nodes moved) add nothing: the forces, energies and contact counts are the
    same with every row evaluated. On thick rods (r / l = 0.16, the demo's), where every
    candidate pair has its contact distance cut by the pristine one, most rows are skipped."""
    import spongemem as sm
    from spongemem.engine import Plate
    from spongemem.engine.kernels import compute_forces
    from spongemem.engine.neighbors import NB_GAP
    net = sm.honeycomb(10, 5, l=5e-4, r=8e-5, perturbation=0.05, seed=1)
    sim = Simulation(net, contact=Contact(mu=0.5), floor=Floor(mu=0.5), threads=1,
                     plates=(Plate(0.0, "left", mu=0.5), Plate(net.width, "right", mu=0.5)))
    sim.plates[1].velocity[:] = (-2.0, 0.0)       # to gamma = 0.57 in 6000 steps
    sim.run(6000)
    sim.plates[1].velocity[:] = 0.0
    sim.run(300)
    nl = sim.neighbors
    assert sim.contact_summary()["contacts"] > 20 and np.max(nl.row[:, 3]) > 0
    # the Verlet node pass keeps each node's largest squared displacement since the build
    disp2 = ((sim.x - nl.x_build) ** 2).sum(axis=1)
    assert np.all(nl.row[:, 3] >= disp2 * (1 - 1e-12)) and np.max(disp2) > 0
    pl, mu_pl, ind, mu_in = sim._pack()
    saved = [a.copy() for a in _history(sim)]
    out = []
    for skip in (True, False):
        for a, b in zip(_history(sim), saved):
            a[:] = b
        row = nl.row.copy()
        if not skip:
            nl.row[:, NB_GAP] = -np.inf
        else:
            d = np.sqrt(np.max(nl.row[:, 3]))
            skipped = np.mean(nl.row[:, NB_GAP] - d > np.sqrt(nl.row[:, 3]))
        f = np.zeros_like(sim.f)
        compute_forces(sim.x, sim.xp, sim.v, sim.dt, f, *sim._args(pl, mu_pl, ind, mu_in))
        out.append((f, sim.stats_raw.copy(), nl.xi.copy(), nl.st.copy()))
        nl.row[:] = row
    for a, b in zip(*out):
        np.testing.assert_array_equal(a, b)
    assert skipped > 0.3        # (0.48 here; none with the sum of the radii as the bound)


@pytest.mark.threads
@pytest.mark.parametrize("shape", ["round", "flat"])
def test_chunk_write_ranges_cover_every_write(monkeypatch, shape):
    """Of two work chunks, each zeroes and writes only its range of nodes of its own force
    buffer (Simulation.touched_ranges): with every buffer's range the whole network instead,
    the forces are the same, so no write falls outside a range. And two chunks give the
    forces of one, to rounding."""
    import numba
    import spongemem as sm
    from spongemem.engine import Plate
    from spongemem.engine.kernels import compute_forces
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs two threads")
    monkeypatch.setattr(Simulation, "NODES_PER_CHUNK", 100)
    net = sm.honeycomb(10, 5, l=5e-4, r=8e-5, perturbation=0.05, seed=1)
    top = float(net.nodes[:, 1].max())
    ind = Indenter(0.5 * net.width, top + 4e-4 - 1e-4, shape=shape, diameter=8e-4,
                   width=8e-4)
    sims = [Simulation(net, contact=Contact(mu=0.5), floor=Floor(mu=0.5), threads=t,
                       plates=(Plate(0.0, "left", mu=0.5), Plate(net.width, "right", mu=0.5)),
                       indenters=[ind]) for t in (2, 1)]
    for sim in sims:
        sim.plates[1].velocity[:] = (-2.0, 0.0)
        sim.run(5000)
    sim = sims[0]
    N = sim.model.n_nodes
    fr = sim.touched_ranges()
    assert sim.chunks == 2 and (fr[:, 1] - fr[:, 0]).max() < 0.8 * N
    assert sim.contact_summary()["contacts"] > 5 and abs(sim.indenters[0].force[1]) > 0
    pl, mu_pl, ind_, mu_in = sim._pack()
    saved = [a.copy() for a in _history(sim)]
    out = []
    for full in (False, True):
        for a, b in zip(_history(sim), saved):
            a[:] = b
        args = list(sim._args(pl, mu_pl, ind_, mu_in))
        if full:
            args[1] = fr.copy()
            args[1][:, 0], args[1][:, 1] = 0, N
        sim.fbuf[:] = np.nan             # stale values outside a range would show
        f = np.zeros_like(sim.f)
        compute_forces(sim.x, sim.xp, sim.v, sim.dt, f, *args)
        out.append(f)
    np.testing.assert_array_equal(out[0], out[1])
    assert np.isfinite(out[0]).all()
    # the same motion on one chunk: the same forces to rounding (the runs diverge slowly)
    f1 = sims[1].f
    scale = np.abs(f1).max()
    assert np.abs(sims[0].f - f1).max() < 1e-3 * scale


@pytest.mark.parametrize("shape, side", [("round", "below"), ("round", "beside"),
                                         ("flat", "below")])
def test_indenter_touches_exactly_at_its_reach(shape, side):
    """The indenter kernel rejects segments whose bounding box is beyond reach before its
    exact test. An axis-aligned segment makes that box tight: a segment (or, under a flat
    punch, its end node) 1e-7 of the reach inside it must be pushed, 1e-7 outside it not."""
    D = 2 * L
    for s, touching in ((1.0, True), (-1.0, False)):
        ind = Indenter(2 * L, 3 * L, shape=shape, diameter=D, width=D, mu=MU)
        gap = (0.5 * D + R if shape == "round" else R) * (1.0 - s * 1e-7)
        if shape == "flat":             # a vertical segment, its top node under the face
            pts = [(2.2 * L, 3 * L - gap - L), (2.2 * L, 3 * L - gap)]
        elif side == "below":           # a horizontal segment under the cylinder
            pts = [(1.5 * L, 3 * L + 0.5 * D - gap), (2.5 * L, 3 * L + 0.5 * D - gap)]
        else:                           # a vertical segment beside it, at the centre's height
            pts = [(2 * L + gap, 3 * L), (2 * L + gap, 3 * L + D)]
        net = _net(pts, [(0, 1)])
        sim = Simulation(net, contact=Contact(mu=MU), floor=None, plates=False, gravity=0.0,
                         indenters=[ind])
        sim._evaluate(0.0)
        push = np.hypot(*sim.indenters[0].force)
        if touching:
            assert push > 0.0, (shape, side)
        else:
            assert push == 0.0, (shape, side, push)
