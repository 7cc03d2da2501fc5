"""Gibson-Ashby elastic collapse of a regular honeycomb under quasi-static compression.

A regular honeycomb with one rod family along the compression axis (``orientation='x'``,
Gibson & Ashby's X2 loading) is compressed between frictionless plates in increments of
gamma, relaxing to equilibrium (FIRE) after each one. Gibson & Ashby (Cellular Solids, 2nd ed.,
ch. 4) predict

- a linear response of modulus E2* = 2.31 E_s (t/l)^3 (bending of the inclined walls),
- elastic buckling of the walls parallel to the load at sigma_el = 0.22 E_s (t/l)^3,
  i.e. with E_s b t^3 / 12 = EI:  sigma_el * b = 0.22 * 12 EI / l^3 = 2.64 EI / l^3,
- hence a plateau whose onset strain is sigma_el / E2* = 0.097,

and after the bifurcation a nearly flat stress plateau (until densification, far beyond the
strains used here).

Definitions (all measured, each of them can fail):

- sigma(gamma) = mean of the two plate normal forces / (b * H0) after relaxation.
- Initial slope E0: least-squares fit of sigma = E0 * gamma through the origin over
  gamma in {0.01, 0.02, 0.03} (sigma(0) = 0: the pristine network is stress-free).
- Plateau stress sigma_pl: mean of sigma over gamma in [0.14, 0.22] (nine relaxed states).
- Plateau slope: least-squares slope of sigma(gamma) over the same window.
- Onset strain gamma_c: intersection of the initial linear fit with the plateau level,
  gamma_c = sigma_pl / E0 (the G-A construction: linear up to sigma_el, then flat).

Asserted: gamma_c = 0.097 +- 0.02; sigma_pl * b / (2.64 EI / l^3) in [0.8, 1.2]; plateau slope
at least 5x smaller than E0; the walls along x stay straight before the onset and are bent in
the plateau (the plateau is buckling, not contact); no rod-rod contact before the plateau;
every relaxation is converged or within 100x the tolerance.

Choices:

- r/l = 0.05 (l = 1 mm, r = 50 um), segments = 4, E = 1 MPa (the default material).
- gravity = 0 and no floor: G-A's result is for a weightless sample in uniaxial stress. For a
  polyurethane honeycomb of this size the self-weight stress at the bottom (relative density
  ~0.1 x rho g H0 ~ 10 Pa) is about 10 % of sigma_el (~100 Pa), so gravity would bias the
  plateau and require a floor whose friction adds a second boundary condition.
- Frictionless rod-rod contact (mu = 0) and frictionless plates: the collapse is elastic (no
  rod-rod contact happens before the plateau, checked), and frictionless plates leave the
  lateral (Poisson) expansion free as in uniaxial stress. With mu = 0.5 plates the sample is
  barrel-constrained near the plates and the knee is rounded.
- Size 12 x 10 cells (18 l x 17.3 l). Measured with seed 1: 8 x 6 cells gives a plateau ratio
  0.77, 12 x 10 gives 0.88, 16 x 14 gives 0.89: the plateau stress is converged to ~1 % at
  12 x 10 (E0 still carries a ~10 % free-edge softening, see below; 16 x 14 costs twice the time).
- Contact penalty ``stiffness=1`` (instead of the default 4): it only speeds FIRE up. The explicit
  step, hence FIRE's largest step, is bounded by the contact stiffness, although no rod-rod
  contact happens before the plateau and the plate contacts are ~1e4 x stiffer than the sample.
  Measured on 12 x 10, seed 1: with stiffness 4, E0, sigma_pl and gamma_c agree with this
  setting to three digits, in about twice the time. (Raising ``safety`` above the default 0.5
  is not safe: with the engine's current step bound FIRE then stalls at every step.)

Expected deviation from G-A (measured on this sample: E0 = 7.9, sigma_pl = 0.88, both in units
of 2.64 EI/(b l^3), gamma_c = 0.112; G-A: 10.3, 1, 0.097). With four segments per rod the lumped
bending compliance of an inclined wall in S-bending is 12.5 % too high (trapezoidal rule on the
linear moment), and axial compliance (A/I = 12/t^2 gives t = 0.087 l) takes another 2 %: the
infinite discrete lattice should have E0 = 10.3 * 0.889 * 0.978 = 9.0. The free top and bottom
edges lower E0 further, as ~1/ny: at 12 x 20 cells E0 = 8.5, at 12 x 10 and 24 x 10 8.1 (secant at
gamma = 0.01; plates and nx do not matter; the strain is uniform along x), extrapolating to 9.0 for
ny -> infinity. The plateau is ~12 % below G-A and E0 ~23 % below, so gamma_c sits in the upper
half of the allowed band (0.111-0.112 for seeds 1-3 and perturbations 0.005-0.02); taller
samples raise the plateau more than E0 (8 x 20: 0.96 and 8.3, gamma_c = 0.115).
"""
from __future__ import annotations

import math
import time

import numpy as np
import pytest

import spongemem
from spongemem.engine import Contact, Plate, Simulation

L_ROD = 1e-3        # m
R_ROD = 5e-5        # m, r/l = 0.05
NX, NY = 12, 10     # cells along x (compression) and along y
PERTURBATION = 0.01  # of l
SEED = 1
GAMMAS = np.round(np.arange(0.01, 0.2201, 0.01), 4)
LINEAR = (0.0, 0.03)
PLATEAU = (0.14, 0.22)
CONTACT_STIFFNESS = 1.0  # see the module docstring: only sets the explicit step here
MAX_ITER = 40_000   # per relax() call, at most two per step: post-buckling states creep along
                    # near-neutral modes


def _x_walls(net):
    """Node chains of the full-length rods lying along x (the walls that buckle)."""
    out = []
    for k in range(net.n_rods):
        chain = net.rod(k)
        d = net.nodes[chain[-1]] - net.nodes[chain[0]]
        if abs(d[0]) > 0.9 * L_ROD and abs(d[1]) < 0.1 * L_ROD:
            out.append(chain)
    return out


def _deflections(x, walls):
    """Largest distance of each wall's interior nodes from its chord, in units of l."""
    out = np.empty(len(walls))
    for q, chain in enumerate(walls):
        p = x[chain]
        c = p[-1] - p[0]
        n = np.array([-c[1], c[0]]) / np.linalg.norm(c)
        out[q] = np.abs((p[1:-1] - p[0]) @ n).max() / L_ROD
    return out


def compress(nx=NX, ny=NY, *, seed=SEED, perturbation=PERTURBATION, gammas=GAMMAS,
             segments=4):
    """Quasi-static compression; returns a dict of per-step arrays and the network."""
    net = spongemem.honeycomb(nx, ny, l=L_ROD, r=R_ROD, segments=segments, orientation="x",
                              perturbation=perturbation, seed=seed)
    plates = (Plate(0.0, "left", mu=0.0), Plate(net.width, "right", mu=0.0))
    sim = Simulation(net, contact=Contact(mu=0.0, stiffness=CONTACT_STIFFNESS), floor=None,
                     plates=plates, gravity=0.0, threads=1)
    walls = _x_walls(net)
    area = net.thickness * net.height
    rows = {k: [] for k in ("gamma", "sigma", "F_left", "F_right", "converged", "residual",
                            "tolerance", "iterations", "contacts", "defl_median")}
    rows["gamma"].append(0.0)
    rows["sigma"].append(0.5 * (sim.plates[0].normal_force + sim.plates[1].normal_force) / area)
    for key in ("F_left", "F_right", "residual", "iterations", "contacts", "defl_median"):
        rows[key].append(0.0)
    rows["converged"].append(True)
    rows["tolerance"].append(1.0)
    t0 = time.perf_counter()
    for g in gammas:
        sim.set_gamma(float(g))
        res = sim.relax(rtol=1e-4, max_iter=MAX_ITER)
        its = res.iterations
        if not res.converged:       # a snap to a new post-buckling branch may need longer
            res = sim.relax(rtol=1e-4, max_iter=MAX_ITER)
            its += res.iterations
        fl, fr = sim.plates[0].normal_force, sim.plates[1].normal_force
        rows["gamma"].append(sim.gamma)
        rows["sigma"].append(0.5 * (fl + fr) / area)
        rows["F_left"].append(fl)
        rows["F_right"].append(fr)
        rows["converged"].append(res.converged)
        rows["residual"].append(res.residual)
        rows["tolerance"].append(res.tolerance)
        rows["iterations"].append(its)
        rows["contacts"].append(sim.contact_summary()["contacts"])
        rows["defl_median"].append(float(np.median(_deflections(sim.x, walls))))
    out = {k: np.array(v) for k, v in rows.items()}
    out["wall_time"] = time.perf_counter() - t0
    out["net"] = net
    return out


def analyse(run):
    """Initial slope, plateau stress and slope, onset strain and the G-A ratio."""
    net = run["net"]
    g, s = run["gamma"], run["sigma"]
    EI = float(net.rod_E[0]) * math.pi * R_ROD**4 / 4.0
    sigma_ga = 2.64 * EI / L_ROD**3 / net.thickness        # Pa
    lin = (g > LINEAR[0] + 1e-9) & (g <= LINEAR[1] + 1e-9)
    E0 = float(np.sum(g[lin] * s[lin]) / np.sum(g[lin] ** 2))
    pl = (g >= PLATEAU[0] - 1e-9) & (g <= PLATEAU[1] + 1e-9)
    sigma_pl = float(np.mean(s[pl]))
    slope_pl = float(np.polyfit(g[pl], s[pl], 1)[0])
    return {"E0": E0, "sigma_pl": sigma_pl, "slope_pl": slope_pl, "onset": sigma_pl / E0,
            "ratio": sigma_pl / sigma_ga, "sigma_ga": sigma_ga, "n_plateau": int(pl.sum())}


@pytest.fixture(scope="module")
def run():
    r = compress()
    r["fit"] = analyse(r)
    f = r["fit"]
    print(f"\nG-A collapse {NX}x{NY}: E0 = {f['E0'] / f['sigma_ga']:.3f} sigma_GA/strain, "
          f"sigma_pl/sigma_GA = {f['ratio']:.3f}, onset = {f['onset']:.4f}, "
          f"plateau slope = {f['slope_pl'] / f['sigma_ga']:.3f} sigma_GA/strain "
          f"(E0/slope = {f['E0'] / max(abs(f['slope_pl']), 1e-300):.1f}), "
          f"{r['wall_time']:.1f} s")
    for k in range(len(r["gamma"])):
        print(f"  gamma={r['gamma'][k]:.3f} sigma/sigma_GA={r['sigma'][k] / f['sigma_ga']:.4f} "
              f"conv={bool(r['converged'][k])} it={int(r['iterations'][k])} "
              f"contacts={int(r['contacts'][k])} defl={r['defl_median'][k]:.4f} l")
    return r


def test_relaxations_reach_equilibrium(run):
    g = run["gamma"]
    conv = run["converged"]
    # before the bifurcation every state is converged
    assert conv[g <= 0.10 + 1e-9].all(), g[~conv]
    # after it, FIRE may creep along near-neutral post-buckling modes; the residual force must
    # still be tiny (the force per x-wall in the plateau is ~4 EI/l^2 = 4e4 x tolerance)
    assert np.all(run["residual"] <= 100 * run["tolerance"]), run["residual"] / run["tolerance"]
    assert (~conv).sum() <= 3, g[~conv]
    # static balance: both plates carry the same load
    s = run["F_left"][1:] + run["F_right"][1:]
    assert np.all(np.abs(run["F_left"][1:] - run["F_right"][1:]) <= 1e-3 * s)


def test_pristine_is_stress_free(run):
    assert run["sigma"][0] == 0.0


def test_onset_strain(run):
    onset = run["fit"]["onset"]
    assert abs(onset - 0.097) <= 0.02, f"onset strain {onset:.4f}, G-A 0.097 +- 0.02"


def test_plateau_stress(run):
    ratio = run["fit"]["ratio"]
    assert 0.8 <= ratio <= 1.2, f"sigma_pl b / (2.64 EI/l^3) = {ratio:.3f}, expected 1 +- 0.2"


def test_plateau_is_flat(run):
    f = run["fit"]
    assert f["E0"] > 0
    assert abs(f["slope_pl"]) * 5 <= f["E0"], \
        f"plateau slope {f['slope_pl']:.4g} Pa vs initial slope {f['E0']:.4g} Pa"


def test_plateau_is_buckling(run):
    """The walls along x are straight before the onset and bent in the plateau; no rod-rod
    contact before the plateau, so the plateau is elastic collapse, not contact stiffening."""
    g, d = run["gamma"], run["defl_median"]
    assert d[np.isclose(g, 0.06)][0] < 0.002, d
    assert d[np.isclose(g, PLATEAU[1])][0] > 0.01, d
    assert np.all(run["contacts"][g <= PLATEAU[0] + 1e-9] == 0), run["contacts"]
