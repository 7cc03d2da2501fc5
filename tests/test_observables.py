"""Observables against exact references: loop areas, I_d, decay fits, compression knees,
surface geometry and the indenter's first-contact height."""
import math

import numpy as np
import pytest

from spongemem.analysis.observables import (compression_observables, cycle_observables,
                                            envelopes, fit_decay, k_eff)
from spongemem.analysis.surface import (first_contact_height, footprint_half_width,
                                        surface_profile)


def test_triangle_loop_area_and_zero_crossing():
    # loading F = a I, unloading F = a I - b (a straight line that crosses zero at b/a)
    a, b, Ic = 100.0, 0.02, 1e-3
    up, dn = np.linspace(0, Ic, 101), np.linspace(Ic, 0, 101)   # dn starts with a vertical drop
    I = np.r_[up, dn]
    F = np.r_[a * up, a * dn - b]
    ob = cycle_observables(I, F)
    assert ob["I_c"] == pytest.approx(Ic)
    assert ob["I_d_force"] == pytest.approx(b / a, rel=1e-9)
    # loop area of two parallel lines a distance b apart over Ic: b Ic
    assert ob["dissipated_energy"] == pytest.approx(b * Ic, rel=1e-9)
    assert ob["F_min"] == pytest.approx(-b)


def test_elastic_loop_has_no_area_and_no_residual():
    I = np.r_[np.linspace(0, 1e-3, 50), np.linspace(1e-3, -1e-4, 56)[1:]]
    F = 30.0 * np.clip(I, 0, None) ** 1.5
    ob = cycle_observables(I, F)
    assert abs(ob["dissipated_energy"]) < 1e-12 * 30
    assert ob["I_d_force"] == pytest.approx(0.0, abs=2e-5)


def test_keff_and_envelopes_on_p2_minor_loops():
    # virgin loading F = k0 I; every unloading branch F = k1 (I - I_c) + k0 I_c with k1 > k0
    k0, k1 = 50.0, 200.0
    loops = []
    for Ic in (1e-3, 2e-3, 3e-3):
        up = np.linspace(0, Ic, 60)
        dn = np.linspace(Ic, 0, 60)[1:]
        F = np.r_[k0 * up, np.maximum(k1 * (dn - Ic) + k0 * Ic, 0)]
        loops.append((np.r_[up, dn], F))
    grid = np.linspace(1e-4, 3e-3, 30)
    lk, lr = envelopes(loops, grid)
    assert np.nanmax(np.abs(lk - k0)) < 1e-9
    # the lowest return branch at each depth is the one of the cycle reaching just beyond it
    I = grid[5]
    best = min(max(k1 * (I - Ic) + k0 * Ic, 0) / I for Ic in (1e-3, 2e-3, 3e-3) if Ic >= I)
    assert lr[5] == pytest.approx(best, rel=1e-3)
    ke = k_eff(loops[0][0], loops[0][1], 1e-9)
    assert np.isnan(ke[0]) and ke[10] == pytest.approx(k0)


@pytest.mark.parametrize("free", [False, True])
def test_decay_fit_recovers_D_with_noise(free):
    rng = np.random.default_rng(3)
    x = np.linspace(0, 6e-3, 40)
    I, D = 1.2e-3, 1.3e-3
    h = I * np.exp(-x / D) + rng.normal(0, 0.02 * I, x.size)
    f = fit_decay(x, h, None if free else I)
    assert f["D"] == pytest.approx(D, rel=0.05)
    assert 0 < f["D_err"] < 0.05 * D
    assert abs(f["D"] - D) < 4 * f["D_err"] + 1e-12


def test_decay_fit_refuses_flat_data():
    assert math.isnan(fit_decay(np.arange(2.0), np.ones(2))["D"])


def test_compression_knee_and_densification():
    g = np.linspace(0, 0.8, 161)
    gc, E0, E1 = 0.1, 1000.0, 50.0
    s = np.where(g < gc, E0 * g, E0 * gc + E1 * (g - gc))
    s = s + np.where(g > 0.6, 5e4 * (g - 0.6) ** 2, 0.0)  # densification
    ob = compression_observables(g, s)
    assert ob["gamma_c"] == pytest.approx(gc, abs=0.01)
    assert ob["plateau_stress"] == pytest.approx(E0 * gc + E1 * 0.25, rel=0.15)
    assert 0.55 < ob["densification_gamma"] < 0.75
    # a curve that never densifies reports None
    assert compression_observables(g[:60], s[:60])["densification_gamma"] is None


def test_surface_profile_of_a_tilted_rod_and_a_cap():
    # a rod from (0, 0) to (1, 1) of radius 0.1: the flank is the centreline raised by r sqrt(2)
    x = np.array([[0.0, 0.0], [1.0, 1.0]])
    h = surface_profile(x, np.array([[0, 1]]), np.array([0.1]), np.array([0.5, 1.05]))
    assert h[0] == pytest.approx(0.5 + 0.1 * math.sqrt(2), rel=1e-12)
    assert h[1] == pytest.approx(1.0 + math.sqrt(0.01 - 0.0025), rel=1e-12)


def test_first_contact_height_matches_geometry():
    # horizontal rod at y = 1 mm, r = 0.1 mm
    x = np.array([[-5e-3, 1e-3], [5e-3, 1e-3]])
    seg, r = np.array([[0, 1]]), np.array([1e-4])
    assert first_contact_height(x, seg, r, 0.0, "round", 2e-3) == pytest.approx(1.1e-3, rel=1e-9)
    assert first_contact_height(x, seg, r, 0.0, "flat", 2e-3) == pytest.approx(1.1e-3, rel=1e-9)
    # a single node-capped rod end below a cylinder of radius R offset by dx
    x = np.array([[0.0, 1e-3], [-5e-3, 1e-3]])
    R, dx = 1e-3, 5e-4
    y = first_contact_height(x, seg, r, dx, "round", 2 * R, samples=2000)
    assert y == pytest.approx(1e-3 + math.sqrt((R + 1e-4) ** 2 - dx**2) - R, rel=1e-6)
    assert first_contact_height(x, seg, r, 1.0, "round", 2 * R) == -math.inf


def test_footprint():
    assert footprint_half_width("flat", 2e-3, 1e-4) == 1e-3
    assert footprint_half_width("round", 2e-3, 1e-3) == pytest.approx(1e-3)
    assert footprint_half_width("round", 2e-3, 1e-4) == pytest.approx(math.sqrt(1e-6 - 0.81e-6))


def test_footprint_contact_of_a_flat_surface_pressed_flat_and_of_a_sawtooth():
    """A flat surface pressed uniformly by I_c: no roughness, every bin touched, mean push
    I_c. A sawtooth of peak to valley 2 a pressed by a < I_c < 2 a: the bins above the face
    are cut to it, the rest untouched; touched and push follow from the tooth's shape."""
    from spongemem.analysis.observables import footprint_contact

    x = np.linspace(-1e-3, 1e-3, 201)
    flat = np.zeros_like(x)
    fc = footprint_contact(x, flat, flat - 3e-4, 0.0, 1e-3, -3e-4, tol=1e-6)
    assert fc["roughness"] == 0.0 and fc["touched"] == 1.0
    assert abs(fc["push"] - 3e-4) < 1e-15
    a, Ic = 2e-4, 1e-4
    x = np.linspace(-1e-3, 1e-3, 2001)      # 200 bins a tooth
    saw = a * (2 * np.abs((x / 2e-4) % 1.0 - 0.5) * 2 - 1)     # from -a to +a, period 0.2 mm
    face = saw.max() - Ic
    fc = footprint_contact(x, saw, np.minimum(saw, face), 0.0, 1e-3, face, tol=1e-9)
    assert abs(fc["roughness"] - 2 * a) < 1e-12
    # a triangle wave spends the fraction Ic / (2 a) of its length above the face
    assert abs(fc["touched"] - Ic / (2 * a)) < 0.01
    # and the mean cut-off height is the cap triangles' area per length: Ic^2 / (4 a)
    assert abs(fc["push"] - Ic ** 2 / (4 * a)) < 0.02 * Ic ** 2 / (4 * a)


def test_footprint_contact_sees_only_its_footprint_and_skips_nan_bins():
    """A punch 1 mm wide at x = 1 mm pressed 0.1 mm into a flat surface: a tall bump outside
    its footprint and NaN bins inside change nothing; a tolerance below the gap between the
    surface and the face counts no bin as touched; no bin in the footprint gives NaN."""
    from spongemem.analysis.observables import footprint_contact

    x = np.linspace(-3e-3, 3e-3, 61)
    ref = np.where(np.abs(x + 2e-3) < 2e-4, 2e-3, 0.0)       # a bump at -2 mm
    inside = np.abs(x - 1e-3) <= 5e-4
    low = np.where(inside, -1e-4, ref)
    ref_nan = ref.copy()
    ref_nan[np.flatnonzero(inside)[:2]] = np.nan
    for r in (ref, ref_nan):
        fc = footprint_contact(x, r, low, 1e-3, 5e-4, -1e-4, tol=1e-6)
        assert fc["roughness"] == 0.0 and fc["touched"] == 1.0
        assert abs(fc["push"] - 1e-4) < 1e-15
    # the surface 0.05 mm below the face: within a 0.1 mm tolerance, not within 0.01 mm
    assert footprint_contact(x, ref, low - 5e-5, 1e-3, 5e-4, -1e-4, tol=1e-4)["touched"] == 1.0
    assert footprint_contact(x, ref, low - 5e-5, 1e-3, 5e-4, -1e-4, tol=1e-5)["touched"] == 0.0
    gone = footprint_contact(x, np.where(inside, np.nan, ref), low, 1e-3, 5e-4, -1e-4, tol=1e-6)
    assert all(np.isnan(v) for v in gone.values())
