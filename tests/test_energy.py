"""Invariants of the explicit integrator: energy conservation and determinism."""
import os
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest

import spongemem as sm
from spongemem.engine import Contact, Floor, Plate, Simulation

from chains import chain_network


def _flying_honeycomb():
    net = sm.honeycomb(4, 3, l=5e-4, r=5e-5, segments=4, perturbation=0.05, seed=3)
    wall = Plate(net.width + 2e-4, "right", mu=0.0)
    far = Plate(-1.0, "left", mu=0.0)
    # a hard hit (2 m/s, 7 % of the bar-wave speed) with the time step at a quarter of the
    # Gershgorin stability bound: Verlet's energy error falls ~3x per halving of the step
    sim = Simulation(net, contact=Contact(mu=0.0, damping=0.0), floor=None, plates=(far, wall),
                     gravity=0.0, safety=0.25)
    sim.v[:, 0] = 2.0     # m/s towards the wall
    return sim


def test_energy_conserved_through_wall_and_self_contact():
    sim = _flying_honeycomb()
    sim._evaluate(0.0)
    e0 = sim.total_energy()
    worst, rod_contacts, wall_hit = 0.0, 0, False
    for _ in range(500):
        sim.run(200)
        worst = max(worst, abs(sim.total_energy() - e0) / e0)
        rod_contacts = max(rod_contacts, sim.contact_summary()["contacts"])
        wall_hit |= sim.plates[1].normal_force > 0
    assert sim.steps == 100_000
    assert wall_hit and rod_contacts > 0, "the run must exercise wall and rod-rod contact"
    assert sim.v[:, 0].mean() < 0, "it bounced"
    assert worst < 1e-3, worst


def test_energy_check_can_fail():
    """With contact damping on, the same collision loses energy beyond the tolerance."""
    sim = _flying_honeycomb()
    sim.cp[2] = 0.5
    e0 = sim.energies()["kinetic"]
    sim.run(50_000)
    e = sim.energies()
    mech = e["kinetic"] + e["stretch"] + e["bend"] + e["contact_normal"]
    assert (e0 - mech) / e0 > 1e-3


def _friction_run(threads):
    net = sm.honeycomb(6, 4, perturbation=0.05, seed=7)
    sim = Simulation(net, contact=Contact(mu=0.5), floor=Floor(mu=0.5), threads=threads,
                     mass_scale=100.0, damping=50.0)
    sim.plates[1].velocity[:] = (-0.05, 0.0)
    sim.run(3000)
    return sim


@pytest.mark.threads
def test_determinism():
    import numba
    # on all the threads there are, up to two (NUMBA_NUM_THREADS=1 leaves one)
    threads = min(2, numba.config.NUMBA_NUM_THREADS)
    a, b = _friction_run(threads), _friction_run(threads)
    assert a.steps == b.steps
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.v, b.v)
    np.testing.assert_array_equal(a.neighbors.xi, b.neighbors.xi)
    np.testing.assert_array_equal(a.hist_pl, b.hist_pl)


_PROCESS_RUN = """
import hashlib
import spongemem as sm
from spongemem.engine import Contact, Floor, Plate, Simulation
net = sm.honeycomb(8, 5, r=8e-5, perturbation=0.05, seed=1)
sim = Simulation(net, contact=Contact(mu=0.5), floor=Floor(mu=0.5),
                 plates=(Plate(0.0, "left", mu=0.5), Plate(net.width, "right", mu=0.5)),
                 threads=1, mass_scale=100.0, damping=20.0)
for p, s in zip(sim.plates, (1, -1)):
    p.velocity[:] = (s * 0.03, 0.0)
sim.run(6000)
print(hashlib.sha1(sim.x.tobytes() + sim.v.tobytes()).hexdigest())
"""


def test_compiling_and_cached_processes_agree(tmp_path):
    """The process that compiles the kernels and a later one that loads them from the cache
    give bit-identical runs (with fused multiply-add contraction allowed they did not: the
    first run of a config differed from its repeats)."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path), "NUMBA_NUM_THREADS": "1"}
    runs = [subprocess.run([sys.executable, "-c", _PROCESS_RUN], env=env, capture_output=True,
                           text=True, check=True).stdout.strip() for _ in range(2)]
    assert any(tmp_path.rglob("*.nbc")), "the first process must have written the cache"
    assert len(runs[0]) == 40 and runs[0] == runs[1], runs


def test_default_threads_do_not_follow_the_previous_simulation():
    """A simulation sets numba's thread count; the next one with the default must not take
    it (its chunking, hence its rounding, would depend on what ran before)."""
    import numba
    net = sm.honeycomb(4, 3, perturbation=0.05, seed=1)
    Simulation(net, threads=1)._evaluate(0.0)
    assert numba.get_num_threads() == 1
    assert Simulation(net).threads == numba.config.NUMBA_NUM_THREADS


def _bent_rod_probe(turn, tip0=None, tail0=None, rest=0.5):
    """A two-segment rod (segments of length h) bent by ``turn`` (rad) at node 1 and a
    one-segment probe rod (nodes 3, 4) of length h / 2 whose tip is placed near the joint,
    pointing away from it (so that its far end stays clear of the bent rod's end caps).
    ``tip0`` and ``tail0`` are the probe's pristine node positions (default far away, the
    tail h / 2 further out from the joint); ``rest`` is ``contact.rest_fraction``."""
    R, h = 5e-5, 2.5e-4
    tip0 = np.array([0.0, 20 * h]) if tip0 is None else np.asarray(tip0, float)
    tail0 = tip0 + 0.5 * h * tip0 / np.linalg.norm(tip0) if tail0 is None else tail0
    nodes = [[-h, 0.0], [0.0, 0.0], [h * np.cos(turn), h * np.sin(turn)], tip0, tail0]
    mat = sm.Material(E=1e6)
    net = chain_network(nodes, [[0, 1, 2], [3, 4]], r=R, E=mat.E)
    sim = Simulation(net, contact=Contact(mu=0.0, damping=0.0, rest_fraction=rest), floor=None,
                     plates=False, gravity=0.0)
    return sim, R, h, 0.5 * sim.cp[0] * mat.E * R * R


@pytest.mark.parametrize("turn_deg", [30, 60, 120, 150])
def test_rod_contact_force_is_the_gradient_of_its_energy_at_a_joint(turn_deg):
    """Frictionless rod-rod contact is conservative: along any path of a rod tip round the joint
    of a bent rod, on its convex and its concave side, the contact energy changes by the work
    of the contact force (trapezoid rule, 80 steps per path of length r, overlaps below r). Counting each flank
    with an interior closest point but not the joint's overlap twice (the inclusion-exclusion
    of the two capsules) is what keeps it continuous in the crook: without it the energy
    jumped by 1.7-2.8 x k_n r^2 / 2 where the tip's closest point on one flank reached the
    joint, and FIRE could not settle frictionless packings with tips wedged in crooks."""
    _assert_conservative(*_bent_rod_probe(np.radians(turn_deg)), np.random.default_rng(turn_deg))


@pytest.mark.parametrize("turn_deg", [30, 120])
def test_rod_contact_is_conservative_where_two_nodes_touch(turn_deg):
    """The joint test with the probe turned up to 75 degrees from the radial direction, so
    that its tip and the joint (or an end of the bent rod) lie at the edges of each other's
    normal cones, where each node's touch of the other is weighted (1/2 each where both lie
    deep in the other's cone, 0 for the one whose partner touches it between nodes): the
    weights' force keeps the contact conservative."""
    _assert_conservative(*_bent_rod_probe(np.radians(turn_deg)),
                         np.random.default_rng(turn_deg + 1), tilt=np.radians(75))


def test_rod_contact_is_conservative_in_a_crook_whose_flanks_have_different_distances():
    """The joint test at a 30 degree bend whose first flank's contact distance with the probe
    tip is cut by the rest rule (the tip's pristine position 1.5 r below that flank's middle)
    and whose second flank's is not (2 r). Paths start where the tip's closest point on the
    second flank leaves it for the joint (the crook's edge), 1.1-2 r from the joint. With one
    distance per node-segment pair the flanks disagreed at the joint and the energy jumped
    there by 0.50 x k_n r^2/2; the distance now follows the material points
    (:func:`~spongemem.engine.contact.rest_distance`) and is the same on both flanks there."""
    turn = np.radians(30)
    sim, R, h, scale = _cut_probe(turn)
    edge = np.array([np.cos(turn + 0.5 * np.pi), np.sin(turn + 0.5 * np.pi)])
    _assert_conservative(sim, R, h, scale, np.random.default_rng(30),
                         start=lambda rng: edge * rng.uniform(1.1, 2.0) * R
                         + rng.normal(0.0, 0.3, 2) * R)


@pytest.mark.parametrize("turn_deg", [30, 120])
def test_rod_contact_is_conservative_round_a_joint_next_to_a_rest_cut_pair(turn_deg):
    """Paths anywhere round the joint (convex side included) with the probe tip's distance to
    the first flank cut by the rest rule. A node-node touch handed to one of its two nodes
    jumped here by 0.5-0.7 x k_n r^2/2 where the probe's tail left the end of the bent rod's
    segment for its end node while that node still touched the probe between nodes; every
    node now counts its own touches."""
    _assert_conservative(*_cut_probe(np.radians(turn_deg)), np.random.default_rng(turn_deg))


def _cut_probe(turn):
    """The bent rod and a probe whose pristine tip sits 1.5 r below the first flank's middle
    and whose tail points away: with rest_fraction = 0.9 the tip's pair with that flank is
    the only one the rest rule cuts."""
    R = 5e-5
    return _bent_rod_probe(turn, tip0=[-3 * R, -1.5 * R], tail0=[-3 * R, -4 * R], rest=0.9)


@pytest.mark.parametrize("turn_deg", [30, 120])
def test_the_cut_probe_has_one_cut_pair(turn_deg):
    """The set-up of the two tests above: of all node-segment pairs only the tip's with the
    first flank has a contact distance below the sum of the radii (2 r) anywhere along the
    segment, and there it follows rest_fraction x the pristine distance (1.5 r at the middle)."""
    from spongemem.engine.contact import rest_distance
    sim, R, _, _ = _cut_probe(np.radians(turn_deg))
    rest = sim.contact.rest_fraction
    seg, x0 = sim.model.seg, sim.neighbors.x0
    cut = []
    for n in range(len(x0)):
        for j in range(len(seg)):
            c, d = seg[j]
            if n in (c, d) or sim.model.seg_rod[j] == sim.model.seg_rod[sim.model.owner[n]]:
                continue
            lo = min(rest_distance(x0, n, c, d, t, 2 * R, rest)[0] for t in np.linspace(0, 1, 41))
            if lo < 2 * R * (1 - 1e-12):
                cut.append((n, j))
    assert cut == [(3, 0)], cut
    # (at the material point S(t) = 0.4, see geometry.end_flat: t = 0.41)
    from spongemem.engine.geometry import END_WINDOW, end_flat
    t04 = END_WINDOW + (1 - END_WINDOW) * (0.4 - 0.5 * END_WINDOW / (1 - END_WINDOW))
    assert end_flat(t04)[0] == pytest.approx(0.4)
    assert rest_distance(x0, 3, 0, 1, t04, 2 * R, rest)[0] == pytest.approx(rest * 1.5 * R)


def _junction_probe(angles):
    """Rods of two segments (length h each) leaving a junction at the origin (node 0) at
    ``angles`` (rad), and the one-segment probe rod of :func:`_bent_rod_probe` (nodes 3, 4,
    parked far away)."""
    R, h = 5e-5, 2.5e-4
    # nodes 1, 2: a spare rod far away (the probe must be nodes 3, 4 for _joint_paths)
    nodes = [[0.0, 0.0], [40 * h, 0.0], [40 * h, h], [0.0, 20 * h], [0.0, 20.5 * h]]
    chains = [[3, 4], [1, 2]]
    for a in angles:
        u = np.array([np.cos(a), np.sin(a)])
        nodes += [list(h * u), list(2 * h * u)]
        chains.append([0, len(nodes) - 2, len(nodes) - 1])
    net = chain_network(nodes, chains, [(0, [(rod, 0) for rod in range(2, len(chains))])],
                        r=R, E=1e6)
    sim = Simulation(net, contact=Contact(mu=0.0, damping=0.0), floor=None, plates=False,
                     gravity=0.0)
    return sim, R, h, 0.5 * sim.cp[0] * 1e6 * R * R


@pytest.mark.parametrize("angles_deg", [(0, 120, 240), (0, 90, 180), (0, 60, 200)])
def test_rod_contact_is_conservative_round_a_junction(angles_deg):
    """The joint test round a junction of three rods (a Y, a T and a skewed one): the probe
    tip counts the junction node once, whichever of the rods it sees it through (the rods
    that touch it at the node itself share the touch, the others give back their share of the
    node's overlap), and the junction node's own touch of the tip weighs by how deep each lies
    in the other's normal cone: both keep the energy continuous."""
    _assert_conservative(*_junction_probe(np.radians(angles_deg)),
                         np.random.default_rng(sum(angles_deg)), tilt=np.radians(75))


def _assert_conservative(sim, R, h, scale, rng, start=None, tilt=0.0):
    """At least 10 of the joint paths touched, and on each the energy changed by the work of
    the contact force within 2e-3 x k_n r^2/2 (all the joint tests measure at most 2e-4, the
    trapezoid rule over the kinks of the penalty; leaving out the force of the node-node
    weights gives 3e-3 to 1.3e-2)."""
    worst, touched = _joint_paths(sim, R, h, scale, rng, start, tilt)
    assert touched >= 10
    assert worst < 2e-3


def _joint_paths(sim, R, h, scale, rng, start=None, tilt=0.0):
    """Worst |dE - F.dx| / scale over 100 random straight paths (length r) of the probe tip
    (its tail h / 2 further out, turned from the radial direction by a random angle of up to
    ``tilt`` rad) near the joint at the origin, starting at ``start(rng)`` (default anywhere
    within 2.2 r), and how many paths touched."""
    worst, touched = 0.0, 0
    for _ in range(100):
        p0 = rng.uniform(-2.2 * R, 2.2 * R, 2) if start is None else start(rng)
        d = rng.normal(size=2)
        d *= R / np.linalg.norm(d)
        th = rng.uniform(-tilt, tilt)
        turn = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
        E, F, P, deep = [], [], [], False
        for s in np.linspace(0.0, 1.0, 81):
            p = p0 + s * d
            sim.x[3] = p
            sim.x[4] = p + 0.5 * h * turn @ p / np.linalg.norm(p)
            sim.xp[:] = sim.x
            sim.neighbors.build(sim.x)
            sim._evaluate(0.0)
            # overlaps beyond r are far outside what a run allows (< 0.05 r): skip the path
            deep |= sim.contact_summary()["min_distance_ratio"] < 0.5
            E.append(sim.energies()["contact_normal"])
            F.append(sim.f[3:5].copy())
            P.append(sim.x[3:5].copy())
        E, F, P = np.array(E), np.array(F), np.array(P)
        if deep or not np.any(E > 0):
            continue
        touched += 1
        work = -0.5 * np.sum((F[1:] + F[:-1]) * np.diff(P, axis=0), axis=(1, 2))
        worst = max(worst, float(np.max(np.abs(np.diff(E) - work))) / scale)
    return worst, touched


def test_kernel_cache_follows_every_engine_source(tmp_path):
    """Compiled kernels are cached per version of all engine sources: numba itself checks
    only a function's own file, and _chunk (kernels.py) runs the contact code of contact.py,
    so an edit of contact.py alone must move the cache (it did not, and a stale contact law
    ran after an edit)."""
    import shutil
    from spongemem.engine import jit

    src = tmp_path / "engine"
    shutil.copytree(Path(jit.__file__).parent, src, ignore=shutil.ignore_patterns("__pycache__"))
    before = jit.cache_dir(src)
    assert before == jit.cache_dir(src)
    (src / "contact.py").write_text((src / "contact.py").read_text() + "\n# edited\n")
    assert jit.cache_dir(src) != before


def test_only_marked_pairs_can_have_a_cut_distance():
    """The neighbour list marks (NB_DC < 0) the pairs whose pristine distance may cut their
    contact distance, and the kernels evaluate rest_distance for those only: every unmarked
    entry of a squeezed honeycomb must have the full distance all along its segment (with
    rest_fraction 0.9, so that some entries are unmarked: at 0.5 every pair closer than
    0.77 l in the pristine network is marked)."""
    from spongemem.engine.contact import rest_distance
    from spongemem.engine.neighbors import NB_DC
    net = sm.honeycomb(4, 3, l=5e-4, r=8e-5, segments=4, perturbation=0.05, seed=2)
    sim = Simulation(net, contact=Contact(mu=0.5, rest_fraction=0.9), gravity=0.0)
    sim.x[:, 0] = 0.6 * sim.x[:, 0] + 0.2 * sim.x[:, 0].mean()   # squeezed: more candidates
    sim.neighbors.build(sim.x)
    nl, seg, rest = sim.neighbors, sim.model.seg, sim.contact.rest_fraction
    rows = np.repeat(np.arange(len(nl.ptr) - 1), np.diff(nl.ptr))
    marked = 0
    for e in range(len(nl.j)):
        c, d = seg[nl.j[e]]
        cap = abs(nl.p[e, NB_DC])
        least = min(rest_distance(nl.x0, rows[e], c, d, t, cap, rest)[0]
                    for t in np.linspace(0.0, 1.0, 21))
        if nl.p[e, NB_DC] > 0:
            assert least == cap, e
        else:
            marked += 1
    assert 0 < marked < len(nl.j), (marked, len(nl.j))


def test_cut_contact_force_is_continuous_where_the_closest_point_reaches_a_joint():
    """Contact distances cut by the rest rule vary along a segment; the material point of
    parameter t is taken at S(t) with zero slope at the ends (geometry.end_flat), so where a
    tip in the crook of a bend moves its closest point on the first flank past the joint
    (interior on both flanks on one side, on the second only on the other) the contact
    force has no jump. With S(t) = t the force jumped there by 10 % of its largest value
    (160 x the change per step elsewhere on the path), the energy only kinked, and
    frictionless relaxations beside junctions chattered at 1e5 tolerances (the demo's
    control, session 14). The tip's pristine position is 2.1 r from the joint, so with
    rest_fraction = 0.5 both flanks' distances are cut there."""
    R = 5e-5
    sim, R, h, _ = _bent_rod_probe(np.radians(30), tip0=[-1.5 * R, -1.5 * R],
                                   tail0=[-1.5 * R, -4.0 * R], rest=0.5)
    xs = np.linspace(-0.1 * R, 0.1 * R, 401)
    F = []
    for x in xs:
        sim.x[3] = [x, 0.5 * R]
        sim.x[4] = [x - 1.0 * R, -1.8 * R]
        sim.xp[:] = sim.x
        sim.neighbors.build(sim.x)
        sim._evaluate(0.0)
        F.append(sim.f.copy())
    F = np.array(F)
    step = np.abs(np.diff(F, axis=0)).max(axis=(1, 2))
    assert np.abs(F).max() > 1e-2                       # in contact with both flanks
    assert step.max() < 2.0 * np.median(step)
