"""A run's branches (the steps from one reset to the next) in parallel processes give the
sequential run directory, array for array."""
from pathlib import Path

import numpy as np
import pytest

from spongemem.demo import BRANCH_START, demo_config
from spongemem.protocol import Runner, parse_config
from spongemem.protocol.branches import branch_spans, run_branches
from spongemem.protocol.steps import expand
from spongemem.results.h5 import read_attrs, read_group

L = 5e-4
CYCLE = [{"type": "compress", "gamma": 0.2}, {"type": "indent", "depth": L}, {"type": "withdraw"}]


def _cfg(steps):
    return parse_config({
        "network": {"nx": 5, "ny": 3, "seed": 2},
        "output": {"samples_per_rod": 2, "snapshots": True},
        "indenters": [{"name": "a", "shape": "flat", "width": 2 * L}],
        "solver": {"inertial_number": 0.1}, "steps": steps})


def test_branches_start_at_resets_outside_cycles():
    ops = expand(_cfg(CYCLE + [{"type": "reset"}, {"type": "indent", "depth": L},
                               {"type": "reset"}, {"type": "withdraw"}, {"type": "reset"}]))
    kinds = [op.kind for op in ops]
    assert branch_spans(ops) == [(0, 3), (3, 7), (7, 8)] and kinds[3] == kinds[7] == "reset"
    assert len(branch_spans(expand(demo_config()))) == len(BRANCH_START) == 5


def test_parallel_branches_give_the_sequential_run(tmp_path):
    """Three branches: the second starts after quasi-static solver settings, the third after
    rod-rod friction is switched off; both must carry over, as must the cycle numbers."""
    cfg = _cfg(CYCLE + [{"type": "solver", "mode": "quasistatic", "depth_increment": L / 4},
                        {"type": "reset"}] + CYCLE
               + [{"type": "release"}, {"type": "compress", "gamma": 0.2},
                  {"type": "solver", "mode": "rate"},
                  {"type": "friction", "mu": 0.0, "bodies": False}, {"type": "reset"},
                  {"type": "compress", "gamma": 0.3}, {"type": "p2", "I_c": [L, 1.5 * L]}])
    seq, par = tmp_path / "seq", tmp_path / "par"
    s1 = Runner(cfg, seq).run()
    s2 = run_branches(cfg, par, workers=2)
    assert s1 == s2 and [c["index"] for c in s1["cycles"]] == [0, 1, 2, 3]
    assert [c["mu"] for c in s1["cycles"]] == [0.5, 0.5, 0.0, 0.0]
    h5a, h5b = seq / "results.h5", par / "results.h5"
    for g in ("series", "cycles", "erase", "packing"):
        a, b = read_group(h5a, g), read_group(h5b, g)
        assert a.keys() == b.keys()
        for k in a:
            if a[k].dtype.kind == "O":
                assert list(a[k]) == list(b[k]), (g, k)
            else:
                assert np.array_equal(a[k], b[k], equal_nan=True), (g, k)
    assert len(read_group(h5a, "erase")["rms"]) == 1
    at, bt = read_attrs(h5a), read_attrs(h5b)
    wall = lambda rows: [[r[0], r[1], *r[3:]] for r in rows]  # noqa: E731
    assert wall(at.pop("step_costs")) == wall(bt.pop("step_costs"))
    assert at == bt
    snaps = sorted(p.name for p in (seq / "snapshots").iterdir())
    assert snaps == sorted(p.name for p in (par / "snapshots").iterdir()) and len(snaps) == 9
    for name in snaps:
        assert (seq / "snapshots" / name).read_bytes() == (par / "snapshots" / name).read_bytes()
    assert not (par / "branches").exists()
    assert Path(par / "summary.json").read_text() == Path(seq / "summary.json").read_text()


def test_a_failing_branch_raises_in_the_parent_and_the_others_are_kept(tmp_path, monkeypatch):
    """A branch that raises in its worker: the parent raises that exception and keeps the
    branches before it in the run directory. (The workers import a ``sitecustomize`` that
    makes every branch after the first fail.)"""
    site = tmp_path / "site"
    site.mkdir()
    (site / "sitecustomize.py").write_text(
        "from spongemem.protocol import runner\n"
        "run = runner.Runner.run\n"
        "def failing(self):\n"
        "    if self.span[0] > 0:\n"
        "        raise ValueError('branch failed on purpose')\n"
        "    return run(self)\n"
        "runner.Runner.run = failing\n")
    monkeypatch.setenv("PYTHONPATH", f"{site}:{Path(__file__).parents[1] / 'src'}")
    cfg = _cfg(CYCLE + [{"type": "reset"}] + CYCLE + [{"type": "reset"}] + CYCLE)
    with pytest.raises(ValueError, match="on purpose"):
        run_branches(cfg, tmp_path / "run", workers=2)
    cyc = read_group(tmp_path / "run" / "results.h5", "cycles")
    assert list(cyc["index"]) == [0]            # the first branch's cycle, merged
