"""Sweeps on Dask: grid parsing and field mapping, reduced-model and network grids through a
real LocalCluster (worker processes), resumption, point failures, and the CLI's exit codes."""
import json
import math

import pytest
from typer.testing import CliRunner

from spongemem.cli import app
from spongemem.errors import InputError
from spongemem.protocol.config import parse_config
from spongemem.sweep.grid import build_points, parse_axis
from spongemem.sweep.table import read_table

L = 5e-4
CHAIN = '''name = "chain"
[model]
kind = "chain"
params = {{ k = 5.0, k_e = 2.0, k_c = 125.0, mu = 0.5, f_plate = 0.002, beta = {beta}, n_blocks = 21 }}
step = 5e-5
gamma_c = 0.1
[[indenters]]
shape = "flat"
[[steps]]
type = "compress"
gamma = 0.3
[[steps]]
type = "p2"
I_c = [5e-4, 1e-3]
'''
NET = '''name = "tiny"
[network]
nx = 4
ny = 3
l = 5e-4
r = 8e-5
[[indenters]]
shape = "flat"
width = 1e-3
[solver]
inertial_number = 0.1
max_iter = 2000
[output]
samples_per_rod = 2
snapshots = false
[[steps]]
type = "compress"
gamma = 0.3
[[steps]]
type = "p2"
I_c = [5e-4]
'''


@pytest.fixture(scope="module")
def scheduler():
    """A LocalCluster of two single-threaded worker processes, reached with --scheduler."""
    from dask.distributed import LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as cluster:
        yield cluster.scheduler_address


def _sweep(cfg_path, out, *args):
    res = CliRunner().invoke(app, ["sweep", str(cfg_path), "--out", str(out), *args])
    return res


def _manifest(out):
    return json.loads((out / "sweep.json").read_text())


def _done_stamp(out, pid):
    return (out / "points" / pid / "done").read_text()


# ---------------------------------------------------------------- grid parsing and mapping
def test_axis_syntax():
    assert parse_axis("gamma=0.05:0.7:4") == ("gamma", [0.05, 0.266666666667, 0.483333333333, 0.7])
    assert parse_axis("mu=0,0.1, 0.5") == ("mu", [0, 0.1, 0.5])
    assert parse_axis("network.kind=honeycomb,voronoi")[1] == ["honeycomb", "voronoi"]
    for bad, msg in [("gamma", "expected NAME="), ("gamma=", "no values"),
                     ("gamma=0.1:0.5", "START:STOP:COUNT"), ("gamma=0.5:0.1:3", "greater than"),
                     ("gamma=0.1:0.5:1", "COUNT must be"), ("gamma=0.1:0.5:2.5", "COUNT must be"),
                     ("gamma=a:0.5:3", "must be numbers"), ("mu=0.1,,0.2", "empty value"),
                     ("mu=0.1,0.1", "twice")]:
        with pytest.raises(InputError) as e:
            parse_axis(bad)
        assert str(e.value).startswith(f"--grid {bad}:") and msg in str(e.value), str(e.value)


def test_names_map_onto_config_fields():
    cfg = parse_config({
        "network": {"seed": 7}, "contact": {"mu": 0.5, "mu_k": 0.25},
        "steps": [{"type": "compress", "gamma": 0.1}, {"type": "release"},
                  {"type": "compress", "gamma": 0.0},
                  {"type": "repeat", "times": 2, "steps": [
                      {"type": "p1", "gamma": 0.3, "I_c": [1e-3]}]},
                  {"type": "compress", "gamma": 0.6}]})
    axes, pts = build_points(cfg, ["gamma=0.2,0.4", "mu=0.8", "network.nx=4:6:3"], seeds=2)
    assert len(pts) == 2 * 1 * 3 * 2
    p = pts[-1]
    assert p.params == {"gamma": 0.4, "mu": 0.8, "network.nx": 6} and p.seed == 8
    assert p.id == "gamma=0.4_mu=0.8_network.nx=6_seed=8"
    st = p.config["steps"]
    # every compress with gamma > 0 and every p1 (inside repeat too); the gamma = 0 erase stays
    assert [st[0]["gamma"], st[2]["gamma"], st[3]["steps"][0]["gamma"], st[4]["gamma"]] == \
        [0.4, 0.0, 0.4, 0.4]
    assert p.config["contact"]["mu"] == 0.8 and p.config["contact"]["mu_k"] == pytest.approx(0.4)
    assert p.config["network"]["nx"] == 6 and isinstance(p.config["network"]["nx"], int)
    assert p.config["solver"]["threads"] == 1
    assert [q.seed for q in pts[:2]] == [7, 8]
    assert len({q.id for q in pts}) == len(pts) and len({q.hash for q in pts}) == len(pts)
    # a generic path sets one field only
    _, pts = build_points(cfg, ["steps[4].gamma=0.5"])
    assert pts[0].config["steps"][0]["gamma"] == 0.1 and pts[0].config["steps"][4]["gamma"] == 0.5
    # a reduced model's mu is its parameter
    mcfg = parse_config({"model": {"kind": "block", "params": {"k": 1, "mu": 0.2, "f_plate": 1}},
                         "steps": [{"type": "compress", "gamma": 0.3}]})
    _, pts = build_points(mcfg, ["mu=0.6", "model.params.k=3"])
    assert pts[0].config["model"]["params"] == {"k": 3, "mu": 0.6, "f_plate": 1}


# ---------------------------------------------------------------- CLI: bad input, exit 2
@pytest.mark.parametrize("args, text", [
    (["--grid", "foo=1,2"], "--grid foo=1,2: unknown parameter"),
    (["--grid", "gamma=0.5:0.1:3"], "--grid gamma=0.5:0.1:3: STOP"),
    (["--grid", "gamma=0.1:0.95:3"], "--grid gamma=0.1:0.95:3: the point gamma=0.95"),
    (["--grid", "mu=0.1", "--grid", "mu=0.2"], "--grid mu=0.2: 'mu' is given twice"),
    (["--grid", "network.seed=1,2"], "--grid network.seed=1,2: seeds are set with --seeds"),
    (["--grid", "steps[5].gamma=0.2"], "--grid steps[5].gamma=0.2: unknown parameter"),
    (["--grid", "contact.mu=-0.1"], "contact.mu: Input should be greater than or equal to 0"),
    (["--seeds", "0"], "--seeds: must be an integer >= 1"),
    (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "--workers:"),
    (["--workers", "0"], "--workers: must be >= 1"),
])
def test_bad_grid_is_one_line_exit_2(tmp_path, args, text):
    cfg = tmp_path / "net.toml"
    cfg.write_text(NET)
    res = _sweep(cfg, tmp_path / "out", *args)
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and text in lines[0], res.output
    assert not (tmp_path / "out").exists()


def test_model_without_mu_is_refused(tmp_path):
    cfg = tmp_path / "p.toml"
    cfg.write_text('[model]\nkind = "preisach"\nparams = { k0 = 1.0, k_sum = 2.0, r_med = 1e-4, '
                   'sigma = 0.5 }\n[[steps]]\ntype = "compress"\ngamma = 0.3\n')
    res = _sweep(cfg, tmp_path / "out", "--grid", "mu=0.1,0.2")
    assert res.exit_code == 2 and "--grid mu=0.1,0.2: a preisach model has no mu" in res.output


# ---------------------------------------------------------------- reduced models on Dask
def test_reduced_model_grid_resumes(tmp_path, scheduler):
    cfg = tmp_path / "chain.toml"
    cfg.write_text(CHAIN.format(beta=1.0))
    out = tmp_path / "sw"
    args = ["--grid", "gamma=0.05:0.65:3", "--grid", "mu=0,0.25", "--seeds", "2",
            "--scheduler", scheduler, "--no-point-plots"]
    res = _sweep(cfg, out, *args)
    assert res.exit_code == 0, res.output
    man = _manifest(out)
    assert man["counts"] == {"done": 12, "failed": 0, "pending": 0}
    assert man["seeds"] == [1, 2] and [g["name"] for g in man["grid"]] == ["gamma", "mu"]
    assert man["grid"][0]["sets"] == ["steps[0].gamma"]
    assert man["grid"][1]["sets"] == ["model.params.mu"]
    rows = read_table(out / "table.csv")
    assert len(rows) == 12 * 2
    for r in rows:
        # the grid values reached the model: the cycles report them
        assert r["gamma"] == pytest.approx(r["grid.gamma"]) and r["mu"] == pytest.approx(r["grid.mu"])
        ratio = r["I_d_surface"] / r["I_c"]
        if r["grid.gamma"] < 0.1 or r["grid.mu"] == 0:      # elastic, or no friction: no dent
            assert ratio < 0.02, r
        else:
            assert ratio > 0.1, r
    pid = "gamma=0.35_mu=0.25_seed=2"
    point = json.loads((out / "points" / pid / "point.json").read_text())
    assert point["params"] == {"gamma": 0.35, "mu": 0.25} and point["seed"] == 2
    for name in ("phase_diagram", "compression", "dissipation"):
        for ext in ("png", "pdf"):
            assert (out / "plots" / f"{name}.{ext}").stat().st_size > 1000
    stamps = {p["id"]: _done_stamp(out, p["id"]) for p in man["points"]}

    # run again: everything is reused, nothing is rewritten
    res = _sweep(cfg, out, *args)
    assert res.exit_code == 0, res.output
    assert all(p["reused"] for p in _manifest(out)["points"])
    assert {p: _done_stamp(out, p) for p in stamps} == stamps

    # a point killed while running (no marker, a truncated file): only that one runs again
    (out / "points" / pid / "done").unlink()
    (out / "points" / pid / "results.h5").write_bytes(b"\0" * 10)
    res = _sweep(cfg, out, *args)
    assert res.exit_code == 0, res.output
    again = [p["id"] for p in _manifest(out)["points"] if not p["reused"]]
    assert again == [pid]
    assert all(_done_stamp(out, p) == s for p, s in stamps.items() if p != pid)
    assert len(read_table(out / "table.csv")) == 24

    # another config: the points' hashes change and every point runs again
    cfg.write_text(CHAIN.format(beta=0.5))
    res = _sweep(cfg, out, *args)
    assert res.exit_code == 0, res.output
    assert not any(p["reused"] for p in _manifest(out)["points"])


def test_a_failing_point_is_reported_and_the_others_finish(tmp_path, scheduler):
    """mu * beta >= 1 is a chain whose friction holds any deformation: the model refuses it
    when the point runs (the config itself is valid)."""
    cfg = tmp_path / "chain.toml"
    cfg.write_text(CHAIN.format(beta=1.5))
    out = tmp_path / "sw"
    args = ["--grid", "mu=0.5,0.8", "--scheduler", scheduler]
    res = _sweep(cfg, out, *args)
    assert res.exit_code == 1, res.output
    bad, good = "mu=0.8_seed=1", "mu=0.5_seed=1"
    assert f"failed {bad}: model.params:" in " ".join(res.output.split())
    man = _manifest(out)
    st = {p["id"]: p for p in man["points"]}
    assert st[good]["status"] == "done" and st[good]["error"] is None
    assert st[bad]["status"] == "failed" and "mu*beta < 1" in st[bad]["error"]
    assert not (out / "points" / bad / "done").exists()
    assert "Traceback" in (out / "points" / bad / "error.txt").read_text()
    # the good point is a complete run directory with its figures and report
    assert (out / "points" / good / "report.md").is_file()
    assert (out / "points" / good / "plots" / "force_loops.png").is_file()
    rows = read_table(out / "table.csv")
    assert {r["point"] for r in rows} == {good} and len(rows) == 2
    # running again retries the failed point only
    res = _sweep(cfg, out, *args)
    assert res.exit_code == 1
    st = {p["id"]: p for p in _manifest(out)["points"]}
    assert st[good]["reused"] and not st[bad]["reused"] and st[bad]["status"] == "failed"


# ---------------------------------------------------------------- a network grid, default cluster
def test_tiny_network_grid_on_a_local_cluster(tmp_path):
    cfg = tmp_path / "net.toml"
    cfg.write_text(NET)
    out = tmp_path / "sw"
    res = _sweep(cfg, out, "--grid", "mu=0,0.5", "--workers", "2")
    assert res.exit_code == 0, res.output
    man = _manifest(out)
    assert man["cluster"] == {"scheduler": "LocalCluster", "workers": 2}
    assert man["grid"][0]["sets"][0] == "contact.mu"
    rows = read_table(out / "table.csv")
    assert [r["grid.mu"] for r in rows] == [0.0, 0.5] and [r["mu"] for r in rows] == [0.0, 0.5]
    for r in rows:
        assert r["I_c"] == pytest.approx(L) and r["F_max"] > 0
        assert r["gamma"] == pytest.approx(0.3) and math.isfinite(r["plateau_stress"])
    for p in man["points"]:
        d = out / p["dir"]
        for f in ("results.h5", "summary.json", "report.md", "point.json", "done",
                  "plots/stress_strain.png", "plots/force_loops.pdf"):
            assert (d / f).is_file(), f
        s = json.loads((d / "summary.json").read_text())
        assert s["config"]["solver"]["threads"] == 1 and s["config"]["contact"]["mu"] == p["params"]["mu"]
    assert all((out / "plots" / f"{n}.png").is_file() for n in ("phase_diagram", "compression",
                                                                 "dissipation"))
