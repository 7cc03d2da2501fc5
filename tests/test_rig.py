"""Rig control without hardware: the driver commands (PyMeasure's ``expected_protocol``), the
pyvisa-sim models of the two Keithley 2010s, a simulated bench whose sponge is the block chain
running a whole P2 protocol into the same run directory as ``spongemem analyse`` (and the chain
parameters fitted back), ``rig check`` moving nothing, and fault injection: a multimeter that
stops answering, a force-limit breach and Ctrl-C all retract the indenter and keep the data.

Recovery tolerance (P2 on the simulated bench, free k, mu*f_plate, mu*beta; geometry and k_c
fixed at the truth): the sensor noise (2e-5 V, i.e. 1e-5 N) gives fit errors of ~1e-4 relative,
so what limits the recovery is the depth zero, which the analysis takes at the first sample
above the contact threshold: late by e0 <= one sample step (10 um).  A late zero shifts the
loops by e0 in depth, i.e. the force by K e0 ~ 0.6 mN at the virgin loading stiffness
K ~ 60 N/m.  That is ~1 % of the loop forces (k and mu*beta within 2 %) but ~10 % of the
offset n_punch mu f_plate = 5 mN that mu*f_plate sets (within 15 %).
"""
from __future__ import annotations

import copy
import json
import math
import tomllib
import warnings

import numpy as np
import pytest
from typer.testing import CliRunner

from spongemem.cli import app
from spongemem.data.calibration import Columns
from spongemem.data.rig import read_record
from spongemem.errors import InputError
from spongemem.rig import EXAMPLE, parse_rig_run_config, run_rig
from spongemem.rig.bench import check_bench, open_bench
from spongemem.rig.instruments import (InstrumentTimeout, Multimeter, keithley, sim_library,
                                       visa_adapter)
from spongemem.rig.record import RecordStream
from spongemem.rig.stages import Esp300Stage, SimClock
from spongemem.results.rundir import load_run

BASE = tomllib.loads(EXAMPLE)
P2 = [1e-3, 2e-3, 3e-3, 4e-3]
TRUE = {"k": 5.0, "mu_f": 0.5 * 0.002, "mu_beta": 0.5 * 1.0}      # the example's chain
PARK = BASE["motion"]["park"]


def config(steps=None, **tables):
    """The shipped example config with ``tables`` merged in and ``steps`` replaced."""
    d = copy.deepcopy(BASE)
    for k, v in tables.items():
        d[k] = {**d.get(k, {}), **v} if isinstance(v, dict) else v
    if steps is not None:
        d["steps"] = steps
    return parse_rig_run_config(d)


P2_STEPS = [{"type": "compress", "gamma": 0.6}, {"type": "p2", "I_c": P2}]


# ------------------------------------------------------------------ drivers and instrument models
@pytest.mark.filterwarnings("ignore::FutureWarning")
def test_keithley_driver_commands():
    from pymeasure.instruments.keithley import Keithley2000
    from pymeasure.test import expected_protocol

    with expected_protocol(Keithley2000, [
            ("*IDN?", "KEITHLEY INSTRUMENTS INC.,MODEL 2010,1,A"),
            (":CONF:VOLT:DC", None), (":SENS:VOLT:RANG:AUTO 0;:SENS:VOLT:RANG 1", None),
            (":SENS:VOLT:NPLC 2", None), ("SYST:ERR?", '0,"No error"'),
            (":READ?", "+1.234567E-03")]) as inst:
        m = Multimeter("indenter", inst)
        assert "MODEL 2010" in m.identify()
        m.configure(1.0, 2.0)
        assert m.read() == pytest.approx(1.234567e-3)


@pytest.mark.filterwarnings("ignore::FutureWarning")
def test_esp300_axis_commands():
    from pymeasure.instruments.newport import ESP300
    from pymeasure.test import expected_protocol

    with expected_protocol(ESP300, [
            ("1SN?", "2"), ("1TP", "12.5"),                       # mm units; 12.5 mm
            ("1VA0.1", None), ("1PA10.25", None), ("TE?", "0"),  # 0.1 mm/s to 10.25 mm
            ("1MD?", "0"), ("1ST", None), ("TE?", "0"), ("1MD?", "1"),
            ("1MO", None), ("TE?", "0")]) as ctrl:
        st = Esp300Stage("indenter", ctrl, 1)
        assert st.position() == pytest.approx(0.0125)
        st.move_to(0.01025, 1e-4)
        assert st.moving()
        st.stop()
        assert not st.moving()
        st.prepare()


@pytest.mark.filterwarnings("ignore::FutureWarning")
def test_esp300_check_sends_no_motion_command():
    """``check_bench`` on ESP300 stages: identify, units, position, motor state and error code;
    the protocol admits nothing else, so a move, stop or motor-on would fail it."""
    from pymeasure.instruments.newport import ESP300
    from pymeasure.test import expected_protocol

    cfg = config(stages={"indenter": {"driver": "esp300", "address": "GPIB0::1::INSTR",
                                      "axis": 1, "travel": [0.0, 0.03]},
                         "plate": {"driver": "esp300", "address": "GPIB0::1::INSTR",
                                   "axis": 2, "travel": [0.0, 0.08]}}, backend="hardware")
    sim = open_bench(config())
    with expected_protocol(ESP300, [
            ("VE?", "ESP300 Version 3.08 09/09/02"), ("1SN?", "2"), ("1TP", "22.0"),
            ("1MO?", "1"), ("TE?", "0"),
            ("VE?", "ESP300 Version 3.08 09/09/02"), ("2SN?", "2"), ("2TP", "0.0"),
            ("2MO?", "1"), ("TE?", "0")]) as ctrl:
        sim.stages = {"indenter": Esp300Stage("indenter", ctrl, 1),
                      "plate": Esp300Stage("plate", ctrl, 2)}
        rows = check_bench(cfg, sim)
    sim.close()
    assert all(r["ok"] for r in rows), rows
    assert rows[2]["position"] == pytest.approx(0.022) and rows[2]["inside"]


def test_pyvisa_sim_multimeter_models():
    """The packaged YAML (package data) drives the real driver through pyvisa's @sim backend;
    an unknown command queues an error; the silent instrument times out."""
    m = Multimeter.open("plate", "GPIB0::17::INSTR", sim_library(), timeout=0.05)
    try:
        assert "MODEL 2010" in m.identify()
        m.configure(10.0, 1.0)
        assert m.inst.ask(":SENS:VOLT:RANG?").strip() == "10"
        m.inst.write("SIM:VOLT -3.25e-3")
        assert m.read() == pytest.approx(-3.25e-3)
        m.inst.write(":NOT:A:COMMAND")
        assert m.inst.check_errors()[0][0] == -113
    finally:
        m.close()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        dead = Multimeter("indenter", keithley(visa_adapter("GPIB0::30::INSTR", sim_library(),
                                                            0.05)), "GPIB0::30::INSTR")
    with pytest.raises(InstrumentTimeout, match="did not answer"):
        dead.read()
    dead.close()


# ------------------------------------------------------------------ config and record
@pytest.mark.parametrize("edit, field", [
    (lambda d: d["limits"].update(force=-1.0), "limits.force"),
    (lambda d: d["motion"].update(speed=1.0), "motion.speed"),
    (lambda d: d["steps"].append({"type": "friction", "mu": 0.1}), "steps[4]"),
    (lambda d: d["steps"][2].update(I_c=[1e-3, 6e-3]), "steps[2]"),
    (lambda d: d["steps"][0].update(gamma=0.95), "steps[0].gamma"),
    (lambda d: d["steps"].insert(1, {"type": "withdraw"}), "steps[1]"),
    (lambda d: d["calibration"]["geometry"].pop("L0"), "calibration.geometry.L0"),
    (lambda d: d["stages"]["plate"].update(travel=[0.1, 0.0]), "stages.plate"),
    (lambda d: d["multimeters"]["plate"].pop("address"), "multimeters.plate.address"),
])
def test_bad_config_names_the_field(edit, field):
    d = copy.deepcopy(BASE)
    edit(d)
    with pytest.raises(InputError) as e:
        parse_rig_run_config(d)
    assert str(e.value).startswith(field), str(e.value)


def test_record_rows_are_on_disk_as_they_are_written(tmp_path):
    path = tmp_path / "rec.csv"
    st = RecordStream(path, Columns(), {"Sample width": "0.1 m"})
    for k in range(3):
        st.write({"time": 0.1 * k, "plate": 1e-3 * k, "indenter": 0.02, "plate_voltage": 0.1,
                  "indenter_voltage": 0.01 * k, "plate_force": 1.0, "indenter_force": 0.0,
                  "step": 0})
    rec = read_record(path, fmt="pymeasure")          # the writer is still open ("crash")
    assert len(rec.time) == 3 and rec.plate[2] == pytest.approx(2e-3)
    assert rec.parameters["Sample width"] == "0.1 m"
    st.close()


# ------------------------------------------------------------------ the simulated bench, end to end
@pytest.fixture(scope="module")
def p2_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("rig") / "p2"
    cfg = config(P2_STEPS)
    bench = open_bench(cfg)
    res = run_rig(cfg, out, bench=bench)
    # the run set each multimeter's DC range (the pyvisa-sim model keeps it)
    ranges = {k: m.inst.ask(":SENS:VOLT:RANG?").strip() for k, m in bench.meters.items()}
    assert ranges == {"indenter": "1", "plate": "10"}
    bench.close()
    return cfg, bench, res, out


def test_p2_runs_end_to_end(p2_run):
    cfg, bench, res, out = p2_run
    assert res.code == 0 and res.fault is None, res.message()
    s = json.loads((out / "summary.json").read_text())
    assert [c["protocol"] for c in s["cycles"]] == ["P2"] * 4
    assert s["config"]["synthetic"] and s["config"]["rig"]["status"] == "completed"
    # the analysis' zero lies within one sample step below the true surface
    step = cfg.motion.indent_speed * cfg.motion.sample_interval
    z0 = s["config"]["analysis"]["contact"]["z0"]
    assert cfg.simulation.surface - step - 1e-9 <= z0 <= cfg.simulation.surface
    # commanded from the rig's zero, measured from the analysis'
    for c, Ic in zip(s["cycles"], P2):
        assert abs(c["I_c"] - Ic) <= 2 * step + 1e-9 and c["F_max"] > 0 and c["F_min"] < 0
        assert 0 < c["I_d_force"] < c["I_c"]
    rec = read_record(res.record, cfg.calibration.columns)
    assert len(rec.time) == res.samples and np.all(np.diff(rec.time) > 0)
    # the forces in the file are the calibration applied to the voltages
    run = load_run(out)
    F = cfg.calibration.sensors.indenter.force(rec.indenter_voltage)
    np.testing.assert_allclose(run["series"]["indenter_force"][:, 0, 1], F, atol=1e-9)
    assert s["compression"]["gamma_c"] == pytest.approx(0.1, abs=0.01)
    # the last withdrawal ends at the rig's zero + clearance (no release in this protocol)
    end = bench.stages["indenter"].true_position()
    assert end == pytest.approx(res.zeros[0]["z0"] + cfg.motion.clearance, abs=1e-9)


def test_p2_recovers_the_chain_parameters(p2_run):
    from spongemem.models.fit import fit_chain
    from spongemem.models.fit_run import cycles_of_state

    depth, force, state = cycles_of_state(load_run(p2_run[3]))
    assert state["cycles"] == 4
    start = {"k": 7.0, "mu_f": 6e-4, "mu_beta": 0.35, "k_c": 125.0, "k_e": 0.0,
             "n_blocks": 121, "n_punch": 5, "a": 1e-3}
    fit = fit_chain(depth, force, start)
    assert fit.success
    for name, tol in (("k", 0.02), ("mu_beta", 0.02), ("mu_f", 0.15)):
        assert fit.values[name] == pytest.approx(TRUE[name], rel=tol), (name, fit.summary())


def test_analyse_reads_the_rig_record(p2_run, tmp_path):
    """``spongemem analyse`` on the streamed file and the calibration the run wrote finds the
    same cycles (this record has one compression and no release after the cycles)."""
    _, _, res, out = p2_run
    r = CliRunner().invoke(app, ["analyse", str(res.record), "--calibration",
                                 str(out / "calibration.toml"), "--out", str(tmp_path / "a")])
    assert r.exit_code == 0, r.output
    a = json.loads((tmp_path / "a" / "summary.json").read_text())["cycles"]
    b = json.loads((out / "summary.json").read_text())["cycles"]
    assert [c["I_c"] for c in a] == [c["I_c"] for c in b]
    assert [c["dissipated_energy"] for c in a] == [c["dissipated_energy"] for c in b]


def test_two_strains_are_analysed_per_compression(tmp_path):
    """P2 at gamma = 0.3, then (no release) P2 at 0.6: the record is cut where the plate moves
    and each part gets its own depth zero."""
    cfg = config([{"type": "compress", "gamma": 0.3}, {"type": "p2", "I_c": [1e-3, 2e-3]},
                  {"type": "compress", "gamma": 0.6}, {"type": "p2", "I_c": [1e-3, 2e-3]}],
                 simulation={"bulge": 0.02})          # the surface rises 1.2 mm at gamma 0.6
    res = run_rig(cfg, tmp_path / "run")
    assert res.code == 0, res.message()
    cyc = json.loads((tmp_path / "run" / "summary.json").read_text())["cycles"]
    assert [round(c["gamma"], 6) for c in cyc] == [0.3, 0.3, 0.6, 0.6]
    assert [c["protocol"] for c in cyc] == ["P2"] * 4
    pieces = res.analysis.info["pieces"]
    z0 = [p["contact"]["z0"] for p in pieces if p["analysed"]]
    step = cfg.motion.indent_speed * cfg.motion.sample_interval
    surface = cfg.simulation.surface + 0.02 * 0.3 * 0.1
    assert surface - step - 1e-9 <= z0[0] <= surface
    # at 0.6 the surface rose by 0.6 mm but keeps the dent of the first P2 (no erase): the
    # analysis' zero is again the rig's first contact there (its threshold is lower: earlier)
    rig = [z["z0"] for z in res.zeros]
    assert rig[1] - rig[0] == pytest.approx(z0[1] - z0[0], abs=2 * step)
    assert all(r - 1e-9 <= z <= r + 3 * step for r, z in zip(rig, z0)), (rig, z0)


# ------------------------------------------------------------------ faults
def _park_reached(bench, cfg):
    return bench.stages["indenter"].true_position() == pytest.approx(cfg.motion.park, abs=1e-9)


def test_instrument_that_stops_answering(tmp_path):
    cfg = config(P2_STEPS, multimeters={"indenter": {"address": "GPIB0::16::INSTR",
                                                     "timeout": 0.05}})
    bench = open_bench(cfg)
    bench.meters["indenter"].stop_answering(after=1500)      # during the second cycle
    res = run_rig(cfg, tmp_path / "run", bench=bench)
    bench.close()
    assert res.code == 1 and res.fault.kind == "instrument"
    assert "timeout" in str(res.fault) and "indenter multimeter" in str(res.fault)
    assert res.retracted and _park_reached(bench, cfg)
    assert bench.stages["plate"].moves[-1] == ("stop",)
    rec = read_record(res.record, cfg.calibration.columns)
    assert len(rec.time) == res.samples == 1500               # every reading before the fault
    assert res.analysis is not None and len(res.analysis.cycles) >= 1
    assert (tmp_path / "run" / "summary.json").is_file()
    assert "stopped: timeout" in json.loads((tmp_path / "run" / "rig.json").read_text())["status"]


def test_force_limit_breach(tmp_path):
    cfg = config(P2_STEPS, limits={"force": 0.12})
    bench = open_bench(cfg)
    res = run_rig(cfg, tmp_path / "run", bench=bench)
    bench.close()
    assert res.code == 1 and res.fault.kind == "limit" and "force limit" in str(res.fault)
    assert res.retracted and _park_reached(bench, cfg)
    rec = read_record(res.record, cfg.calibration.columns)
    F = cfg.calibration.sensors.indenter.force(rec.indenter_voltage)
    k = int(np.argmax(F > 0.12))                        # the breach is recorded ...
    assert F[k] > 0.12 and np.all(F[:k] <= 0.12)
    up = rec.indenter[k:]                               # ... then the retract, recorded too
    assert np.all(np.diff(up) >= 0) and up[-1] == pytest.approx(cfg.motion.park, abs=1e-6)
    assert len(rec.time) == res.samples
    cyc = json.loads((tmp_path / "run" / "summary.json").read_text())["cycles"]
    assert len(cyc) == 3 and cyc[-1]["F_max"] > 0.12    # two whole cycles and the broken one


def test_cli_limit_breach_and_ctrl_c(tmp_path, monkeypatch):
    text = EXAMPLE.replace("force = 0.5 ", "force = 0.12")
    (tmp_path / "lim.toml").write_text(text)
    r = CliRunner().invoke(app, ["rig", "run", str(tmp_path / "lim.toml"), "--out",
                                 str(tmp_path / "lim")])
    assert r.exit_code == 1
    err = [ln for ln in r.output.splitlines() if ln.startswith("error:")]
    assert len(err) == 1 and "force limit" in err[0] and "retracted" in err[0], r.output
    # Ctrl-C during the compression: exit 130, the indenter parked, the samples kept
    calls = {"n": 0}
    sleep = SimClock.sleep

    def interrupting(self, dt):
        calls["n"] += 1
        if calls["n"] == 200:
            raise KeyboardInterrupt
        sleep(self, dt)

    monkeypatch.setattr(SimClock, "sleep", interrupting)
    (tmp_path / "ex.toml").write_text(EXAMPLE)
    r = CliRunner().invoke(app, ["rig", "run", str(tmp_path / "ex.toml"), "--out",
                                 str(tmp_path / "int")])
    assert r.exit_code == 130, r.output
    assert "interrupted (Ctrl-C)" in r.output
    info = json.loads((tmp_path / "int" / "rig.json").read_text())
    assert info["retracted"] and info["samples"] >= 199
    assert info["analysis_error"]                     # nothing indented yet: record only
    assert len(read_record(tmp_path / "int" / "rig_record.csv").time) == info["samples"]


def test_check_reports_an_instrument_that_does_not_answer(tmp_path):
    """The hardware path (addresses opened through pyvisa, here the @sim models) with the plate
    multimeter at the silent address: check names it and exits 1, having moved nothing."""
    text = EXAMPLE.replace('backend = "simulated"', 'backend = "hardware"')
    text = text.replace('address = "GPIB0::16::INSTR"',
                        f'address = "GPIB0::16::INSTR"\nvisa_library = "{sim_library()}"')
    text = text.replace('address = "GPIB0::17::INSTR"', 'address = "GPIB0::30::INSTR"\n'
                        f'visa_library = "{sim_library()}"\ntimeout = 0.05')
    (tmp_path / "hw.toml").write_text(text)
    r = CliRunner().invoke(app, ["rig", "check", str(tmp_path / "hw.toml")])
    assert r.exit_code == 1, r.output
    lines = r.output.splitlines()
    assert "MODEL 2010" in lines[0]
    assert "FAILED" in lines[1] and "plate multimeter (GPIB0::30::INSTR)" in lines[1]
    assert lines[-1].startswith("error: 1 instrument(s)") and "plate multimeter" in lines[-1]


def test_travel_limit_checked_before_anything_moves(tmp_path):
    cfg = config([{"type": "compress", "gamma": 0.85}])      # plate to 85 mm > 80 mm
    bench = open_bench(cfg)
    with pytest.raises(InputError, match=r"steps\[0\].*travel"):
        run_rig(cfg, tmp_path / "run", bench=bench)
    bench.close()
    assert not (tmp_path / "run").exists()
    assert all(not st.moves for st in bench.stages.values())


def test_target_outside_travel_is_not_commanded(tmp_path):
    """The indenter's targets follow from the zero found during the run: the one below the
    travel (cycle 4, 4 mm deep) is refused before it is sent, and the run stops safely."""
    cfg = config(P2_STEPS, stages={"indenter": {"driver": "simulated", "travel": [0.0165, 0.03],
                                                "position": PARK}},
                 motion={"search": 0.005})
    bench = open_bench(cfg)
    res = run_rig(cfg, tmp_path / "run", bench=bench)
    bench.close()
    assert res.fault.kind == "limit" and "not commanded" in str(res.fault)
    moves = [c for c in bench.stages["indenter"].moves if c[0] == "move"]
    assert all(c[1] >= 0.0165 for c in moves) and res.retracted
    assert len(json.loads((tmp_path / "run" / "summary.json").read_text())["cycles"]) == 3


# ------------------------------------------------------------------ CLI: init, check, run (P1)
def test_cli_init_check_and_p1_run(tmp_path, monkeypatch):
    runner = CliRunner()
    path = tmp_path / "rig.toml"
    assert runner.invoke(app, ["rig", "init", str(path)]).exit_code == 0
    assert tomllib.loads(path.read_text())["backend"] == "simulated"
    opened = []
    import spongemem.rig.bench as bench_mod
    real_open = bench_mod.open_bench
    monkeypatch.setattr(bench_mod, "open_bench",
                        lambda cfg: opened.append(real_open(cfg)) or opened[-1])
    r = runner.invoke(app, ["rig", "check", str(path)])
    assert r.exit_code == 0, r.output
    assert r.output.count("MODEL 2010") == 2 and "nothing was moved" in r.output
    assert "at 22.0000 mm" in r.output
    assert all(not st.moves for st in opened[0].stages.values())      # no move, stop, enable
    # P1 at one strain: erase and re-compress before each of the two cycles
    text = path.read_text().replace('type = "p2"\nI_c = [1e-3, 2e-3, 3e-3, 4e-3]',
                                    'type = "p1"\ngamma = 0.6\nI_c = [1e-3, 2e-3]')
    path.write_text(text)
    r = runner.invoke(app, ["rig", "run", str(path), "--out", str(tmp_path / "p1")])
    assert r.exit_code == 0, r.output
    out = tmp_path / "p1"
    s = json.loads((out / "summary.json").read_text())
    assert [c["protocol"] for c in s["cycles"]] == ["P1", "P1"]
    assert [round(c["gamma"], 6) for c in s["cycles"]] == [0.6, 0.6]
    # P1 erases: the second cycle starts from the virgin loading curve, so both show the
    # same force at the same depth (P2 would load the second one from its first dent)
    run = load_run(out)
    F_half = []
    for c in range(2):
        a, b = int(run["cycles"]["first_record"][c]), int(run["cycles"]["last_record"][c])
        d, f = run["series"]["depth"][a:b + 1, 0], run["series"]["indenter_force"][a:b + 1, 0, 1]
        j = int(np.argmax(d))
        F_half.append(np.interp(0.5e-3, d[:j + 1], f[:j + 1]))
    assert F_half[1] == pytest.approx(F_half[0], rel=0.01)
    for name in ("report.md", "plots/force_loops.png", "rig_record.csv", "calibration.toml"):
        assert (out / name).is_file(), name
    zeros = json.loads((out / "rig.json").read_text())["zeros"]
    assert len(zeros) == 2 and math.isclose(zeros[0]["z0"], zeros[1]["z0"], abs_tol=1e-9)
    # the shipped P2 example ends with a release after its cycles: `spongemem analyse` reads
    # that record too (the plate move while the indenter is parked belongs to no cycle)
    r = runner.invoke(app, ["rig", "init", str(tmp_path / "p2.toml")])
    r = runner.invoke(app, ["rig", "run", str(tmp_path / "p2.toml"), "--out", str(tmp_path / "p2")])
    assert r.exit_code == 0, r.output
    r = runner.invoke(app, ["analyse", str(tmp_path / "p2" / "rig_record.csv"), "--calibration",
                            str(tmp_path / "p2" / "calibration.toml"), "--out", str(tmp_path / "a")])
    assert r.exit_code == 0, r.output
    a = json.loads((tmp_path / "a" / "summary.json").read_text())["cycles"]
    b = json.loads((tmp_path / "p2" / "summary.json").read_text())["cycles"]
    assert [c["I_c"] for c in a] == pytest.approx([c["I_c"] for c in b], rel=1e-9)
    assert [c["dissipated_energy"] for c in a] == pytest.approx(
        [c["dissipated_energy"] for c in b], rel=1e-6)
    again = runner.invoke(app, ["rig", "run", str(path), "--out", str(out)])
    assert again.exit_code == 2 and "not empty" in again.output
