"""Physics tests of the reduced models (block, chain, Preisach ensemble) and their fits."""
import numpy as np
import pytest

from spongemem.models import BlockModel, ChainModel, cycle, cycle_observables, p1_paths, p2_path
from spongemem.models.block import f_plate
from spongemem.models.paths import cycle_slices
from spongemem.models.fit import fit_block, fit_chain, fit_preisach, plot_fit
from spongemem.models.preisach import PreisachModel
from spongemem.models.synthetic import synthetic_loops

MM = 1e-3


def p1_observables(model, I_c_list, step=0.1 * MM):
    """(I_c, I_d surface, loop area) of P1 cycles (erase before each)."""
    out = []
    for p in p1_paths(I_c_list, step):
        F = model.force(p, reset=True)
        o = cycle_observables(p, F)[0]
        out.append((o["I_c"], model.surface_depth(), o["dissipated_energy"]))
    return np.array(out)


# ------------------------------------------------------------------------------- block
def test_block_closed_form_matches_return_mapping():
    b = BlockModel(k=100.0, mu=0.5, f_plate=f_plate(8000.0, np.pi * 2.5e-3 ** 2))
    rng = np.random.default_rng(0)
    walk = np.clip(np.cumsum(rng.normal(0, 0.2 * MM, 3000)), 0, None)
    walk[500:510] = walk[499]                          # holds
    for path in (p2_path([0.3 * MM, 0.6 * MM, 1.2 * MM, 2.5 * MM], 0.02 * MM), walk):
        F_step = b.force(path)
        F_closed = b.force_closed_form(path)
        assert np.max(np.abs(F_step - F_closed)) <= 1e-9 * np.max(np.abs(F_closed))


def test_block_eq2_residual_dent_and_loop_area():
    b = BlockModel(k=100.0, mu=0.5, f_plate=0.2)      # f_s/k = 1 mm
    for I_c in (0.3 * MM, 0.9 * MM, 2 * MM, 5 * MM):
        path = np.concatenate([[0.0], cycle(I_c, 0.01 * MM)])
        F = b.force(path)
        x_d = b.surface_depth()
        expect = I_c if b.k * I_c < b.f_s else b.f_s / b.k
        assert x_d == pytest.approx(expect, rel=1e-12)
        assert b.x_d(I_c) == pytest.approx(expect, rel=1e-12)
        assert F.max() == pytest.approx(b.k * I_c + b.f_s, rel=1e-12)     # eq. 1
        area = cycle_observables(path, F)[0]["dissipated_energy"]
        # the closed form is exact; the trapezoid smears each force jump (f_s at I = 0+,
        # 2 f_s at the turning point) over one 0.01 mm sample: error <= 2 f_s step
        assert abs(area - b.loop_area(I_c)) <= 2 * b.f_s * 0.01 * MM
    assert np.all(F >= 0)                               # the indenter never pulls


# ------------------------------------------------------------------------------- chain
@pytest.mark.parametrize("sliding", [False, True])
def test_chain_dent_decays_with_analytic_length(sliding):
    # sticking: thresholds never reached; sliding: f_plate = 0, every moved block slips
    c = ChainModel(n_blocks=161, f_plate=0.0 if sliding else 10.0)
    c.force(np.linspace(0, 5 * MM, 11))
    x, u = c.profile()
    D = c.decay_length(sliding=sliding)
    right = np.arange(c.n_blocks) > c.n_blocks // 2
    sel = right & (x > 0) & (x < 4 * D)
    D_fit = -1.0 / np.polyfit(x[sel], np.log(u[sel]), 1)[0]
    assert D_fit == pytest.approx(D, rel=0.02)
    # friction localizes differently from elasticity: the two lengths really differ
    assert abs(c.decay_length(True) / c.decay_length(False) - 1) > 0.2


def test_chain_single_jenkins_limit():
    # negligible coupling: the punched block is a Jenkins element with a growing threshold
    c = ChainModel(k=5.0, k_c=1e-9, mu=0.5, f_plate=0.002, beta=1.0, n_blocks=3, n_punch=1)
    for I_c in (2 * MM, 7 * MM):
        c.force(np.concatenate([[0.0], cycle(I_c, 0.05 * MM)]))
        expect = (1 - c.mu * c.beta) * I_c - c.mu * c.f_plate / c.k
        assert c.surface_depth() == pytest.approx(expect, rel=1e-6)


def test_chain_memory_grows_and_area_is_quadratic():
    Ics = np.array([2, 4, 8, 16]) * MM
    obs = p1_observables(ChainModel(), Ics)
    I_d = obs[:, 1]
    assert np.all(np.diff(I_d) > 0)
    assert I_d[-1] / I_d[-2] > 1.8                      # no saturation (x2 in I_c -> ~x2)
    block = BlockModel(k=5.0, mu=0.5, f_plate=0.002)     # same k and mu*f: saturates at f_s/k
    assert I_d[-1] > 10 * block.f_s / block.k
    p = np.polyfit(np.log(obs[:, 0]), np.log(obs[:, 2]), 1)[0]
    assert 1.7 <= p <= 2.3


def test_chain_return_point_memory_p2():
    c = ChainModel()
    step = 0.1 * MM
    virgin = np.linspace(0, 12 * MM, 121)
    F_v = c.force(virgin)
    states = {}
    for j, I in enumerate(virgin):                       # states on the virgin curve
        c.force(virgin[: j + 1])
        states[round(I / step)] = c.u.copy()
    path = p2_path([3 * MM, 6 * MM, 12 * MM], step)
    F = c.force(path, reset=True)
    scale = np.max(F_v)
    # each reload rejoins the virgin curve where the previous cycle left it, and follows it
    ref = np.interp(path, virgin, F_v)
    slices = cycle_slices(path)
    for prev_Ic, sl in zip([3 * MM, 6 * MM], slices[1:]):
        I, Fs, R = path[sl], F[sl], ref[sl]
        load = np.arange(I.size) <= np.argmax(I)
        on = load & (I >= prev_Ic - 1e-15)
        assert np.max(np.abs(Fs[on] - R[on])) <= 1e-9 * scale
        inside = load & ~on & (I > 0)
        assert np.all(Fs[inside] <= R[inside] + 1e-12)      # the stored dent lowers the force
        assert np.any(Fs[inside] < R[inside] - 0.05 * scale)
    # state identity at the return point
    j = int(np.nonzero(np.isclose(path, 6 * MM))[0][1])  # 6 mm reached again in cycle 3
    c.force(path[: j + 1])
    assert np.max(np.abs(c.u - states[60])) <= 1e-9 * 6 * MM


def test_chain_steps_are_equilibria_with_monotone_motion():
    # checks the solver's premises: Coulomb bounds hold, free blocks are in equilibrium, and
    # each block moves in the punch's direction during a monotone step (comparison principle)
    c = ChainModel(n_blocks=41)
    path = p2_path([2 * MM, 5 * MM], 0.25 * MM)
    c.reset()
    u_old = c.u.copy()
    for n in range(1, path.size):
        c.force(path[n:n + 1], reset=False)
        dI = path[n] - path[n - 1]
        assert np.all(np.sign(dI) * (c.u - u_old) >= -1e-15)
        tau = c.mu * (c.f_plate + c.beta * c.k * c.umax)
        assert np.all(np.abs(c.g) <= tau * (1 + 1e-12) + 1e-15)
        lap = np.zeros_like(c.u)
        lap[:-1] += c.u[:-1] - c.u[1:]
        lap[1:] += c.u[1:] - c.u[:-1]
        r = c.g + c.k_e * c.u + c.k_c * lap
        assert np.max(np.abs(r[~c.punched])) <= 1e-10 * max(np.max(np.abs(c.g)), 1e-12)
        assert np.all(r[c.punched] >= -1e-12) and c.F == pytest.approx(
            np.sum(r[c.punched & (np.abs(c.u - path[n]) < 1e-15)]), abs=1e-12)
        u_old = c.u.copy()


def test_chain_step_size_independent():
    c = ChainModel()
    c.force(p2_path([3 * MM, 6 * MM], 0.05 * MM))
    fine, F_fine = c.u.copy(), c.surface_depth()
    c.force(p2_path([3 * MM, 6 * MM], 1.0 * MM))
    assert np.max(np.abs(c.u - fine)) <= 1e-12
    assert c.surface_depth() == pytest.approx(F_fine, rel=1e-12)


# ---------------------------------------------------------------------------- Preisach
def _pm():
    return PreisachModel.from_params({"k0": 20.0, "k_sum": 30.0, "r_med": 1 * MM, "sigma": 0.8})


def test_preisach_return_point_memory():
    pm = _pm()
    pts = [0, 8, 3, 6, 4, 6]                             # the 6-4-6 minor loop closes at 6
    path = np.concatenate([np.linspace(a, b, 41)[1:] for a, b in zip(pts[:-1], pts[1:])]) * MM
    F = pm.force(np.concatenate([[0.0], path]))
    i1 = 40 * 3                                          # end of 3 -> 6 (1 + 3 legs of 40)
    assert F[i1] == pytest.approx(F[-1], rel=1e-12)
    pm.force(np.concatenate([[0.0], path[:i1]]))
    g1 = pm.g.copy()
    pm.force(np.concatenate([[0.0], path]))
    assert np.max(np.abs(pm.g - g1)) <= 1e-12 * np.max(pm.f_j)


def test_preisach_wiping_out():
    pm = _pm()
    pts = [0, 8, 2, 6, 3, 5, 10]
    path = np.concatenate([np.linspace(a, b, 61)[1:] for a, b in zip(pts[:-1], pts[1:])]) * MM
    F = pm.force(np.concatenate([[0.0], path]))[1:]
    g_hist = pm.g.copy()
    last = path[-60:]
    F_v = pm.virgin_force(last)
    beyond = last > 8 * MM + 1e-12
    assert np.max(np.abs(F[-60:][beyond] - F_v[beyond])) <= 1e-12 * F_v.max()
    pm.force(np.array([0.0, 10 * MM]))                   # virgin state at the same depth
    assert np.max(np.abs(pm.g - g_hist)) <= 1e-12 * np.max(pm.f_j)


def test_preisach_from_chain_virgin_curve_reproduces_chain_loops():
    c = ChainModel(beta=0.0)                             # constant thresholds: Masing-like
    Iv = np.linspace(0, 16 * MM, 161)
    pm = PreisachModel.from_virgin_curve(Iv, c.force(Iv))
    path = p2_path([4 * MM, 8 * MM, 16 * MM], 0.1 * MM)
    F_c, F_p = c.force(path), pm.force(path)
    assert np.max(np.abs(F_c - F_p)) <= 0.01 * np.max(F_c)
    assert pm.surface_depth() == pytest.approx(c.surface_depth(), rel=0.01)


# --------------------------------------------------------------------------------- fits
PATH = p2_path([2 * MM, 4 * MM, 6 * MM, 8 * MM], 0.2 * MM)


def _check(result, truth, rel=0.05):
    for n, v in truth.items():
        assert result.values[n] == pytest.approx(v, rel=rel), n
        assert np.isfinite(result.stderr[n]) and result.stderr[n] > 0
        assert abs(result.values[n] - v) <= 3 * result.stderr[n] + 0.01 * abs(v), n  # honest errors
    assert result.rms_rel == pytest.approx(0.02, rel=0.25)  # the noise level, not more


def test_fit_block_recovers_parameters():
    b = BlockModel(k=100.0, mu=0.5, f_plate=0.157)
    d, f, _ = synthetic_loops(b, PATH, seed=11)
    r = fit_block(d, f, f_plate=0.157)
    _check(r, {"k": 100.0, "mu_f": 0.5 * 0.157})
    assert r.model.mu == pytest.approx(0.5, rel=0.05)


def test_fit_chain_recovers_parameters():
    c = ChainModel(f_plate=0.01)                        # mu f_plate = 5 mN, mu beta = 0.5
    d, f, _ = synthetic_loops(c, PATH, seed=12)
    r = fit_chain(d, f, start={"k": 3.0, "mu_f": 0.002, "mu_beta": 0.3})
    _check(r, {"k": 5.0, "mu_f": 0.005, "mu_beta": 0.5})


def test_fit_preisach_recovers_parameters_and_plots():
    # all slip lengths (r_med e^{+-3 sigma} = 0.7-5.7 mm) inside the tested depths (an element
    # that never slips is indistinguishable from k0) and resolved by many samples
    truth = {"k0": 20.0, "k_sum": 30.0, "r_med": 2 * MM, "sigma": 0.35}
    d, f, _ = synthetic_loops(PreisachModel.from_params(truth), PATH, seed=13)
    r = fit_preisach(d, f, start={"k0": 10.0, "k_sum": 20.0, "r_med": 1 * MM, "sigma": 0.5})
    _check(r, truth)
    fig = plot_fit(r, d, f)
    assert fig.axes[0].get_xlabel().endswith("(m)")


def test_synthetic_is_seeded():
    b = BlockModel(k=100.0, mu=0.5, f_plate=0.157)
    a1 = synthetic_loops(b, PATH, seed=5)[1]
    a2 = synthetic_loops(b, PATH, seed=5)[1]
    assert np.array_equal(a1, a2)
    assert not np.array_equal(a1, synthetic_loops(b, PATH, seed=6)[1])


def test_model_run_directory_and_fit_cli(tmp_path):
    """A block driven through P2 writes a run directory; `spongemem fit` on it recovers the
    block's k and mu f_plate (noise-free data: to 1e-3)."""
    import json
    from typer.testing import CliRunner

    from spongemem.cli import app
    from spongemem.models import BlockModel
    from spongemem.models.rundir import write_model_run

    block = BlockModel(k=80.0, mu=0.5, f_plate=0.1)
    s = write_model_run(block, [1e-3, 2e-3, 3e-3], 2e-5, tmp_path / "run", gamma=0.6, mu=0.5)
    assert [c["index"] for c in s["cycles"]] == [0, 1, 2]
    # above the slip threshold the block slides back to x_d = mu f / k
    assert s["cycles"][-1]["I_d_surface"] == pytest.approx(0.05 / 80.0, rel=1e-9)
    res = CliRunner().invoke(app, ["fit", str(tmp_path / "run"), "--model", "block"])
    assert res.exit_code == 0, res.output
    fit = json.loads((tmp_path / "run" / "fit_block.json").read_text())
    assert fit["fitted"]["k"]["value"] == pytest.approx(80.0, rel=1e-3)
    assert fit["fitted"]["mu_f"]["value"] == pytest.approx(0.05, rel=1e-3)
    assert (tmp_path / "run" / "plots" / "fit_block.png").is_file()
    bad = CliRunner().invoke(app, ["fit", str(tmp_path / "run"), "--model", "spline"])
    assert bad.exit_code == 2 and "model:" in bad.output


def test_models_run_the_protocol_objects(tmp_path):
    """A [model] config runs P2 and an erase on the block through `spongemem run` and writes the
    same run directory: below gamma_c no friction (no dent), above it the paper's x_d; the
    erase (release) clears the dent."""
    from spongemem.protocol import parse_config, run_config

    cfg = parse_config({
        "model": {"kind": "block", "params": {"k": 80.0, "mu": 0.5, "f_plate": 0.1},
                  "step": 2e-5, "gamma_c": 0.1},
        "steps": [{"type": "compress", "gamma": 0.05}, {"type": "p2", "I_c": [1e-3]},
                  {"type": "release"}, {"type": "compress", "gamma": 0.6},
                  {"type": "p2", "I_c": [1e-3, 2e-3]}, {"type": "friction", "mu": 0.0},
                  {"type": "p2", "I_c": [3e-3]}]})
    s = run_config(cfg, tmp_path / "m")
    d = [c["I_d_surface"] for c in s["cycles"]]
    assert d[0] == 0.0                                   # elastic state
    assert d[1] == pytest.approx(0.05 / 80.0, rel=1e-9)  # x_d = mu f / k (k I_c > mu f)
    assert d[2] == pytest.approx(0.05 / 80.0, rel=1e-9)
    assert d[3] == 0.0                                   # mu = 0: no memory
    assert [c["mu"] for c in s["cycles"]] == [0.5, 0.5, 0.5, 0.0]
    from spongemem.plots.figures import plot_run
    from spongemem.results.rundir import load_run
    assert plot_run(load_run(tmp_path / "m"))


def test_chain_densification_stop_is_elastic_and_engages_at_u_g():
    """mu = 0 leaves only the stop k_e max(u - u_g, 0): no force until the punch passes u_g
    (the free chain follows it), then an elastic force linear in I - u_g that unloading retraces."""
    c = ChainModel(k=5.0, k_c=50.0, mu=0.0, f_plate=0.0, beta=0.0, k_e=4.0, u_g=1e-3,
                   n_blocks=41, n_punch=5, a=1e-3)
    up = np.linspace(0.0, 3e-3, 61)
    F = c.force(np.r_[up, up[::-1]])
    Fl, Fu = F[:61], F[61:][::-1]
    assert np.all(Fl[up <= 1e-3] == 0.0)
    beyond = up > 1.05e-3
    slope = np.polyfit(up[beyond] - 1e-3, Fl[beyond], 1)
    assert abs(slope[1]) < 1e-9 * Fl.max()                     # linear from u_g on
    assert np.allclose(Fl[beyond], np.polyval(slope, up[beyond] - 1e-3), rtol=1e-9)
    assert np.allclose(Fu, Fl, atol=1e-12)                     # no hysteresis without friction
    assert c.decay_length() == pytest.approx(1e-3 / np.arccosh(1 + 5.0 / 100.0))


def test_fit_run_chain_recovers_a_chain_run_across_an_erase(tmp_path):
    """A chain driven through P2, an erase and one more cycle: `fit_run` splits the cycles into
    two histories at the erase and recovers all six chain parameters (noise-free: to 0.1 %),
    with a residual far below the single block's."""
    from spongemem.models.fit_run import cycles_of_state, fit_run
    from spongemem.protocol import parse_config, run_config
    from spongemem.results.rundir import load_run

    truth = {"k": 5.0, "k_c": 60.0, "mu": 0.5, "f_plate": 0.004, "beta": 0.6, "k_e": 3.0,
             "u_g": 1.5e-3}
    cfg = parse_config({"model": {"kind": "chain", "params": truth, "step": 5e-5},
                        "steps": [{"type": "compress", "gamma": 0.6},
                                  {"type": "p2", "I_c": [1e-3, 2e-3, 3e-3]}, {"type": "release"},
                                  {"type": "compress", "gamma": 0.6}, {"type": "p2", "I_c": [2.5e-3]}]})
    run_config(cfg, tmp_path / "c")
    run = load_run(tmp_path / "c")
    depth, force, state = cycles_of_state(run)
    assert state["cycles"] == 4 and state["histories"] == 2 and len(depth) == 2
    r = fit_run(run, "chain")[0]
    want = {"k": 5.0, "k_c": 60.0, "mu_f": 0.002, "mu_beta": 0.3, "k_e": 3.0, "u_g": 1.5e-3}
    for n, v in want.items():
        assert r.values[n] == pytest.approx(v, rel=1e-3), n
    assert r.rms_rel < 0.2 * fit_run(run, "block")[0].rms_rel
