"""The paper's claims on a small network (the demo shows them on the default one).

Status (measured with seed 1; single runs scatter by about 0.1 I_c with rounding-level
changes, the relaxation method and the contact rule): claims 1 and 2 hold (plastic
I_d/I_c = 0.299, 0.351, unchanged since junctions and touches of two nodes count once;
0.326, 0.352 before the contact distances followed the material points). Claim 3 does NOT
hold on this network and is marked strict xfail, so the suite records it and turns red the
day it starts to hold (remove the marker then): with rod-rod mu = 0 the dent is 0.333, 0.305
of I_c (0.333, 0.33 in session 8; 0.274, 0.24 before). The punch (3 l) covers most of the
compressed sample (about 4 l between the plates), whose plates and floor keep mu = 0.5, and
that friction is what holds the dent: with every body's friction switched off after the
compression the packing springs back (tested below, as on the demo's network, see the demo
report's seed table). Claim 5 holds on this network with the demo's quasi-static erase
check (punch jumps of l/16, since session 12). On the demo's 10 x 5 network with a 4 l
punch claim 3 holds on seed 1 (mu = 0: 0.007, 0.002; mu = 0.5: 0.32-0.37).
"""
import pytest

from spongemem.protocol import parse_config, run_config

L = 5e-4


def _ratios(tmp_path, name, gamma, mu, bodies_off=False):
    """I_d(surface)/I_c of P2 to 2 and 3 l after compressing to ``gamma`` with rod-rod ``mu``
    (plates, floor and punch 0.5; with ``bodies_off`` every friction is switched off after
    the compression)."""
    steps = [{"type": "compress", "gamma": gamma}, {"type": "p2", "I_c": [2 * L, 3 * L]}]
    if bodies_off:
        steps.insert(1, {"type": "friction", "mu": 0.0, "bodies": True})
    cfg = parse_config({
        "name": name,
        "network": {"kind": "honeycomb", "nx": 6, "ny": 4, "l": L, "r": 8e-5, "segments": 4,
                    "perturbation": 0.05, "seed": 1},
        "contact": {"mu": mu, "plate_mu": 0.5, "floor_mu": 0.5},
        "indenters": [{"shape": "flat", "width": 3 * L, "mu": 0.5}],
        "solver": {"inertial_number": 0.04},
        "output": {"samples_per_rod": 2, "snapshots": False},
        "steps": steps})
    s = run_config(cfg, tmp_path / name)
    out = [c["I_d_surface"] / c["I_c"] for c in s["cycles"]]
    print(name, [round(v, 3) for v in out])
    return out


@pytest.fixture(scope="module")
def plastic_dir(tmp_path_factory):
    base = tmp_path_factory.mktemp("mem")
    return _ratios(base, "plastic", 0.6, 0.5), base / "plastic"


@pytest.fixture(scope="module")
def plastic(plastic_dir):
    return plastic_dir[0]


@pytest.mark.slow
def test_elastic_state_springs_back(tmp_path):
    assert all(v <= 0.03 for v in _ratios(tmp_path, "elastic", 0.1, 0.5))


@pytest.mark.slow
def test_plastic_state_keeps_the_dent(plastic):
    assert all(v >= 0.1 for v in plastic)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="with rod-rod mu = 0 the dent is still 0.33 and 0.31 "
                   "of I_c on this narrow sample (punch 3 l between plates 4 l apart), held by "
                   "the plates' and floor's friction (the next test)")
def test_friction_is_the_cause(tmp_path, plastic):
    frictionless = _ratios(tmp_path, "frictionless", 0.6, 0.0)
    for v0, v in zip(frictionless, plastic):
        assert v0 <= 0.03
        assert v0 <= 0.25 * v


@pytest.mark.slow
def test_the_frictionless_dent_is_held_by_the_bodies_friction(tmp_path):
    """What keeps the frictionless dents of the test above: with the plates', floor's and
    punch's friction switched off too after the compression the packing springs back."""
    assert all(abs(v) <= 0.03 for v in _ratios(tmp_path, "frictionless_bodies", 0.6, 0.0,
                                               bodies_off=True))


@pytest.mark.slow
def test_chain_fits_the_network_far_better_than_the_block(plastic_dir):
    """Issue 4: the frictional block chain (stick-slip, coupling, confinement gain,
    densification stops) fits the network's plastic F-I loops with a residual far below the
    paper's single block (measured: 4.5 % vs 12.1 % of F_max; 3.6 % vs 12.2 % in session 8)."""
    from spongemem.models.fit_run import fit_run
    from spongemem.results.rundir import load_run

    run = load_run(plastic_dir[1])
    block, chain = (fit_run(run, m)[0] for m in ("block", "chain"))
    print("rms / F_max: block", round(block.rms_rel, 4), "chain", round(chain.rms_rel, 4))
    assert chain.rms_rel < 0.5 * block.rms_rel


@pytest.mark.slow
def test_quasi_static_erase_restores_the_pristine_response(tmp_path):
    """Claim 5 on the small network, moved quasi-statically as in the demo's erase check:
    indent, release (back onto the floor), re-compress and indent again at the old site. The
    network returns to the pristine one, the surface to the reference, the dent goes, and the
    fresh loading curve repeats the first one's fluctuations. The punch moves in jumps of
    l/16, as in the demo (session 12: node RMS 0.0011 l, surface RMS 0.0013 l, dent left 0 %,
    correlation 1.00 over 33 points; 0.97 over 65 at l/32). With the l/8 of sessions 8-11
    the correlation over 19 points was a knife edge (1.00 in session 8, 0.36 in session 9,
    0.85 in session 10, 0.97 or 0.98 in session 11 depending on whether the process had
    compiled the kernels or loaded them from the cache, a difference session 12 removed), and
    the test was a non-strict xfail. Moved at I_n = 0.05 instead, the same run failed:
    surface RMS 0.32 l, correlation 0.70 (session 8)."""
    from spongemem.analysis.claims import evaluate
    from spongemem.results.rundir import load_run

    qs = {"type": "solver", "mode": "quasistatic", "depth_increment": L / 16}
    rate = {"type": "solver", "mode": "rate"}
    cycle = [qs, {"type": "indent", "depth": 2 * L}, {"type": "withdraw"}, rate]
    cfg = parse_config({
        "name": "erase",
        "network": {"kind": "honeycomb", "nx": 6, "ny": 4, "l": L, "r": 8e-5, "segments": 4,
                    "perturbation": 0.05, "seed": 1},
        "contact": {"mu": 0.5}, "indenters": [{"shape": "flat", "width": 3 * L}],
        "solver": {"inertial_number": 0.05, "plate_increment": 8e-5, "max_iter": 10_000},
        "output": {"samples_per_rod": 8, "snapshots": False},
        "steps": [qs, {"type": "compress", "gamma": 0.6}, *cycle, {"type": "release"},
                  qs, {"type": "compress", "gamma": 0.6}, *cycle]})
    run_config(cfg, tmp_path / "erase")
    claim = next(c for c in evaluate(load_run(tmp_path / "erase")) if c.number == 5)
    print(claim.measured)
    assert claim.status == "holds", claim.measured
