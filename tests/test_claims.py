"""The claims checker (analysis.claims) on reduced-model runs whose answers are known."""
import pytest

from spongemem.analysis.claims import compression_slopes, evaluate
from spongemem.protocol import parse_config, run_config
from spongemem.results.rundir import load_run

P2 = {"type": "p2", "I_c": [0.5e-3, 1e-3, 1.5e-3]}


def _claims(tmp_path, kind, params):
    cfg = parse_config({"model": {"kind": kind, "params": params, "step": 2e-5},
                        "steps": [{"type": "compress", "gamma": 0.05}, P2, {"type": "release"},
                                  {"type": "compress", "gamma": 0.6}, P2,
                                  {"type": "friction", "mu": 0.0}, {"type": "release"},
                                  {"type": "compress", "gamma": 0.6}, P2]})
    run_config(cfg, tmp_path / kind)
    return {c.number: c for c in evaluate(load_run(tmp_path / kind))}


def test_chain_run_meets_the_memory_claims(tmp_path):
    """The block chain with an elastic ground spring: no friction below gamma_c or with mu = 0
    (no dent), a dent that scales with I_c above it, exact return-point memory."""
    c = _claims(tmp_path, "chain", {"k": 5.0, "k_c": 60.0, "mu": 0.5, "f_plate": 0.0,
                                    "beta": 1.0, "k_e": 2.0})
    assert [c[n].status for n in (1, 2, 3, 9)] == ["holds"] * 4
    assert c[5].status == c[7].status == c[8].status == "n/a"     # no erase, profile, plates


def test_single_block_fails_the_growing_memory_claims(tmp_path):
    """The paper's block saturates: x_d = mu f / k for every I_c, so I_d/I_c falls below 0.1
    and the loop area grows only linearly (alpha = 1)."""
    c = _claims(tmp_path, "block", {"k": 80.0, "mu": 0.5, "f_plate": 0.01})
    assert c[1].status == c[3].status == "holds"
    assert c[2].status == "fails" and c[6].status == "fails"
    assert "alpha = 1.00" in c[6].measured


def test_compression_slopes_of_a_three_line_curve():
    import numpy as np
    g = np.linspace(0, 0.8, 161)
    s = np.where(g < 0.1, 1e5 * g, 1e4 + 1e4 * (g - 0.1))
    s = np.where(g > 0.5, s + 2e5 * (g - 0.5), s)
    E0, E1, E2 = compression_slopes(g, s, 0.1, 0.5)
    assert E0 == pytest.approx(1e5, rel=1e-9)
    assert E1 == pytest.approx(1e4, rel=1e-9)
    assert E2 == pytest.approx(2.1e5, rel=1e-9)


def test_localisation_needs_a_significant_difference():
    """Claim 7 counts only a plastic D below the elastic one by more than the combined
    standard error: a fit that leaves D unconstrained (a non-exponential profile) is no
    evidence of localisation, nor a plastic D under the profile's bins (0.125 mm here) as
    shorter than a bin; and it needs 5 D of free surface beside the indenter."""
    import numpy as np
    from spongemem.analysis.claims import _localisation, _Run

    def run(D_plastic, D_err_plastic, D_elastic=3e-4, x=1e-2):
        cyc = {"index": [0, 1], "gamma": [0.1, 0.6], "mu": [0.5, 0.5],
               "D": [D_elastic, D_plastic], "D_err": [2e-5, D_err_plastic], "x": [x, x],
               "half_width": [1e-3, 1e-3], "protocol": ["P2", "P2"]}
        return _Run({"cycles": cyc, "series": {}, "x": (np.arange(160) + 0.5) * 1.25e-4,
                     "summary": {"config": {"network": {"l": 5e-4}}}})

    assert _localisation(run(1.5e-4, 3e-5)).status == "holds"
    assert _localisation(run(1.5e-4, 3e-2)).status == "fails"
    # 0.02 mm, within a bin: against 0.3 mm it holds, against 0.14 mm it cannot
    c = _localisation(run(2e-5, 1e-5))
    assert c.status == "holds" and "plastic 0.02 +- 0.01 mm (under the profile's" in c.measured
    assert _localisation(run(2e-5, 1e-5, D_elastic=1.4e-4)).status == "fails"
    # the indenter's edge 0.5 mm from the left plate (at 6 mm at gamma = 0.6): under 5 D
    c = _localisation(run(1.5e-4, 3e-5, x=7.5e-3))
    assert c.status == "fails" and "too narrow" in c.measured


def test_return_point_memory_against_the_pristine_envelope():
    """Claim 9 on analytic P2 curves: exact return-point memory holds; a reload that hardens
    (meets I_c^(n-1) 30 % above the envelope) or one that climbs above the envelope before
    I_c^(n-1) fails. The envelope is the pristine curve continued by the virgin parts, so a
    third cycle is compared with cycle 2's virgin part, not with cycle 2's reload."""
    import numpy as np
    from spongemem.analysis.claims import return_point_memory

    I = np.linspace(0.0, 3e-3, 121)
    virgin = 5.0 * I ** 1.5

    def cycles(reload):
        out, prev = [], 0.0
        for Ic in (1e-3, 2e-3, 3e-3):
            m = I <= Ic + 1e-15
            f = virgin[m].copy()
            if prev:
                r = I[m] <= prev + 1e-15
                f[r] = reload(I[m][r], prev)
            out.append((Ic, I[m], f))
            prev = Ic
        return out

    def rpm(d, Ip):
        return 5.0 * Ip ** 1.5 * np.clip((d - 0.3 * Ip) / (0.7 * Ip), 0, None) ** 2

    err, below, n = return_point_memory(cycles(rpm))
    assert (err, below, n) == (pytest.approx(0.0, abs=1e-9), True, 2)
    err, below, _ = return_point_memory(cycles(lambda d, Ip: 1.3 * rpm(d, Ip)))
    assert err == pytest.approx(0.3, rel=1e-6) and not below
    err, below, _ = return_point_memory(cycles(lambda d, Ip: 5.0 * Ip ** 1.5 * (d > 0.1 * Ip)))
    assert err == pytest.approx(0.0, abs=1e-9) and not below


def test_power_law_exponent_error_is_the_slope_scatter():
    """The standard error of alpha (claim 6) is the scatter of the fitted exponent over noisy
    realizations: E[se^2] = var(alpha) for Gaussian log-noise (8 points, 4000 draws); dividing
    by n instead of n - 2 would be 13 % low."""
    import numpy as np
    from spongemem.analysis.claims import power_law_exponent

    rng = np.random.default_rng(7)
    x = np.linspace(1e-3, 3e-3, 8)
    fits = np.array([power_law_exponent(x, 2e-3 * x ** 2 * np.exp(0.1 * rng.standard_normal(8)))
                     for _ in range(4000)])
    assert np.mean(fits[:, 0]) == pytest.approx(2.0, abs=0.02)
    assert np.sqrt(np.mean(fits[:, 1] ** 2)) == pytest.approx(np.std(fits[:, 0]), rel=0.05)


def test_dissipation_is_fitted_on_loops_into_the_erased_sample():
    """Claim 6 follows the paper's fig. 2d: loops of indentations into the erased,
    re-compressed sample, i.e. P1 cycles and the first cycle of a P2 sequence. The later P2
    cycles (whose loops start from the previous dent) are left out; with fewer than three
    such depths all plastic P2 cycles stand in."""
    import numpy as np
    from spongemem.analysis.claims import _dissipation, _Run
    from spongemem.results.rundir import PHASES

    mm = 1e-3
    # P1 to 1 and 3 mm, then a compression and P2 to 2, 2.5, 3 mm; a cycle takes 10 records
    Ic = np.array([1, 3, 2, 2.5, 3]) * mm
    fresh_loop = 1e-6 * (Ic / mm) ** 2
    dE = np.where([1, 1, 1, 0, 0], fresh_loop, 1e-6 * Ic / mm)

    def claim(compressed_before, motion=None):
        first = 10 * np.arange(1, 6) + 5
        phase = np.full(60, PHASES.index("load"))
        for c in compressed_before:
            phase[first[c] - 3] = PHASES.index("compress")
        cyc = {"index": list(range(5)), "gamma": [0.6] * 5, "mu": [0.5] * 5, "I_c": Ic,
               "dissipated_energy": dE, "protocol": ["P1", "P1", "P2", "P2", "P2"],
               "first_record": first}
        if motion is not None:
            cyc["motion"] = motion
        return _dissipation(_Run({"cycles": cyc, "series": {"phase": phase}, "summary": {}}))

    c = claim([0, 1, 2])
    assert c.status == "holds" and "alpha = 2.00" in c.measured
    assert "P1 loops, 3 cycles" in c.measured
    c = claim([0, 1])        # no compression before the P2: two fresh depths, P2 stands in
    assert "P2, 3 cycles" in c.measured and c.status == "fails"
    # a quasi-static P2 is not fitted with rate P1 loops: two fresh depths of one motion
    c = claim([0, 1, 2], ["rate", "rate"] + ["quasistatic"] * 3)
    assert "P2, 3 cycles" in c.measured


def test_console_summary_fits_80_columns_and_lists_the_claims(tmp_path):
    """``spongemem run`` prints a cycle table that fits an 80-column terminal without
    truncating a value, and a line of which claims hold (here the block chain's 1, 2, 9;
    this run has no frictionless cycles for claim 3)."""
    import os
    import subprocess
    import sys

    p2 = '[[steps]]\ntype = "p2"\nI_c = [0.5e-3, 1e-3, 1.5e-3]\n'
    p = tmp_path / "chain.toml"
    p.write_text('[model]\nkind = "chain"\nstep = 2e-5\n'
                 '[model.params]\nk = 5.0\nk_c = 60.0\nmu = 0.5\nf_plate = 0.0\nbeta = 1.0\n'
                 'k_e = 2.0\n[[steps]]\ntype = "compress"\ngamma = 0.05\n' + p2
                 + '[[steps]]\ntype = "release"\n[[steps]]\ntype = "compress"\ngamma = 0.6\n'
                 + p2)
    r = subprocess.run([sys.executable, "-m", "spongemem.cli", "run", str(p), "--out",
                        str(tmp_path / "out")], capture_output=True, text=True,
                       env={**os.environ, "COLUMNS": "80"})
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert max(len(s) for s in lines) <= 80 and "…" not in r.stdout
    claims = next(s for s in lines if s.startswith("paper's claims:"))
    assert claims.startswith("paper's claims: holds 1, 2, 9")


def test_friction_claim_needs_a_frictional_dent_and_a_frictionless_spring_back():
    """Claim 3 compares dents at the same I_c: the frictionless one must be small in size
    (a surface left above the reference, I_d < 0, has not sprung back either) and at most a
    quarter of the frictional one, which must be a dent (I_d > 0): a frictional run that
    kept none gives no evidence that friction keeps it."""
    import numpy as np
    from spongemem.analysis.claims import _elastic, _frictionless, _Run

    def run(ratio_mu, ratio_0, gamma=0.6, quasistatic=None):
        cyc = {"index": [0, 1], "gamma": [gamma, gamma], "mu": [0.5, 0.0], "I_c": [1e-3, 1e-3],
               "I_d_surface": [1e-3 * ratio_mu, 1e-3 * ratio_0], "protocol": ["P2", "P2"]}
        if quasistatic is not None:      # a frictional quasi-static cycle beside them
            cyc = {k: v + [v[0]] for k, v in cyc.items()}
            cyc["I_d_surface"][2] = 1e-3 * quasistatic
            cyc["motion"] = ["rate", "rate", "quasistatic"]
        return _Run({"cycles": cyc, "series": {}, "summary": {"config": {"network": {"l": 5e-4}}}})

    assert _frictionless(run(0.3, 0.01)).status == "holds"
    assert _frictionless(run(0.3, 0.1)).status == "fails"         # more than a quarter
    assert _frictionless(run(0.3, -0.05)).status == "fails"       # ended above the reference
    assert _frictionless(run(-0.04, -0.19)).status == "fails"     # no frictional dent
    # the frictionless rate control is compared with the frictional rate cycle only: with
    # the quasi-static one (-0.2) in the mean, 0.02 would be more than a quarter of 0.05
    assert _frictionless(run(0.3, 0.02, quasistatic=-0.2)).status == "holds"
    assert _elastic(run(0.001, 0.0, gamma=0.1)).status == "holds"
    assert _elastic(run(-0.05, 0.0, gamma=0.1)).status == "fails"


def test_erase_correlation_leaves_out_records_out_of_equilibrium():
    """Claim 5 compares two quasi-static loadings point by point: a record whose relaxation
    stopped short of its tolerance is off the quasi-static curve by up to its residual, and
    one such record at the deepest point (the demo's erase check: 0.5 mN on 3.9 mN) can turn
    the correlation of the fluctuations negative. Records with residual > 1 (in tolerances)
    are left out and counted; without the residual column (older files) all records count."""
    import numpy as np
    from spongemem.analysis.claims import _loading_correlation, _Run
    from spongemem.results.rundir import PHASES

    n = 33
    d = np.linspace(0.0, 1e-3, n)
    wiggle = 2e-5 * np.sin(37 * d / 1e-3) * (1 + d / 1e-3)
    f0 = 3.0 * d + wiggle
    f1 = f0.copy()
    f1[-2] += 0.5e-3                        # a capped relaxation near the deepest point
    res = np.full(2 * n, 0.8)
    res[2 * n - 2] = 3e4
    ser = {"depth": np.concatenate([d, d])[:, None],
           "indenter_force": np.stack([np.zeros(2 * n), np.concatenate([f0, f1])], 1)[:, None],
           "phase": np.full(2 * n, PHASES.index("load")), "residual": res}
    cyc = {"index": [0, 1], "first_record": [0, n], "last_record": [n - 1, 2 * n - 1],
           "indenter": ["a", "a"]}
    run = {"cycles": cyc, "series": ser, "summary": {"config": {"indenters": [{"name": "a"}]}}}
    corr, pts, out = _loading_correlation(_Run(run), 0, 1)
    assert out == 1 and pts >= 30 and corr > 0.95
    del ser["residual"]
    corr_all, _, out_all = _loading_correlation(_Run(run), 0, 1)
    assert out_all == 0 and corr_all < 0.9


def test_return_point_claim_is_decided_by_the_quasi_static_sequence(monkeypatch):
    """Claim 9: P2 sequences are split by the punch's motion; where a run has a quasi-static
    one (the paper's slow indentation) it decides, and the rate one is reported beside it;
    a run without the motion column (older files) is judged on all its sequences."""
    import numpy as np
    from spongemem.analysis.claims import _return_point, _Run

    I = np.linspace(0.0, 3e-3, 121)
    virgin = 5.0 * I ** 1.5
    Ics = (1e-3, 2e-3, 3e-3)

    def reload(d, Ip, scale):
        return scale * 5.0 * Ip ** 1.5 * np.clip((d - 0.3 * Ip) / (0.7 * Ip), 0, None) ** 2

    def branches(scale):
        out, prev = [], 0.0
        for Ic in Ics:
            m = I <= Ic + 1e-15
            f = virgin[m].copy()
            if prev:
                r = I[m] <= prev + 1e-15
                f[r] = reload(I[m][r], prev, scale)
            out.append((I[m], f))
            prev = Ic
        return out

    curves = branches(1.3) + branches(1.0)       # the rate sequence hardens, the other not

    def claim(motion):
        cyc = {"index": list(range(6)), "gamma": [0.6] * 6, "mu": [0.5] * 6,
               "I_c": list(Ics) * 2, "protocol": ["P2"] * 6, "first_record": np.arange(6)}
        if motion is not None:
            cyc["motion"] = motion
        run = _Run({"cycles": cyc, "series": {"phase": np.zeros(0)}, "summary": {}})
        monkeypatch.setattr(_Run, "branch", lambda self, c, phase: curves[c])
        return _return_point(run)

    c = claim(["rate"] * 3 + ["quasistatic"] * 3)
    assert c.status == "holds" and c.measured.startswith("quasi-static: joins")
    assert "rate: joins the pristine envelope at I_c^(n-1) within 30 %" in c.measured
    assert claim(["quasistatic"] * 3 + ["rate"] * 3).status == "fails"   # the hardening one
    assert claim(None).status == "fails"          # both sequences, judged together


def test_claim_2_covers_every_plastic_cycle_up_to_three_rod_lengths():
    """Claim 2 is "every cycle with I_c up to 3 l" in the plastic state: a P1 cycle that keeps
    no dent fails it as a P2 cycle would, the same cycle deeper than 3 l does not count, and
    the measured text names the weakest cycle. Claim 3 pairs a mu = 0 cycle with the
    frictional cycles of its own protocol, depth and motion."""
    import numpy as np
    from spongemem.analysis.claims import _frictionless, _plastic, _Run

    l = 5e-4

    def run(Ic_p1, ratio_p1=0.05):
        Ic = np.array([2 * l, 3 * l, Ic_p1, 2 * l])
        ratio = np.array([0.3, 0.3, ratio_p1, 0.01])
        cyc = {"index": list(range(4)), "gamma": [0.6] * 4, "mu": [0.5, 0.5, 0.5, 0.0],
               "I_c": Ic, "I_d_surface": ratio * Ic, "protocol": ["P2", "P2", "P1", "P2"],
               "motion": ["rate"] * 4}
        return _Run({"cycles": cyc, "series": {}, "summary": {"config": {"network": {"l": l}}}})

    c = _plastic(run(1 * l))
    assert c.status == "fails" and "lowest 0.05 (P1, 0.5 mm, rate)" in c.measured
    assert _plastic(run(4 * l)).status == "holds"          # deeper than 3 l: not covered
    assert _plastic(run(1 * l, ratio_p1=0.12)).status == "holds"
    # the mu = 0 P2 cycle at 2 l is compared with the P2 cycle at 2 l (0.3), not with a P1
    # cycle of the same depth keeping 0.05 (against which 0.01 is more than a quarter)
    c3 = _frictionless(run(2 * l))
    assert c3.status == "holds" and "(mu > 0: 0.3)" in c3.measured


def test_report_table_gives_an_unresolved_decay_length_as_a_bound():
    """A D shorter than one profile bin (a fit collapsed onto the punch's edge) is printed as
    "< bin" in the report's table of cycles, not as a length."""
    import numpy as np
    from spongemem.results.report import HEADER, cycle_table

    cyc = {"index": [0, 1], "protocol": ["P2"] * 2, "indenter": ["a"] * 2, "gamma": [0.6] * 2,
           "mu": [0.5] * 2, "I_c": [1e-3] * 2, "I_d_force": [1e-4] * 2,
           "I_d_surface": [1e-4] * 2, "dissipated_energy": [1e-6] * 2, "D": [7e-6, 3e-4],
           "F_max": [1e-3] * 2, "F_min": [0.0] * 2}
    rows = cycle_table({"cycles": cyc, "x": np.arange(0, 1e-2, 1e-4)})
    k = HEADER.index("D (mm)")
    assert [r[k] for r in rows] == ["< 0.100", "0.300"]


def test_claim_6_gives_the_exponents_of_the_friction_and_viscous_parts():
    """With recorded energies, claim 6's measured text adds the power laws of the loops'
    friction and viscous dissipation over the same cycles (which part sets alpha)."""
    import numpy as np
    from spongemem.analysis.claims import _dissipation, _Run
    from spongemem.results.rundir import ENERGIES, PHASES

    mm = 1e-3
    Ic = np.array([1.0, 2.0, 3.0]) * mm
    fric, visc = 1e-6 * (Ic / mm) ** 2.5, 1e-7 * (Ic / mm) ** 1.5
    first, last = np.array([2, 12, 22]), np.array([9, 19, 29])
    E = np.zeros((30, len(ENERGIES)))
    for c in range(3):        # the dissipation grows over each cycle's records
        E[last[c]:, ENERGIES.index("dissipated_friction")] += fric[c]
        E[last[c]:, ENERGIES.index("dissipated_viscous")] += visc[c]
    phase = np.full(30, PHASES.index("load"))
    phase[first - 1] = PHASES.index("compress")
    cyc = {"index": [0, 1, 2], "gamma": [0.6] * 3, "mu": [0.5] * 3, "I_c": Ic,
           "dissipated_energy": fric + visc, "protocol": ["P1"] * 3, "motion": ["rate"] * 3,
           "first_record": first, "last_record": last}
    c = _dissipation(_Run({"cycles": cyc, "series": {"phase": phase, "energy": E},
                           "summary": {}}))
    assert "P1 loops, 3 cycles" in c.measured
    assert "friction part 2.50, viscous part 1.50" in c.measured
