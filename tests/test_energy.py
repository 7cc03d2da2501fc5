"""Invariants of the explicit integrator: energy conservation and determinism."""
import numpy as np

import spongemem as sm
from spongemem.engine import Contact, Floor, Plate, Simulation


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


def test_determinism():
    a, b = _friction_run(2), _friction_run(2)
    assert a.steps == b.steps
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.v, b.v)
    np.testing.assert_array_equal(a.neighbors.xi, b.neighbors.xi)
    np.testing.assert_array_equal(a.hist_pl, b.hist_pl)
