"""The publication figures draw what the analysis measures: one curve per experiment, the
fit claim 6 makes, no line between records of different compressions."""
import numpy as np
import pytest

from spongemem.analysis.claims import _dissipation, _Run
from spongemem.plots.figures import _contiguous, _groups, dissipation


def _run():
    """Five plastic cycles: P1 to 1 and 3 mm (into the erased sample), a P2 sequence to 2,
    2.5, 3 mm after a compression, and the same P2 quasi-statically."""
    mm = 1e-3
    Ic = np.array([1, 3, 2, 2.5, 3, 2]) * mm
    dE = 1e-6 * np.array([1.0, 3 ** 2.2, 2 ** 2.2, 1.0, 1.5, 0.5])
    proto = ["P1", "P1", "P2", "P2", "P2", "P2"]
    motion = ["rate"] * 5 + ["quasistatic"]
    first = np.array([5, 15, 25, 35, 45, 55])
    phase = np.zeros(70, int)
    from spongemem.results.rundir import PHASES
    for f in first[:3].tolist() + [52]:
        phase[f - 3] = PHASES.index("compress")
    cyc = {"index": list(range(6)), "gamma": [0.6] * 6, "mu": [0.5] * 6, "I_c": Ic,
           "dissipated_energy": dE, "protocol": proto, "motion": motion,
           "first_record": first}
    return {"cycles": cyc, "series": {"phase": phase}, "summary": {}, "attrs": {}}


def test_groups_keep_protocols_and_motions_apart():
    g = _groups(_run())
    assert list(g.values()) == [[0, 1], [2, 3, 4], [5]]
    assert [k.split()[-1] for k in g] == ["P1", "P2", "quasistatic"]


def test_contiguous_runs():
    m = np.array([0, 1, 1, 0, 0, 1, 0, 1, 1, 1], bool)
    assert _contiguous(m) == [(1, 3), (5, 6), (7, 10)]
    assert _contiguous(np.zeros(3, bool)) == []


def test_dissipation_figure_draws_the_claim_6_fit():
    """The fig. 2d panel's line is claim 6's power law (P1 loops and the first P2 cycle,
    alpha = 2.2 here), not a fit through every cycle of the state (which the later P2 cycles
    and the quasi-static one would pull down)."""
    run = _run()
    claim = _dissipation(_Run(run))
    assert "alpha = 2.20" in claim.measured
    fig = dissipation(run)
    labels = [ln.get_label() for ln in fig.axes[0].get_lines()]
    assert any("claim 6 (P1 loops)" in t and "2.20" in t for t in labels), labels
    line = next(ln for ln in fig.axes[0].get_lines() if "claim 6" in ln.get_label())
    x, y = line.get_data()       # mm^2, nJ
    assert y[-1] / y[0] == pytest.approx((x[-1] / x[0]) ** 1.1, rel=1e-9)
