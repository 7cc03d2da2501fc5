"""Analytic references for the rod mechanics, collected in one place.

- Euler buckling of a single rod, pinned-pinned pi^2 EI/L^2 and clamped-clamped 4 pi^2 EI/L^2,
  with the discretisation error falling as the segment count doubles;
- elastica post-buckling P/Pc = 1 + d/(2L) + (9/32)(d/L)^2 (d the inextensible end-shortening);
- Gibson-Ashby small-strain modulus of a regular honeycomb, E* b = 27.7 EI/l^3 (from
  E* = 2.31 E_s (t/l)^3 with E_s b t^3/12 = EI), in both orientations, and Poisson's ratio 1;
  the same for re-entrant honeycombs, whose Poisson's ratio is negative; the Gibson-Ashby
  shear modulus of both.
"""
import math

import numpy as np
import pytest

import spongemem as sm
from spongemem.engine import Contact, Simulation
from spongemem.engine.linear import solve_displacements, stiffness_matrix

E = 1e6
LROD = 1e-2


def _rod_sim(n, clamped):
    r = LROD / 100
    g = 1 if clamped else 0
    net = sm.single_rod(LROD, r=r, segments=n, material=sm.Material(E=E), y=0.01, ghosts=g)
    sim = Simulation(net, floor=None, plates=False, gravity=0.0)
    s = net.nodes[:, 0] - net.nodes[g, 0]
    shape = 1 - np.cos(2 * math.pi * s / LROD) if clamped else np.sin(math.pi * s / LROD)
    sim.x[:, 1] += 1e-4 * LROD * shape          # imperfection selecting the first mode
    N = net.n_nodes
    if clamped:
        left, right = [0, 1], [N - 1, N - 2]
        sim.clamp(1, 0)
        sim.clamp(N - 2, N - 1)
    else:
        left, right = [0], [N - 1]
        sim.fix(left)
        sim.fix(right)
    EI = E * math.pi * r**4 / 4
    Pc = (4 if clamped else 1) * math.pi**2 * EI / LROD**2
    inner = slice(g, N - g)
    return sim, right, inner, Pc


def _load_at(sim, right, inner, Pc, d, method="fire"):
    """Axial load P (N) and inextensible end-shortening ratio at imposed shortening d*L."""
    sim.x[right, 0] = sim.network.nodes[right, 0] - d * LROD
    res = sim.relax(ftol=1e-9 * Pc, max_iter=500_000, method=method)
    assert res.converged
    P = float(sim.f[right, 0].sum())
    p = sim.x[inner]
    arc = np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1))
    chord = np.linalg.norm(p[-1] - p[0])
    return P, 1 - chord / arc


def _elastica(db):
    return 1 + db / 2 + 9 / 32 * db**2


@pytest.mark.parametrize("clamped", [False, True], ids=["pinned", "clamped"])
def test_euler_load_converges(clamped):
    errors = []
    for n in (8, 16, 32):
        sim, right, inner, Pc = _rod_sim(n, clamped)
        P, db = _load_at(sim, right, inner, Pc, 0.01)
        # remove the (tiny) post-buckling rise to estimate the critical load itself
        errors.append(abs(P / _elastica(db) / Pc - 1))
    print("relative error of Pc for n = 8, 16, 32:", errors)
    assert errors[-1] < 0.01, errors
    # second-order discretisation: each doubling cuts the error at least by 2.5
    assert errors[1] < errors[0] / 2.5 and errors[2] < errors[1] / 2.5, errors


@pytest.mark.parametrize("method", ["fire", "precon"])
def test_post_buckling_elastica(method):
    sim, right, inner, Pc = _rod_sim(64, clamped=False)
    for d in (0.01, 0.02, 0.035, 0.05):
        P, db = _load_at(sim, right, inner, Pc, d, method)
        assert abs(P / Pc / _elastica(db) - 1) < 0.005, (d, P / Pc, _elastica(db))


def _centre_gradient(net, u, box):
    """The displacement gradient du_i/dx_j (2 x 2) of a linear fit to the displacements ``u``
    (n_nodes x 2, m) of the junction nodes inside the mask ``box``: the strain of the sample's
    centre, free of the rods' own bending between junctions."""
    sel = np.zeros(net.n_nodes, bool)
    sel[net.junction_node] = True
    sel &= box
    A = np.c_[net.nodes[sel], np.ones(sel.sum())]
    return np.linalg.lstsq(A, u[sel], rcond=None)[0][:2].T


def _honeycomb_modulus(orientation, nx=20, ny=20, segments=12, r_over_l=0.02, build=None,
                       pitch=math.sqrt(3), **kw):
    """Small-strain response of a honeycomb squeezed between frictionless plates: the plate
    nodes are held in x and free in y, the solve is the engine's own tangent stiffness.
    ``build`` (default :func:`spongemem.honeycomb`) and its keywords ``kw`` make the network;
    ``pitch`` is the spacing of the axial walls across the load in units of l (orientation
    "x"). Returns E* b (N/m) in units of EI/l^3 and Poisson's ratio."""
    l = 1e-3
    r = r_over_l * l
    net = (build or sm.honeycomb)(nx, ny, l=l, r=r, segments=segments, orientation=orientation,
                                  material=sm.Material(E=E), **kw)
    sim = Simulation(net, contact=Contact(mu=0.0), floor=None, plates=False, gravity=0.0)
    K = stiffness_matrix(sim)
    X, L0, H, eps = net.nodes, net.width, net.height, 1e-4
    left = np.nonzero(X[:, 0] < 1.01 * r)[0]
    right = np.nonzero(X[:, 0] > L0 - 1.01 * r)[0]
    pres = {2 * i: eps * L0 / 2 for i in left}
    pres.update({2 * i: -eps * L0 / 2 for i in right})
    pres[2 * left[0] + 1] = 0.0
    u, reac = solve_displacements(K, pres)
    u = u.reshape(-1, 2)
    centre = ((X[:, 0] > 0.3 * L0) & (X[:, 0] < 0.7 * L0) & (X[:, 1] > 0.3 * H)
              & (X[:, 1] < 0.7 * H))
    grad = _centre_gradient(net, u, centre)
    exx, eyy = grad[0, 0], grad[1, 1]
    EI = E * math.pi * r**4 / 4
    if orientation == "y":
        # every zigzag chain along x carries the same force (vertical rods carry none), so the
        # plate force over the height is the stress of the centre too
        sigma_b = -reac[2 * right].sum() / H
    else:
        # centre stress from the tension of the centre's axial rods, one per pitch * l
        md = sim.model
        x1 = X + u
        seg = md.seg
        d0 = X[seg[:, 1]] - X[seg[:, 0]]
        mid = 0.5 * (X[seg[:, 0]] + X[seg[:, 1]])
        axial = ((np.abs(d0[:, 1]) < 1e-9 * l) & (mid[:, 0] > 0.3 * L0) & (mid[:, 0] < 0.7 * L0)
                 & (mid[:, 1] > 0.3 * H) & (mid[:, 1] < 0.7 * H))
        T = md.seg_k * (np.linalg.norm(x1[seg[:, 1]] - x1[seg[:, 0]], axis=1) - md.seg_l0)
        sigma_b = -T[axial].mean() / (pitch * l)
    Eb = sigma_b / (-exx)
    return Eb / (EI / l**3), -eyy / exx


@pytest.mark.parametrize("orientation", ["x", "y"])
def test_gibson_ashby_modulus_and_poisson(orientation):
    Eb, nu = _honeycomb_modulus(orientation)
    assert abs(Eb / 27.7 - 1) < 0.05, Eb
    assert abs(nu - 1) < 0.10, nu


def _gibson_ashby(aspect, theta, orientation):
    """Gibson-Ashby (bending only) E* b in units of EI/l^3 (E_s (t/l)^3 b = 12 EI/l^3) and
    Poisson's ratio of a hexagonal honeycomb with walls h = aspect * l and inclined walls at
    theta from the axis across them, loaded across the walls ("y": walls vertical) or along
    them ("x")."""
    c, s = math.cos(theta), math.sin(theta)
    if orientation == "y":
        return 12 * c / ((aspect + s) * s * s), c * c / ((aspect + s) * s)
    return 12 * (aspect + s) / c**3, (aspect + s) * s / (c * c)


@pytest.mark.parametrize("orientation", ["x", "y"])
@pytest.mark.parametrize("angle", [30.0, 20.0])
def test_reentrant_modulus_and_negative_poisson(orientation, angle):
    """Re-entrant honeycomb (theta = -angle, h = 2 l): Gibson-Ashby's modulus within 5 % and
    its negative Poisson's ratio (-1 at 30 degrees; -1.56 and -0.64 at 20) within 10 %."""
    Eb_ref, nu_ref = _gibson_ashby(2.0, -math.radians(angle), orientation)
    Eb, nu = _honeycomb_modulus(orientation, build=sm.reentrant, angle_deg=angle,
                                pitch=2 * math.cos(math.radians(angle)))
    assert abs(Eb / Eb_ref - 1) < 0.05, (Eb, Eb_ref)
    assert abs(nu / nu_ref - 1) < 0.10, (nu, nu_ref)


def _shear_force(build, nx, ny=10, segments=12, r_over_l=0.02):
    """Simple shear of a honeycomb (walls vertical) between a clamped floor row and a clamped
    top row moved by gamma H along x: the top's reaction (N per layer), the width (m), the
    shear strain of the centre and EI/l^3 (N/m)."""
    l = 1e-3
    r = r_over_l * l
    net = build(nx, ny, l=l, r=r, segments=segments, material=sm.Material(E=E))
    sim = Simulation(net, contact=Contact(mu=0.0), floor=None, plates=False, gravity=0.0)
    X, H, g = net.nodes, net.height, 1e-4
    bottom = np.nonzero(X[:, 1] < 1.01 * r)[0]
    top = np.nonzero(X[:, 1] > H - 1.01 * r)[0]
    pres = {2 * i + k: 0.0 for i in np.r_[bottom, top] for k in (0, 1)}
    pres.update({2 * i: g * H for i in top})
    u, reac = solve_displacements(stiffness_matrix(sim), pres)
    u = u.reshape(-1, 2)
    grad = _centre_gradient(net, u, (np.abs(X[:, 0] / net.width - 0.5) < 0.1)
                            & (np.abs(X[:, 1] / H - 0.5) < 0.2))
    shear = grad[0, 1] + grad[1, 0]
    return reac[2 * top].sum(), net.width, shear, E * math.pi * r**4 / 4 / l**3


@pytest.mark.parametrize("build, aspect, theta", [(sm.honeycomb, 1.0, 30.0),
                                                  (sm.reentrant, 2.0, -30.0)])
def test_gibson_ashby_shear_modulus(build, aspect, theta):
    """G* b = 12 EI/l^3 (h/l + sin theta) / ((h/l)^2 (1 + 2 h/l) cos theta) within 5 %: 6.93
    EI/l^3 for the regular honeycomb, 1.04 for the re-entrant one (a quarter and 1/27 of
    E* b: the re-entrant strip buckles in shear at small strain). The free sides' boundary
    layers cancel in the difference between a sample 30 and 60 cells wide."""
    c, s = math.cos(math.radians(theta)), math.sin(math.radians(theta))
    ref = 12 * (aspect + s) / (aspect**2 * (1 + 2 * aspect) * c)
    F1, L1, _, _ = _shear_force(build, 30)
    F2, L2, shear, unit = _shear_force(build, 60)
    G = (F2 - F1) / (L2 - L1) / shear / unit
    assert abs(G / ref - 1) < 0.05, (G, ref)


def test_modulus_check_can_fail():
    """The same measurement on a coarse rod discretisation misses Gibson-Ashby by more than the
    tolerance, so the check above is not vacuous."""
    Eb, _ = _honeycomb_modulus("y", nx=8, ny=8, segments=2, r_over_l=0.05)
    assert abs(Eb / 27.7 - 1) > 0.05, Eb


def test_branchless_atan2_matches_atan2_over_the_circle():
    from spongemem.engine.kernels import atan2_branchless
    import numba

    @numba.njit
    def many(y, x):
        out = np.empty(y.shape[0])
        for i in range(y.shape[0]):
            out[i] = atan2_branchless(y[i], x[i])
        return out

    phi = np.linspace(-math.pi + 1e-9, math.pi - 1e-9, 100_001)
    for scale in (1e-9, 1e-4, 1.0, 1e3):
        got = many(scale * np.sin(phi), scale * np.cos(phi))
        assert np.abs(got - np.arctan2(np.sin(phi), np.cos(phi))).max() < 1e-15


@pytest.mark.parametrize("phi_deg", [-179.0, -120.0, -30.0, 0.5, 22.6, 45.0, 100.0, 179.0])
def test_hinge_energy_and_force_at_large_turning_angles(phi_deg):
    """One hinge, straight at rest, turned by phi: energy k phi^2 / 2 with no wrap up to
    +-179 degrees, and the force is minus its gradient."""
    from spongemem.engine.contact import E_BEND
    from spongemem.engine.kernels import _bend
    phi = math.radians(phi_deg)
    x = np.array([[0.0, 0.0], [1e-3, 0.0], [1e-3 + 1e-3 * math.cos(phi), 1e-3 * math.sin(phi)]])
    hinge = np.array([[0, 1, 2]])
    th0 = np.array([[1.0, 0.0]])
    kb = np.array([2e-4])

    def energy_force(xx):
        fb = np.zeros((3, 2))
        st = np.zeros(E_BEND + 64)
        _bend(xx, np.zeros_like(xx), hinge, th0, kb, np.zeros(1), fb, 0, 1, st, 0.0)
        return st[E_BEND], fb

    U, f = energy_force(x)
    assert U == pytest.approx(0.5 * kb[0] * phi ** 2, rel=1e-12)
    h = 1e-9
    for n in range(3):
        for d in range(2):
            xp, xm = x.copy(), x.copy()
            xp[n, d] += h
            xm[n, d] -= h
            grad = (energy_force(xp)[0] - energy_force(xm)[0]) / (2 * h)
            assert f[n, d] == pytest.approx(-grad, rel=1e-5, abs=1e-9 * abs(kb[0]) / 1e-3)
