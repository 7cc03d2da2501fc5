"""The protocol runner on small networks: the depth zero is the first contact, several
indenters write dents in parallel, a hold runs damped dynamics to the static force, and
snapshots open as VTU with the contact state of every segment."""
import math

import meshio
import numpy as np
import pytest

from spongemem.protocol import Runner, parse_config
from spongemem.results.rundir import load_run

L = 5e-4


def _cfg(steps, **kw):
    base = {"network": {"nx": 5, "ny": 3, "seed": 2}, "output": {"samples_per_rod": 2,
                                                               "snapshots": False},
            "indenters": [{"name": "a", "shape": "flat", "width": 2 * L}],
            "solver": {"inertial_number": 0.1}, "steps": steps}
    for k, v in kw.items():
        base[k] = {**base.get(k, {}), **v} if isinstance(v, dict) else v
    return parse_config(base)


def test_zero_is_the_first_contact(tmp_path):
    r = Runner(_cfg([{"type": "compress", "gamma": 0.2}]), tmp_path)
    r.run()
    r._ensure_zero(("a",))
    ind = r._indenter("a")
    y0 = r.zero["a"]
    ind.position = np.array([ind.position[0], y0 + 1e-2 * L])
    r._relax(1e-5)
    assert ind.F_ind == 0.0
    ind.position = np.array([ind.position[0], y0 - 1e-2 * L])
    r._relax(1e-5)
    assert ind.F_ind > 0.0


def test_two_indenters_write_two_dents(tmp_path):
    W = 5 * math.sqrt(3) * L
    cfg = _cfg([{"type": "compress", "gamma": 0.3}, {"type": "p2", "I_c": [L]}],
               indenters=[{"name": "a", "shape": "flat", "width": 1.5 * L, "x": 0.3 * W},
                          {"name": "b", "shape": "round", "diameter": 1.5 * L, "x": 0.7 * W}])
    s = Runner(cfg, tmp_path).run()
    run = load_run(tmp_path)
    assert [c["index"] for c in s["cycles"]] == [0, 0]
    assert list(run["cycles"]["indenter"]) == ["a", "b"]
    assert run["cycles"]["x"][0] == pytest.approx(0.3 * W)
    # both pressed to I_c = l against their own zero, both pushed back by the sample
    for c in s["cycles"]:
        assert c["I_c"] == pytest.approx(L, rel=1e-9) and c["F_max"] > 0
    # the console's table of cycles names the indenter of each row
    from rich.console import Console
    from spongemem.cli import _plot
    con = Console(record=True, width=200)
    _plot(tmp_path, con)
    rows = [ln.split() for ln in con.export_text().splitlines()]
    assert [r[2] for r in rows if r[:2] == ["0", "P2"]] == ["a", "b"]


def test_hold_settles_to_the_static_force(tmp_path):
    """A fast, unsettled indentation followed by a hold of 30 bending periods of damped
    dynamics: F_ind converges to the FIRE equilibrium of the same held state, and time runs."""
    cfg = _cfg([{"type": "compress", "gamma": 0.2}, {"type": "indent", "depth": 0.5 * L},
                {"type": "hold", "time": 30 * 2.3e-4}],
               solver={"settle": False, "inertial_number": 0.3})
    r = Runner(cfg, tmp_path)
    r.run()
    run = load_run(tmp_path)
    ser = run["series"]
    hold = ser["phase"] == run["attrs"]["phases"].index("hold")
    assert hold.sum() >= 40
    t = ser["time"][hold]
    assert t[-1] - t[0] == pytest.approx(30 * 2.3e-4, rel=0.05)
    F = ser["indenter_force"][hold, 0, 1]
    r._relax(1e-6)
    F_static = r.sim.indenters[0].F_ind
    assert F_static > 0
    assert abs(F[-1] - F_static) < 0.02 * F_static
    assert abs(F[0] - F_static) > abs(F[-1] - F_static)


def test_snapshots_carry_contact_state_and_tension(tmp_path):
    cfg = _cfg([{"type": "compress", "gamma": 0.5}, {"type": "p2", "I_c": [L]}],
               output={"snapshots": True, "samples_per_rod": 2})
    Runner(cfg, tmp_path).run()
    files = sorted((tmp_path / "snapshots").glob("*.vtu"))
    assert [f.name for f in files] == ["0000_cycle0_max.vtu", "0001_cycle0_after.vtu"]
    m = meshio.read(files[0])
    st = m.cell_data["contact_state"][0]
    assert set(np.unique(st)) <= {0, 1, 2} and (st > 0).any()
    assert np.isfinite(m.cell_data["tension"][0]).all()
    # the collection numbers the snapshots (ParaView's time axis), each file keeps its time
    from xml.etree import ElementTree
    from spongemem.results.snapshots import snapshot_time
    pvd = ElementTree.parse(tmp_path / "snapshots" / "snapshots.pvd").getroot()
    assert [d.get("timestep") for d in pvd.iter("DataSet")] == ["0", "1"]
    ser = load_run(tmp_path)["series"]
    t_max, t_after = (snapshot_time(f) for f in files)
    load = ser["phase"] == load_run(tmp_path)["attrs"]["phases"].index("load")
    assert t_max == pytest.approx(ser["time"][load][-1], rel=1e-12) and t_after > t_max
    # the figure draws the flat punch where it was: its bottom at the deepest record's height,
    # its width about the cycle's x
    from spongemem.plots.figures import _punch_outlines
    run = load_run(tmp_path)
    (xs, ys), = _punch_outlines(run, files[0].name)
    y_tip = ser["indenter_position"][load][-1, 0, 1]
    assert np.min(ys) == pytest.approx(y_tip * 1e3, rel=1e-12)
    assert np.ptp(xs) == pytest.approx(2 * L * 1e3, rel=1e-12)
    assert np.mean([xs.min(), xs.max()]) == pytest.approx(run["cycles"]["x"][0] * 1e3, rel=1e-12)


def test_held_indentation_relaxes_with_kelvin_voigt(tmp_path):
    """Rods with tau = 1 ms indented at a finite rate and held (no settle): the indenter force
    relaxes monotonically (paper SI fig. 3b) from its loading value towards the static
    equilibrium force, which it does not pass; implicit viscosity at the elastic step."""
    L, tau = 5e-4, 1e-3
    cfg = parse_config({
        "name": "hold", "network": {"kind": "honeycomb", "nx": 4, "ny": 3, "l": L, "r": 5e-5,
                                    "segments": 2, "seed": 1},
        "material": {"tau": tau}, "indenters": [{"shape": "flat", "width": 2 * L}],
        "solver": {"inertial_number": 0.05, "settle": False}, "output": {"snapshots": False},
        "steps": [{"type": "compress", "gamma": 0.2}, {"type": "indent", "depth": L},
                  {"type": "hold", "time": 3 * tau}]})
    r = Runner(cfg, tmp_path / "h")
    r.run()
    assert r.sim.viscosity == "implicit" and r.sim.kv_stats[1] == 0
    ser = load_run(tmp_path / "h")["series"]
    F = ser["indenter_force"][:, 0, 1][np.asarray(ser["phase"]) == 5]
    assert len(F) > 20 and np.all(np.diff(F) <= 1e-6 * F[0])
    assert np.ptp(F) > 0.05 * F[0]                       # it does relax, by more than 5 %
    assert r._relax(1e-6).converged
    F_static = r.sim.indenters[0].force[1]
    assert 0 < F_static < F[-1]


def test_solver_step_switches_to_quasistatic_increments(tmp_path):
    """A ``solver`` step changes how the bodies move from there on: a quasi-static compression
    relaxes after every plate increment (r / 2 per plate by default), a rate one once."""
    gamma = 0.1
    rate = Runner(_cfg([{"type": "compress", "gamma": gamma}]), tmp_path / "rate")
    rate.run()
    qs = Runner(_cfg([{"type": "solver", "mode": "quasistatic"},
                      {"type": "compress", "gamma": gamma}]), tmp_path / "qs")
    ev0 = qs.sim.force_evaluations
    qs.run()
    increments = math.ceil(0.5 * gamma * qs.net.width / (0.5 * qs.r))
    assert rate.relaxations == 2                     # the pristine network, then the settle
    assert qs.relaxations == 1 + increments
    # the per-step costs in results.h5 account for every relaxation after the first (the
    # pristine network's, before any step) and every force evaluation of the run
    costs = load_run(tmp_path / "qs")["attrs"]["step_costs"]
    assert [c[:2] for c in costs] == [[0, "solver"], [1, "compress"]]
    assert costs[1][4] == increments and costs[0][4] == 0
    assert sum(c[3] for c in costs) == qs.sim.force_evaluations - ev0
    assert qs.mode == "quasistatic" and rate.mode == "rate"


def test_solver_step_sets_the_quasistatic_depth_increment(tmp_path):
    """A ``solver`` step's ``depth_increment`` (m) sets the quasi-static punch jump from there
    on: every jump is relaxed and recorded, so an indentation to l takes 16 - 4 more records
    at l/16 than at the default l/4."""
    from spongemem.results.rundir import PHASES

    def loading_records(extra, out):
        Runner(_cfg([{"type": "solver", "mode": "quasistatic", **extra},
                     {"type": "compress", "gamma": 0.1}, {"type": "indent", "depth": L}]),
               out).run()
        ser = load_run(out)["series"]
        return int(np.sum((np.asarray(ser["phase"]) == PHASES.index("load"))
                          & (np.asarray(ser["depth"])[:, 0] > 1e-3 * L)))
    coarse = loading_records({}, tmp_path / "coarse")
    fine = loading_records({"depth_increment": L / 16}, tmp_path / "fine")
    assert fine - coarse == 12 and coarse <= 6, (coarse, fine)


def test_solver_step_sets_the_quasistatic_plate_increment(tmp_path):
    """A ``solver`` step's ``plate_increment`` (m) sets the quasi-static plate jump from there
    on: every jump is relaxed, so a compression takes about the ratio of the increments more
    relaxations (the default jump is r/2 per plate)."""
    def relaxations(extra, out):
        cfg = _cfg([{"type": "solver", "mode": "quasistatic", **extra},
                    {"type": "compress", "gamma": 0.1}])
        Runner(cfg, out).run()
        return int(load_run(out)["attrs"]["step_costs"][1][4])
    r = _cfg([{"type": "compress", "gamma": 0.1}]).network.r
    coarse = relaxations({}, tmp_path / "coarse")
    fine = relaxations({"plate_increment": r / 8}, tmp_path / "fine")
    assert 3.0 <= fine / coarse <= 5.0 and coarse >= 3, (coarse, fine)


def test_erase_compares_with_the_cycles_since_the_last_reset(tmp_path):
    """After a reset the erase check refers to the new reference compression: its cycles are
    the dents to erase, not those of the run before the reset."""
    cyc = [{"type": "compress", "gamma": 0.2}, {"type": "indent", "depth": L},
           {"type": "withdraw"}]
    r = Runner(_cfg(cyc + [{"type": "reset"}] + cyc + [{"type": "release"},
                                                       {"type": "compress", "gamma": 0.2}]),
               tmp_path)
    r.run()
    run = load_run(tmp_path)
    first = np.asarray(run["cycles"]["first_record"])
    since = int(run["erase"]["since"][0])
    assert len(first) == 2 and first[0] < since <= first[1] < int(run["erase"]["record"][0])


def test_a_relaxation_stopped_mid_rearrangement_is_extended(tmp_path):
    """A relaxation that hits solver.max_iter while a node is still off balance by more than
    the load scale gets up to EXTENSIONS more rounds while each round halves the residual; one
    that stops in chatter below it does not. Exercised with a tiny iteration cap on a
    quasi-static compression."""
    r = Runner(_cfg([{"type": "solver", "mode": "quasistatic"},
                     {"type": "compress", "gamma": 0.3}], solver={"max_iter": 100}),
               tmp_path)
    groups, calls = [], []
    sim_relax, run_relax = r.sim.relax, r._relax

    def relax(*a, **k):
        res = sim_relax(*a, **k)
        calls.append((res.converged, res.residual / r.sim.force_scale))
        return res

    def grouped(rtol):
        calls.clear()
        out = run_relax(rtol)
        groups.append(list(calls))
        return out

    r.sim.relax, r._relax = relax, grouped
    r.run()
    assert any(len(g) > 1 for g in groups)
    for g in groups:
        assert 1 <= len(g) <= 1 + r.EXTENSIONS
        assert all(not ok and res > r.AVALANCHE for ok, res in g[:-1])
        # every round that was followed by another had halved the residual before it
        assert all(g[i][1] <= 0.5 * g[i - 1][1] for i in range(1, len(g) - 1))
        ok, res = g[-1]
        stalled = len(g) > 1 and res > 0.5 * g[-2][1]
        assert ok or res <= r.AVALANCHE or len(g) == 1 + r.EXTENSIONS or stalled
    assert r.extended == sum(len(g) - 1 for g in groups)


def test_an_indent_moves_to_its_x_and_measures_from_the_unindented_surface(tmp_path):
    """``indent.x`` writes a second dent at another site with the same indenter: its depth
    zero is the first contact with the unindented sample (the reference rods), the same as in
    a run that indents there first, although the first dent has moved the surface."""
    W = 5 * math.sqrt(3) * L
    comp = {"type": "compress", "gamma": 0.3}
    here = Runner(_cfg([comp, {"type": "indent", "depth": 1.5 * L, "x": 0.3 * W},
                        {"type": "withdraw"}, {"type": "indent", "depth": L, "x": 0.65 * W},
                        {"type": "withdraw"}]), tmp_path / "two")
    here.run()
    fresh = Runner(_cfg([comp, {"type": "indent", "depth": L, "x": 0.65 * W},
                         {"type": "withdraw"}]), tmp_path / "one")
    fresh.run()
    two, one = load_run(tmp_path / "two"), load_run(tmp_path / "one")
    assert list(two["cycles"]["x"]) == pytest.approx([0.3 * W, 0.65 * W], rel=1e-12)

    def zero(run, c):        # depth zero = indenter height + depth, over the cycle's records
        ser, cyc = run["series"], run["cycles"]
        k = slice(cyc["first_record"][c], cyc["last_record"][c] + 1)
        z = ser["indenter_position"][k, 0, 1] + ser["depth"][k, 0]
        assert np.ptp(z) < 1e-12 * L
        return z[0]

    assert zero(two, 1) == pytest.approx(zero(one, 0), abs=1e-9 * L)
    # the surface at the second site did move between the two (else the test shows nothing)
    bins = two["x"]
    site = np.abs(bins - 0.65 * W) <= L
    moved = two["cycles"]["profile_after"][0][site] - two["cycles"]["reference"][0][site]
    assert np.max(np.abs(moved)) > 1e-3 * L
    assert two["cycles"]["I_c"][1] == pytest.approx(L, rel=1e-9)


def test_an_indent_rate_sets_the_punch_speed(tmp_path):
    """``indent.rate`` (m/s) moves the punch at that speed: at half the default speed the
    loading takes twice the simulated time, the withdrawal (no rate) the default time."""
    steps = lambda rate: [{"type": "compress", "gamma": 0.2},
                          {"type": "indent", "depth": L, "rate": rate}, {"type": "withdraw"}]
    r = Runner(_cfg(steps(None)), tmp_path / "probe")
    v = r._speed()
    durations = []
    for name, rate in (("default", None), ("half", 0.5 * v)):
        Runner(_cfg(steps(rate)), tmp_path / name).run()
        run = load_run(tmp_path / name)
        ser, ph = run["series"], run["attrs"]["phases"]
        t = {p: np.ptp(ser["time"][ser["phase"] == ph.index(p)]) for p in ("load", "unload")}
        load = ser["phase"] == ph.index("load")
        t["speed"] = np.polyfit(ser["time"][load], ser["depth"][load, 0], 1)[0]
        durations.append(t)
    d, h = durations
    assert h["speed"] == pytest.approx(0.5 * v, rel=1e-3)      # whole steps per move
    assert d["speed"] == pytest.approx(v, rel=1e-3)
    assert h["load"] == pytest.approx(2 * d["load"], rel=0.05)
    assert h["unload"] == pytest.approx(d["unload"], rel=0.05)


_IN, _OUT, _COMP = {"type": "indent", "depth": L}, {"type": "withdraw"}, \
    {"type": "compress", "gamma": 0.2}


@pytest.mark.parametrize("steps, field", [
    ([_COMP, _IN, _IN], "steps[2]:"),
    ([_OUT], "steps[0]:"),
    ([_COMP, _IN, _COMP, _OUT], "steps[2]: compress while a cycle is open"),
    ([{"type": "solver", "mode": "quasistatic"}, _COMP, {"type": "p2", "I_c": [L], "rate": 1e-3}],
     "steps[2].rate:"),
])
def test_a_protocol_that_cannot_run_is_refused_before_it_starts(steps, field):
    """The order of indents and withdraws (a compression ends a cycle: it parks the
    indenter), and a punch speed in quasi-static mode, are checked when the config is
    validated: a long run does not fail hours in."""
    from spongemem.errors import InputError
    with pytest.raises(InputError) as exc:
        _cfg(steps)
    assert str(exc.value).startswith(field)


def test_an_indent_rate_above_the_solver_limit_is_refused(tmp_path):
    from spongemem.errors import InputError
    with pytest.raises(InputError, match=r"steps\[1\]\.rate: at most"):
        Runner(_cfg([{"type": "compress", "gamma": 0.2},
                     {"type": "indent", "depth": L, "rate": 10.0}, {"type": "withdraw"}]), tmp_path)


def test_a_cycles_energy_budget_closes(tmp_path):
    """cycle_energy: at a constant rate, without the relaxations that end each move, the work
    of plates and punch over a cycle is the friction and viscous dissipation plus the change
    of stored energy within 1e-3 (energy conservation of the explicit steps); with them the
    relaxations take out energy that no force books (FIRE quenches the velocities): the
    ``unbooked`` part is positive. The loop area is positive and at most the work."""
    from spongemem.results.rundir import cycle_energy
    steps = [{"type": "compress", "gamma": 0.4}, {"type": "indent", "depth": 1.5 * L},
             {"type": "withdraw"}]
    budgets = {}
    for settle in (False, True):
        Runner(_cfg(steps, solver={"settle": settle}), tmp_path / str(settle)).run()
        run = load_run(tmp_path / str(settle))
        e = budgets[settle] = cycle_energy(run, 0)
        assert e["work"] > 0 and e["friction"] > 0 and e["viscous"] > 0
        dE = run["cycles"]["dissipated_energy"][0]
        assert 0 < dE <= 1.03 * e["work"]
        assert e["unbooked"] == pytest.approx(
            e["work"] - e["friction"] - e["viscous"] - e["stored"], rel=1e-12)
    assert abs(budgets[False]["unbooked"]) <= 1e-3 * budgets[False]["work"]
    assert budgets[True]["unbooked"] > 0.01 * budgets[True]["work"]


@pytest.mark.parametrize("kind", [{"type": "reset"}, {"type": "release"},
                                  {"type": "compress", "gamma": 0.3},
                                  {"type": "friction", "mu": 0.0}])
def test_a_cycle_cannot_be_broken_off_without_a_withdraw(kind):
    """A plate move, a reset or a friction change between an indent and its withdraw would
    park the punch or take a new depth zero and lose the open cycle: refused."""
    from spongemem.errors import InputError
    with pytest.raises(InputError) as exc:
        _cfg([_COMP, _IN, kind, _IN, _OUT])
    assert str(exc.value) == f"steps[2]: {kind['type']} while a cycle is open; withdraw first"


def test_a_refused_rate_leaves_an_earlier_run_directory_as_it_was(tmp_path):
    """The runner checks the steps against the network before it writes anything."""
    from spongemem.errors import InputError
    Runner(_cfg([_COMP]), tmp_path).run()
    before = (tmp_path / "results.h5").read_bytes()
    with pytest.raises(InputError):
        Runner(_cfg([_COMP, {"type": "indent", "depth": L, "rate": 10.0}, _OUT]), tmp_path)
    assert (tmp_path / "results.h5").read_bytes() == before


def test_the_readme_first_script_runs_as_printed(tmp_path, monkeypatch, capsys):
    """The README's first script (a honeycomb, plastic strain, P2), run as printed: three
    cycles at its depths, each dissipating, the deepest keeping a dent."""
    from pathlib import Path
    readme = (Path(__file__).parents[1] / "README.md").read_text()
    block = readme.split("## A first script")[1].split("```python")[1].split("```")[0]
    monkeypatch.chdir(tmp_path)
    exec(compile(block, "README.md", "exec"), {})
    lines = capsys.readouterr().out.strip().splitlines()
    assert [ln.split()[2] for ln in lines] == ["0.50", "1.00", "1.50"]
    s = load_run(tmp_path / "my-run")["summary"]
    assert all(c["dissipated_energy"] > 0 for c in s["cycles"])
    assert s["cycles"][-1]["I_d_surface"] > 0.05 * s["cycles"][-1]["I_c"]
