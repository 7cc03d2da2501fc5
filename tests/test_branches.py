"""A run's branches (the steps from one reset to the next) in parallel processes give the
sequential run directory, array for array."""
from pathlib import Path

import numpy as np
import pytest

from spongemem.errors import InputError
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


def test_branches_start_at_resets():
    """A branch starts at every reset; a reset inside a cycle (between an indent and its
    withdraw) is refused by the config, so no branch can start inside one."""
    ops = expand(_cfg(CYCLE + [{"type": "reset"}, {"type": "compress", "gamma": 0.2},
                               {"type": "reset"}, {"type": "reset"}]))
    kinds = [op.kind for op in ops]
    assert branch_spans(ops) == [(0, 3), (3, 5), (5, 6), (6, 7)]
    assert kinds[3] == kinds[5] == kinds[6] == "reset"
    assert len(branch_spans(expand(demo_config()))) == len(BRANCH_START) == 5
    with pytest.raises(InputError, match=r"steps\[5\]: reset while a cycle is open"):
        _cfg(CYCLE + [{"type": "reset"}, {"type": "indent", "depth": L}, {"type": "reset"},
                      {"type": "withdraw"}])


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
    _same_run(seq, par)
    assert len(read_group(seq / "results.h5", "erase")["rms"]) == 1
    assert len(list((seq / "snapshots").iterdir())) == 9


def _same_run(seq, par):
    """The run directories ``seq`` and ``par`` hold the same run (wall times aside)."""
    h5a, h5b = seq / "results.h5", par / "results.h5"
    for g in ("series", "cycles", "erase", "packing"):
        a, b = read_group(h5a, g), read_group(h5b, g)
        assert a.keys() == b.keys()
        for k in a:
            if a[k].dtype.kind == "O":
                assert list(a[k]) == list(b[k]), (g, k)
            else:
                assert np.array_equal(a[k], b[k], equal_nan=True), (g, k)
    at, bt = read_attrs(h5a), read_attrs(h5b)
    wall = lambda rows: [[r[0], r[1], *r[3:]] for r in rows]  # noqa: E731
    assert wall(at.pop("step_costs")) == wall(bt.pop("step_costs"))
    assert at == bt
    snaps = sorted(p.name for p in (seq / "snapshots").iterdir()) \
        if (seq / "snapshots").is_dir() else []
    assert snaps == (sorted(p.name for p in (par / "snapshots").iterdir()) if snaps else [])
    for name in snaps:
        assert (seq / "snapshots" / name).read_bytes() == (par / "snapshots" / name).read_bytes()
    assert not (par / "branches").exists()
    assert Path(par / "summary.json").read_text() == Path(seq / "summary.json").read_text()


def test_two_runs_in_one_pool_each_give_their_sequential_run(tmp_path):
    """The demo's way with its wide sample: a second run (another network) inside the first's
    directory, the branches of both in one pool of two workers in a mixed order; each run
    directory is its sequential run. `spongemem plot` then takes claim 7 from the inner run
    and gives it a section of the report."""
    from typer.testing import CliRunner

    from spongemem.cli import app
    from spongemem.demo import WIDE
    from spongemem.protocol.branches import run_many
    from spongemem.protocol.runner import make_runner

    two = CYCLE + [{"type": "reset"}] + CYCLE
    a = _cfg(two)
    d = a.model_dump(mode="json")
    d["network"]["nx"], d["output"]["snapshots"] = 8, False
    d["steps"] = [{**two[0], "gamma": 0.1}, *two[1:4], {**two[4], "gamma": 0.6}, *two[5:]]
    b = parse_config(d)
    for cfg, name in ((a, "a"), (b, "b")):
        make_runner(cfg, tmp_path / name).run()
    par = tmp_path / "par"
    run_many([(a, par), (b, par / WIDE)], workers=2, start=[(1, 1), (0, 0), (1, 0), (0, 1)])
    _same_run(tmp_path / "a", par)
    _same_run(tmp_path / "b", par / WIDE)
    assert not (par / "branches").exists() and not (par / WIDE / "branches").exists()
    res = CliRunner().invoke(app, ["plot", str(par)])
    assert res.exit_code == 0, res.output
    rep = (par / "report.md").read_text()
    row = next(r for r in rep.splitlines() if r.startswith("| 7 |"))
    D = read_group(par / WIDE / "results.h5", "cycles")["D"]
    assert f"on the 8 x 3 sample, {WIDE}/: D elastic {D[0] * 1e3:.3g}" in row
    assert f"## The wide sample ({WIDE}/, claim 7)" in rep and (par / WIDE / "report.md").is_file()
    # the top surface's bow after each compression says how the plates moved
    assert "gamma = 0.20 (rate): " in rep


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
    # two runs in one pool (one worker: in the order given): the second run's first branch
    # ran before the failing one and is kept too, each run directory readable
    from spongemem.protocol.branches import run_many
    two = tmp_path / "two"
    with pytest.raises(ValueError, match="on purpose"):
        run_many([(cfg, two), (cfg, two / "inner")], workers=1,
                 start=[(0, 0), (1, 0), (0, 1), (1, 1), (0, 2), (1, 2)])
    for d in (two, two / "inner"):
        assert list(read_group(d / "results.h5", "cycles")["index"]) == [0]
