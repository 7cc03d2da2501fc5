"""Run directories: the summary has exactly the conventions' keys, files carry SI units and
the config, and an interrupted run (SIGINT or SIGKILL) keeps every finished cycle readable."""
import json
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from spongemem.results.rundir import CYCLE_KEYS, RunWriter, load_run

TINY = """
name = "tiny"
[network]
nx = 4
ny = 3
[[indenters]]
diameter = 1e-3
[output]
samples_per_rod = 2
snapshots = false
[solver]
inertial_number = 0.1
[[steps]]
type = "compress"
gamma = 0.3
[[steps]]
type = "p2"
I_c = { start = 2.5e-4, stop = 5e-3, step = 2.5e-4 }
"""


def _two_records(path, name, gamma=(0.1, 0.1)):
    """A run directory of two series records (no cycles) under config name ``name``."""
    w = RunWriter(path, {"name": name}, ["a"], np.linspace(0, 1e-3, 5))
    row = {"time": 0.0, "gamma": 0.1, "step": 0, "cycle": -1, "phase": 0,
           "plate_force": np.ones((2, 2)), "sigma_plate": 1.0,
           "indenter_position": np.zeros((1, 2)), "depth": np.array([np.nan]),
           "indenter_force": np.zeros((1, 2)), "energy": np.zeros(9), "contacts": np.zeros(3),
           "max_overlap": 0.0, "residual": 0.5, "profile": np.zeros(5)}
    for t, g in enumerate(gamma):
        w.record({**row, "time": float(t), "gamma": g})
    w.close()


def test_writer_round_trip(tmp_path):
    _two_records(tmp_path, "x")
    run = load_run(tmp_path)
    assert set(run["summary"]) == {"version", "config", "cycles", "compression"}
    assert run["series"]["time"].tolist() == [0.0, 1.0]
    with h5py.File(tmp_path / "results.h5") as f:
        assert f["series/sigma_plate"].attrs["units"] == "Pa"
        assert f["series/profile"].dims[1][0].name.endswith("x")
        assert json.loads(f.attrs["config"]) == {"name": "x"}


def _cycles(summary_json):
    try:
        return len(json.loads(summary_json.read_text())["cycles"])
    except (OSError, ValueError):
        return 0


def _start(tmp_path, text=TINY, args=(), watch=("summary.json",)):
    """Start ``spongemem run`` on ``text`` and return once each summary in ``watch`` (paths
    in the run directory) has two finished cycles."""
    cfg = tmp_path / "tiny.toml"
    cfg.write_text(text)
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "spongemem.cli", "run", str(cfg), "--out",
                             str(out), *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True)
    t0 = time.time()
    while time.time() - t0 < 240:
        if all(_cycles(out / w) >= 2 for w in watch):
            break
        if proc.poll() is not None:
            pytest.fail(f"run ended early: {proc.stderr.read()}")
        time.sleep(0.2)
    else:
        proc.kill()
        pytest.fail("no cycle finished in 240 s")
    return proc, out


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL])
def test_interrupted_run_keeps_finished_cycles(tmp_path, sig):
    proc, out = _start(tmp_path)
    proc.send_signal(sig)
    proc.wait(60)
    if sig == signal.SIGINT:
        assert proc.returncode == 130
        assert "kept" in proc.stderr.read()
    s = json.loads((out / "summary.json").read_text())
    assert len(s["cycles"]) >= 2
    assert set(s["cycles"][0]) == set(CYCLE_KEYS)
    run = load_run(out)
    n = len(run["cycles"]["index"])
    assert n >= len(s["cycles"]) - 1 and n >= 1
    assert len(run["series"]["time"]) > 3
    assert np.all(np.diff(run["series"]["time"]) >= 0)


def test_interrupted_branches_keep_what_each_finished(tmp_path):
    """Two branches in two processes, Ctrl-C while both run: the run directory gets the
    finished cycles of both, in order, with the second's cycle numbers (from 20) and record
    numbers shifted past the first's, and the branch folders are gone."""
    tail = TINY[TINY.index("[[steps]]"):]
    proc, out = _start(tmp_path, TINY + '[[steps]]\ntype = "reset"\n' + tail,
                       ("--workers", "2"), ("branches/0/summary.json", "branches/1/summary.json"))
    proc.send_signal(signal.SIGINT)
    proc.wait(60)
    assert proc.returncode == 130 and "kept" in proc.stderr.read()
    idx = [c["index"] for c in json.loads((out / "summary.json").read_text())["cycles"]]
    first = [i for i in idx if i < 20]
    assert len(first) >= 2 and first == list(range(len(first))) and idx[len(first)] == 20
    assert len(idx) - len(first) >= 2
    run = load_run(out)
    rec = np.asarray(run["cycles"]["first_record"])
    assert np.all(np.diff(rec) > 0) and rec[-1] < len(run["series"]["time"])
    assert list(run["series"]["cycle"][rec]) == idx
    assert not (out / "branches").exists()


def test_deferred_rows_keep_their_order_and_reach_the_file(tmp_path):
    """Series rows wait in memory only until the next plain write, flush or close, and never
    more than DEFER_ROWS of them; the file then holds every row in order."""
    from spongemem.results import h5
    cols = {"a": h5.Column((), ("record",), "m", "a value"),
            "tag": h5.Column((), ("record",), "", "a label", "str")}
    f = h5.SeriesFile(tmp_path / "s.h5", {"s": cols}, {}, {})
    for k in range(3):
        f.append("s", {"a": float(k), "tag": f"t{k}"}, defer=True)
    assert f.n["s"] == 3 and f.f["s"]["a"].shape == (0,)
    f.append("s", {"a": 3.0, "tag": "t3"})          # a plain write goes after them
    assert list(f.f["s"]["a"][()]) == [0.0, 1.0, 2.0, 3.0]
    for k in range(4, 4 + h5.DEFER_ROWS):
        f.append("s", {"a": float(k), "tag": f"t{k}"}, defer=True)
    assert f.f["s"]["a"].shape == (4 + h5.DEFER_ROWS,)   # the buffer never outgrows its cap
    f.append("s", {"a": -1.0, "tag": "last"}, defer=True)
    f.close()
    got = h5.read_group(tmp_path / "s.h5", "s")
    assert list(got["a"]) == [*range(4 + h5.DEFER_ROWS), -1.0]
    assert got["tag"][0] == "t0" and got["tag"][-1] == "last"


def test_report_gives_the_largest_overlap_and_where():
    """The report's solver section names the run's largest rod-rod overlap (fraction of r),
    its gamma and phase, and how many records exceed 5 % of r."""
    from spongemem.results.report import _overlap_lines
    run = {"series": {"max_overlap": np.array([0.01, 0.2, 0.03, 0.06]),
                      "gamma": np.array([0.1, 0.6, 0.6, 0.6]), "phase": np.array([3, 1, 2, 2])},
           "attrs": {"phases": ["idle", "load", "unload", "compress"]}}
    (line,) = _overlap_lines(run)
    assert "20.0 % of r (gamma = 0.60, load)" in line and "2 of 4 records" in line
    assert _overlap_lines({"series": {}, "attrs": {}}) == []


@pytest.mark.parametrize("name", ["demo", "tiny"])
def test_a_redrawn_demo_report_keeps_its_notes_and_study_tables(tmp_path, name):
    """A demo's report closes with its short summary and links notes.md beside it, which
    holds the notes and the studies' tables; another run's report has neither."""
    from typer.testing import CliRunner

    from spongemem.cli import app

    _two_records(tmp_path, name, (0.1, 0.2))
    demo = name == "demo"
    if not demo:      # a user's own notes.md in a run directory is not the report's to drop
        (tmp_path / "notes.md").write_text("my notes\n")
    r = CliRunner().invoke(app, ["plot", str(tmp_path)])
    assert r.exit_code == 0, r.output
    report = (tmp_path / "report.md").read_text()
    assert ("## What the demo is, and where it differs from the paper" in report) == demo
    assert ("[notes.md](notes.md)" in report) == demo
    assert "### Why this geometry" not in report
    notes = tmp_path / "notes.md"
    assert notes.is_file()
    if not demo:
        assert notes.read_text() == "my notes\n"
    if demo:
        text = notes.read_text()
        assert "### Why this geometry" in text
        assert "(`python -m spongemem.studies.dissipation_scale`)" in text
    assert (tmp_path / "plots" / "study_localisation.png").is_file() == demo


def test_a_run_into_a_directory_drops_the_wide_run_an_earlier_demo_left(tmp_path):
    """`spongemem plot` takes claim 7 from DIR/wide when it holds a run (the demo's wide
    sample), so a run written into DIR without one must not keep an earlier demo's."""
    from typer.testing import CliRunner

    from spongemem.cli import app

    old = tmp_path / "out" / "wide"
    old.mkdir(parents=True)
    (old / "results.h5").write_bytes(b"")
    cfg = tmp_path / "c.toml"
    cfg.write_text('[model]\nkind = "block"\nstep = 2e-5\n[model.params]\nk = 80.0\n'
                   'mu = 0.5\nf_plate = 0.01\n\n[[steps]]\ntype = "compress"\ngamma = 0.6\n\n'
                   '[[steps]]\ntype = "p2"\nI_c = [0.0005, 0.001]\n')
    r = CliRunner().invoke(app, ["run", str(cfg), "--out", str(tmp_path / "out")])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "out" / "report.md").is_file() and not old.exists()


def test_the_demo_runs_its_wide_sample_unless_quick_or_told_not_to(monkeypatch, tmp_path):
    """`spongemem demo` hands the wide sample's config (its own seed) to the run, with the
    start order of both runs' branches; `--no-wide` and `--quick` run the demo's alone."""
    from typer.testing import CliRunner

    import spongemem.cli as cli
    from spongemem.demo import BRANCH_START, DEMO_START, WIDE_CELLS

    calls = []
    monkeypatch.setattr(cli, "_execute", lambda cfg, out, title, workers=1, start=None,
                        wide=None: calls.append((cfg, start, wide)))
    for args in ([], ["--no-wide"], ["--quick"], ["--seed", "3"]):
        r = CliRunner().invoke(cli.app, ["demo", "--out", str(tmp_path), *args])
        assert r.exit_code == 0, r.output
    (c0, s0, w0), (_, s1, w1), (c2, s2, w2), (c3, _, w3) = calls
    assert (w0.network.nx, w0.network.ny) == WIDE_CELLS and s0 == DEMO_START
    assert w0.network.seed == c0.network.seed == 1 and w3.network.seed == c3.network.seed == 3
    assert w1 is None and w2 is None and s1 == s2 == BRANCH_START and c2.network.nx < 10
