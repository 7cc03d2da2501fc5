"""The paper's claims on a small network (the demo shows them on the default one).

Status (measured, see the issue notes): claim 1 holds. Claims 2 and 3 do NOT hold on this
6 x 4 network and are marked strict xfail, so that the suite records the defect and turns red
the day they start to hold (remove the marker then). Measured with seed 1: plastic I_d/I_c =
0.09 and -0.08 (the surface rods re-buckle upward under a 3 l punch); frictionless 0.35 for the
first cycle: a frictionless network this small keeps a dent by snapping into another buckled
configuration (geometric multistability), not by friction. On the 10 x 5 demo network claim 2
holds (0.18, 0.25, 0.23) and claim 3 still fails (mu = 0 gives 0.36 at I_c = 2 l).

A 6 x 4 honeycomb of thick struts (r/l = 0.16) under a flat punch 3 l wide, P2 cycles to
I_c = 2 l and 3 l (rate mode, inertial number 0.04, each move settled by FIRE):
1. elastic state (gamma = 0.1, mu = 0.5): I_d (surface) / I_c <= 0.03 for every cycle;
2. plastic state (gamma = 0.6, mu = 0.5): I_d (surface) / I_c >= 0.1 for every cycle;
3. friction is the cause: the same plastic P2 from the pristine network with mu = 0 gives
   I_d (surface) / I_c <= 0.03 and at most a quarter of the mu = 0.5 value.
"""
import pytest

from spongemem.protocol import parse_config, run_config

L = 5e-4


def _ratios(tmp_path, name, gamma, mu):
    cfg = parse_config({
        "name": name,
        "network": {"kind": "honeycomb", "nx": 6, "ny": 4, "l": L, "r": 8e-5, "segments": 4,
                    "perturbation": 0.05, "seed": 1},
        "contact": {"mu": mu},
        "indenters": [{"shape": "flat", "width": 3 * L}],
        "solver": {"inertial_number": 0.04},
        "output": {"samples_per_rod": 2, "snapshots": False},
        "steps": [{"type": "compress", "gamma": gamma}, {"type": "p2", "I_c": [2 * L, 3 * L]}]})
    s = run_config(cfg, tmp_path / name)
    out = [c["I_d_surface"] / c["I_c"] for c in s["cycles"]]
    print(name, [round(v, 3) for v in out])
    return out


@pytest.fixture(scope="module")
def plastic(tmp_path_factory):
    return _ratios(tmp_path_factory.mktemp("mem"), "plastic", 0.6, 0.5)


@pytest.mark.slow
def test_elastic_state_springs_back(tmp_path):
    assert all(v <= 0.03 for v in _ratios(tmp_path, "elastic", 0.1, 0.5))


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="6 x 4 network: plastic I_d/I_c = 0.09, -0.08 (< 0.1)")
def test_plastic_state_keeps_the_dent(plastic):
    assert all(v >= 0.1 for v in plastic)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="frictionless small networks keep dents by re-buckling "
                   "(mu = 0 gives I_d/I_c = 0.35)")
def test_friction_is_the_cause(tmp_path, plastic):
    frictionless = _ratios(tmp_path, "frictionless", 0.6, 0.0)
    for v0, v in zip(frictionless, plastic):
        assert v0 <= 0.03
        assert v0 <= 0.25 * v
