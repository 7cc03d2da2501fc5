"""Topology is conserved under strong compression and a long hold.

A 20 x 10 honeycomb with the default builder sizes (l = 0.5 mm, r = 50 um, 4 segments per
rod, vertical rods, ``orientation='y'``), on the floor under gravity, is compressed between
the plates to gamma = 0.7 and then held for 1e5 explicit steps, once frictionless (mu = 0 for
rod-rod contact, plates and floor) and once with mu = 0.5 everywhere. Asserted:

- the pass-through guard never fires (a PassThroughError anywhere fails the case);
- during the hold the largest overlap (``contact_summary()['max_overlap']``, sampled every 1000
  steps, and at the end) stays below 5 % of r;
- at the end no segment is stretched or shortened by more than 50 % and no two segment
  centrelines that share no node properly cross (a detector that is itself tested below).

Compression (the cheap-but-honest choice): dynamic, both plates moving inward for
``COMPRESS_STEPS`` explicit steps with a trapezoidal speed profile (ramp up over the first 10 %,
down to rest over the last 30 %: stopping the plates abruptly left the sample flowing into the
hold, which showed up as a 4 % overlap spike in its first 1000 steps), with mass scaling 100
(dt x 10) and a global viscous damping of 100 1/s. The loading is slow for the rods: the peak
inertial number (strain rate x the bending period of a mean rod,
``Simulation.inertial_number``) is 0.03-0.04 (it depends on the engine's stable step). At the
stable step this number depends only on the step count, not on ``mass_scale``. Gravity keeps the
true mass.
The hold keeps the same simulation, plates at rest, damping unchanged: the sample is meant to sit
still at gamma = 0.7, and the hold checks that contacts neither creep through nor build up
overlap over 1e5 steps (0.2-0.3 s of mass-scaled time, depending on the engine's step).

Contact parameters are the engine defaults (``Contact(mu=mu)``): the overlap bound depends on the
penalty stiffness. With stiffness 1 (the default before it became 4) the mu = 0.5 case failed
here (constant plate speed then), at 5.3 % of r steady and up to 9 % in the hold; with the
default 4 it holds at ~1.3 % (mu = 0: ~0.5 %).

Runtime: 3-4.5 minutes on one (shared) thread, almost all of it the two holds (0.75-1.1 ms per
step at gamma = 0.7 for 2230 nodes and ~13000 candidate pairs), hence the ``slow`` mark.
"""
from __future__ import annotations

import time

import numba
import numpy as np
import pytest

import spongemem
from spongemem.engine import Contact, Floor, Plate, Simulation
from spongemem.engine.geometry import segments_cross
from spongemem.errors import PassThroughError

GAMMA = 0.7
COMPRESS_STEPS = 30_000
HOLD_STEPS = 100_000
SAMPLE_EVERY = 1000
MASS_SCALE = 100.0
DAMPING = 100.0     # 1/s
MAX_OVERLAP = 0.05  # of r


@numba.njit(cache=True)
def crossing_pairs(x, seg):
    """(i, j) pairs of segments that share no node and whose centrelines properly cross.

    Brute force over all pairs with a bounding-box pre-check (O(S^2), a few ms for 2400
    segments)."""
    S = seg.shape[0]
    out = []
    for i in range(S):
        a, b = seg[i, 0], seg[i, 1]
        xa0, xa1 = min(x[a, 0], x[b, 0]), max(x[a, 0], x[b, 0])
        ya0, ya1 = min(x[a, 1], x[b, 1]), max(x[a, 1], x[b, 1])
        for j in range(i + 1, S):
            c, d = seg[j, 0], seg[j, 1]
            if a == c or a == d or b == c or b == d:
                continue
            if max(x[c, 0], x[d, 0]) < xa0 or min(x[c, 0], x[d, 0]) > xa1:
                continue
            if max(x[c, 1], x[d, 1]) < ya0 or min(x[c, 1], x[d, 1]) > ya1:
                continue
            if segments_cross(x, a, b, c, d):
                out.append((i, j))
    return out


def _stretch(sim):
    seg = sim.model.seg
    L = np.linalg.norm(sim.x[seg[:, 1]] - sim.x[seg[:, 0]], axis=1)
    return L / sim.model.seg_l0 - 1.0


def compress_and_hold(mu):
    net = spongemem.honeycomb(20, 10)          # l = 5e-4, r = 5e-5, segments = 4, 'y'
    r = float(net.rod_radius.mean())
    plates = (Plate(0.0, "left", mu=mu), Plate(net.width, "right", mu=mu))
    sim = Simulation(net, contact=Contact(mu=mu), floor=Floor(mu=mu), plates=plates,
                     gravity=9.81, mass_scale=MASS_SCALE, damping=DAMPING, threads=1)
    out = {"mu": mu, "error": None, "hold_overlaps": [], "r": r, "net": net, "sim": sim}
    t0 = time.perf_counter()
    # trapezoidal plate speed per block of SAMPLE_EVERY steps: ramp up over the first 10 % and
    # down over the last 30 %, so the sample is not arrested abruptly when the hold begins
    nb = COMPRESS_STEPS // SAMPLE_EVERY
    k = np.arange(nb) + 0.5
    w = np.minimum(1.0, np.minimum(k / (0.1 * nb), (nb - k) / (0.3 * nb)))
    w /= w.mean()
    T = nb * SAMPLE_EVERY * sim.dt
    v = 0.5 * GAMMA * net.width / T * w          # sum(v) * SAMPLE_EVERY * dt = GAMMA L0 / 2
    out["inertial_number"] = sim.inertial_number(GAMMA / T * w.max())
    comp_ovl = 0.0
    try:
        for q in range(nb):
            sim.plates[0].velocity[:] = (v[q], 0.0)
            sim.plates[1].velocity[:] = (-v[q], 0.0)
            sim.run(SAMPLE_EVERY)
            comp_ovl = max(comp_ovl, sim.contact_summary()["max_overlap"])
        for p in sim.plates:
            p.velocity[:] = 0.0
        out["gamma"] = sim.gamma
        out["t_compress"] = time.perf_counter() - t0
        out["compress_max_overlap"] = comp_ovl
        max_stretch = 0.0
        for _ in range(HOLD_STEPS // SAMPLE_EVERY):
            sim.run(SAMPLE_EVERY)
            out["hold_overlaps"].append(sim.contact_summary()["max_overlap"])
            max_stretch = max(max_stretch, float(np.abs(_stretch(sim)).max()))
        out["max_stretch_hold"] = max_stretch
    except PassThroughError as exc:
        out["error"] = str(exc)
    out["gamma_end"] = sim.gamma
    out["final"] = sim.contact_summary()
    out["stretch"] = _stretch(sim)
    out["crossings"] = crossing_pairs(sim.x, sim.model.seg)
    out["plate_forces"] = (sim.plates[0].normal_force, sim.plates[1].normal_force)
    out["kinetic"] = sim.energies()["kinetic"]
    out["t_total"] = time.perf_counter() - t0
    ho = np.array(out["hold_overlaps"]) if out["hold_overlaps"] else np.zeros(1)
    print(f"\nmu={mu}: gamma={out['gamma_end']:.4f}, I={out['inertial_number']:.4f}, "
          f"max overlap compress={comp_ovl:.4f} r, hold max={ho.max():.4f} r "
          f"(mean {ho.mean():.4f}), end={out['final']['max_overlap']:.4f} r, "
          f"contacts={out['final']['contacts']}, min d/dc={out['final']['min_distance_ratio']:.4f}, "
          f"|strain|max={np.abs(out['stretch']).max():.2e}, crossings={len(out['crossings'])}, "
          f"F/(EI/l^2)={out['plate_forces'][0] / sim.force_scale:.1f},"
          f"{out['plate_forces'][1] / sim.force_scale:.1f}, KE={out['kinetic']:.2e} J, "
          f"{out.get('t_compress', float('nan')):.1f} s + hold = {out['t_total']:.1f} s, "
          f"guard: {out['error']}")
    return out


pytestmark = pytest.mark.slow


@pytest.fixture(scope="module", params=[0.0, 0.5], ids=["mu0", "mu0.5"])
def case(request):
    return compress_and_hold(request.param)


def test_crossing_detector_finds_crossings():
    # an X of two separate segments, and a T that only touches (not a proper crossing)
    x = np.array([[0.0, 0.0], [1.0, 1.0], [0.0, 1.0], [1.0, 0.0],
                  [2.0, 0.0], [3.0, 0.0], [2.5, 0.0], [2.5, 1.0]])
    seg = np.array([[0, 1], [2, 3], [4, 5], [6, 7]], np.int64)
    assert crossing_pairs(x, seg) == [(0, 1)]


def test_no_pass_through(case):
    assert case["error"] is None, case["error"]
    assert abs(case["gamma_end"] - GAMMA) < 1e-6


def test_overlap_stays_small_during_hold(case):
    ho = np.array(case["hold_overlaps"])
    assert len(ho) == HOLD_STEPS // SAMPLE_EVERY
    assert ho.max() < MAX_OVERLAP, \
        f"max overlap {ho.max():.4f} r in the hold (first above 5 % at sample " \
        f"{int(np.argmax(ho >= MAX_OVERLAP))} of {len(ho)})"
    assert case["final"]["max_overlap"] < MAX_OVERLAP


def test_segment_lengths_sane(case):
    assert np.all(np.isfinite(case["stretch"]))
    assert np.abs(case["stretch"]).max() < 0.5
    assert case.get("max_stretch_hold", 0.0) < 0.5


def test_no_centrelines_cross(case):
    assert case["crossings"] == [], case["crossings"][:10]
