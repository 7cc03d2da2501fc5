"""Measured rig data: SYNTHETIC records (reduced model + known calibration + sensor noise and
drift) written as plain CSV and as PyMeasure results, analysed back; and bad data rejected with
exit 2, the row/column named and no output directory left.

Tolerances (derived from the synthetic truth, not tuned):

* depth zero: contact is the first sample with F_ind > b + 5 s_b, so the zero is late by the
  true depth ``e0`` at which ``F_true + noise + drift`` first passes that threshold.  Noise below
  -4 sigma is practically excluded (6e-5 per sample), so ``0 <= e0 <= I*`` with ``I*`` the first
  depth where ``F_true > 5 s_b + 4 sigma + 2 drift_max`` plus one sample step.  Measured depths
  are the true ones minus ``e0``: ``|I_c - I_c_true| <= I*``.
* I_d (first F <= 0 on withdrawal): early when noise pulls F below 0 while ``F_true < 4 sigma +
  drift`` (a band of width ``w`` on the unloading branch, read off the truth), late where the
  contact-only model's F_true is exactly 0 and noise + drift stay > 0: each sample there ends
  the wait with probability ``p >= Phi(-drift_max / sigma)``, so more than ``N`` samples late has
  probability ``(1 - p)^N``; N is taken for 1e-6.  ``|I_d - I_d_true| <= I* + w + N step``
  per cycle (loose: the wait is geometric), and the mean over the K cycles within
  ``I* + w + ((1-p)/p + 4 sqrt(1-p)/(p sqrt K)) step`` (mean + 4 sd of the geometric wait).
* dissipated energy: the zero shift translates the loop (no change of area); white noise adds
  a random sum of ``sigma * step`` terms, within ``5 sigma step sqrt(n)`` for an n-sample cycle.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import norm
from typer.testing import CliRunner

from spongemem.cli import app
from spongemem.data import analyse_file
from spongemem.data.output import write_run
from spongemem.data.synthetic import synthetic_record, write_synthetic
from spongemem.results.rundir import load_run

STEP = 5e-5


@pytest.fixture(scope="module")
def rec():
    return synthetic_record(step=STEP, seed=3)


@pytest.fixture(scope="module")
def files(rec, tmp_path_factory):
    d = tmp_path_factory.mktemp("syn")
    return {fmt: write_synthetic(d / fmt, fmt, rec=rec) for fmt in ("csv", "pymeasure")}


def tolerances(rec, baseline_sigma) -> dict:
    """Noise-limited bounds on I_c and I_d errors (m); see the module docstring."""
    tr, nz = rec["truth"], rec["noise"]["indenter"]
    sig, dr = nz["sigma"], nz["drift"]
    d, F = tr["depth"], tr["F_ind"]
    over = np.nonzero(F > 5 * baseline_sigma + 4 * sig + 2 * dr)[0][0]   # on virgin loading
    I_star = float(d[over]) + STEP
    # longest run of unloading samples with 0 < F_true < 4 sigma + drift (early crossings)
    m = (F > 0) & (F < 4 * sig + dr) & (np.diff(d, prepend=d[0]) < 0)
    runs = np.diff(np.flatnonzero(np.diff(np.r_[0, m.astype(int), 0])))[::2]
    w = STEP * (1 + (int(runs.max()) if runs.size else 0))
    p = norm.cdf(-dr / sig)
    n_late = math.ceil(math.log(1e-6) / math.log(1 - p))
    # mean lateness over K cycles: geometric mean (1-p)/p samples, sd sqrt(1-p)/p/sqrt(K)
    K = len(tr["cycles"])
    n_mean = (1 - p) / p + 4 * math.sqrt(1 - p) / p / math.sqrt(K)
    return {"I_c": I_star, "I_d": I_star + w + n_late * STEP,
            "I_d_mean": I_star + w + n_mean * STEP}


@pytest.mark.parametrize("fmt", ["csv", "pymeasure"])
def test_round_trip(rec, files, fmt, tmp_path):
    data, cal = files[fmt]
    record, cfg, an = analyse_file(data, cal, "auto")
    assert record.format == fmt and record.synthetic
    assert an.info["L0"] == pytest.approx(rec["L0"])          # pymeasure: from 'Sample width'
    truth = rec["truth"]["cycles"]
    assert len(an.cycles) == len(truth)
    tol = tolerances(rec, an.info["contact"]["baseline_sigma"])
    sig = rec["noise"]["indenter"]["sigma"]
    for c, t in zip(an.cycles, truth):
        assert abs(c["I_c"] - t["I_c"]) <= tol["I_c"], (c, t, tol)
        assert abs(c["I_d_force"] - t["I_d_force"]) <= tol["I_d"], (c, t, tol)
        n = c["last"] - c["first"] + 1
        assert abs(c["dissipated_energy"] - t["dissipated_energy"]) <= 5 * sig * STEP * n ** 0.5
    mean_err = np.mean([abs(c["I_d_force"] - t["I_d_force"]) for c, t in zip(an.cycles, truth)])
    assert mean_err <= tol["I_d_mean"], (mean_err, tol)
    assert an.cycles[0]["protocol"] == "P2"
    # the estimated zero uncertainty covers the actual bias
    bias = rec["truth"]["cycles"][-1]["I_c"] - an.cycles[-1]["I_c"]
    assert 0 <= bias <= an.info["zero_uncertainty"] + STEP
    # compression segment: the stand-in curve has gamma_c = 0.1
    assert an.compression["gamma_c"] == pytest.approx(0.1, abs=0.02)
    out = write_run(an, record, cfg, tmp_path / "run")
    run = load_run(out)
    s = run["summary"]
    assert s["config"]["synthetic"] is True and s["config"]["name"].startswith("SYNTHETIC")
    assert [c["I_d_surface"] for c in s["cycles"]] == [None] * len(truth)
    assert all(c["D"] is None and c["mu"] is None for c in s["cycles"])
    ser = run["series"]
    # calibration-applied forces, exactly (to the 10 digits written)
    cal_i, cal_p = rec["calibration"]["indenter"], rec["calibration"]["plate"]
    V = rec["data"]["indenter_voltage"]
    np.testing.assert_allclose(ser["indenter_force"][:, 0, 1], cal_i["gain"] * (V - cal_i["offset"]),
                               rtol=0, atol=1e-8)
    np.testing.assert_allclose(ser["plate_force"][:, 1, 0],
                               cal_p["gain"] * (rec["data"]["plate_voltage"] - cal_p["offset"]),
                               rtol=0, atol=1e-7)
    # ... and they are the model's forces within the noise (5 sigma) and drift
    err = np.abs(ser["indenter_force"][:, 0, 1] - rec["truth"]["F_ind"])
    assert err.max() <= 5 * sig + rec["noise"]["indenter"]["drift"] + 1e-6
    np.testing.assert_allclose(ser["gamma"], rec["truth"]["gamma"], atol=1e-6)
    assert np.all(np.isnan(ser["profile"])) and np.all(np.isnan(ser["energy"]))


def test_indenter_axis_down_and_smoothing(rec, tmp_path):
    d = dict(rec, data=dict(rec["data"], indenter=-rec["data"]["indenter"]))
    data, cal = write_synthetic(tmp_path, "csv", rec=d)
    _, _, an_up = analyse_file(*write_synthetic(tmp_path / "up", "csv", rec=rec))
    _, _, an = analyse_file(data, cal, "csv", {"geometry": {"indenter_axis": "down"}})
    assert [c["I_c"] for c in an.cycles] == pytest.approx([c["I_c"] for c in an_up.cycles])
    _, _, sm = analyse_file(data, cal, "csv", {"geometry": {"indenter_axis": "down"},
                                               "processing": {"smooth": 7}})
    assert len(sm.cycles) == len(an.cycles)
    assert np.std(np.diff(sm.force[:150])) < np.std(np.diff(an.force[:150]))


def test_cli_end_to_end(files, tmp_path):
    data, cal = files["csv"]
    out = tmp_path / "run"
    r = CliRunner().invoke(app, ["analyse", str(data), "--calibration", str(cal), "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert (out / "summary.json").is_file() and (out / "report.md").is_file()
    assert (out / "plots" / "force_loops.png").is_file()
    assert "SYNTHETIC" in (out / "report.md").read_text()
    again = CliRunner().invoke(app, ["analyse", str(data), "--calibration", str(cal), "--out", str(out)])
    assert again.exit_code == 2 and "not empty" in again.output


def test_fit_a_rig_record_directly(files, tmp_path):
    """`spongemem fit RECORD --calibration CAL` analyses the record into a run directory and
    fits it (the same k and mu f as fitting that run directory); without --calibration: exit 2."""
    import json
    data, cal = files["csv"]
    out = tmp_path / "rec-run"
    r = CliRunner().invoke(app, ["fit", str(data), "--calibration", str(cal), "--out", str(out),
                                 "--model", "block"])
    assert r.exit_code == 0, r.output
    direct = json.loads((out / "fit_block.json").read_text())["fitted"]
    r = CliRunner().invoke(app, ["fit", str(out), "--model", "block"])
    assert r.exit_code == 0, r.output
    again = json.loads((out / "fit_block.json").read_text())["fitted"]
    assert direct["k"]["value"] == again["k"]["value"] > 0
    bad = CliRunner().invoke(app, ["fit", str(data), "--model", "block"])
    assert bad.exit_code == 2 and "--calibration" in bad.output


def _lines(path):
    return path.read_text().split("\n")


def _bad(tmp_path, files, edit, cal_text=None, fmt="csv"):
    """Apply ``edit`` to the CSV lines, run the CLI; return (exit code, output, out exists)."""
    data, cal = files[fmt]
    lines = _lines(data)
    text = edit(lines)
    bad = tmp_path / "bad.csv"
    bad.write_text(text)
    if cal_text is not None:
        cal = tmp_path / "cal.toml"
        cal.write_text(cal_text)
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["analyse", str(bad), "--calibration", str(cal), "--out", str(out)])
    return r.exit_code, r.output, out.exists()


def _set(lines, ln, col, value):
    """Replace the value of column ``col`` on file line ``ln`` (1-based)."""
    f = lines[ln - 1].split(",")
    f[col] = value
    lines[ln - 1] = ",".join(f)
    return "\n".join(lines)


# the CSV: line 1 is the SYNTHETIC comment, line 2 the header, data from line 3
HEADER_LINE = 2
CASES = {
    "missing column": (lambda L: "\n".join(",".join(x.split(",")[:4]) if not x.startswith("#") else x
                                           for x in L), ["column 'Indenter voltage'", "missing"]),
    "time not increasing": (lambda L: _set(L, 60, 0, L[57].split(",")[0]), ["line 60", "time"]),
    "NaN value": (lambda L: _set(L, 100, 4, "nan"), ["line 100", "column 'Indenter voltage (V)'"]),
    "empty value": (lambda L: _set(L, 101, 1, ""), ["line 101", "column 'Plate position (mm)'"]),
    "not a number": (lambda L: _set(L, 102, 2, "1.2.3"), ["line 102", "not a number"]),
    "cut off mid-line": (lambda L: "\n".join(L[:-1])[:-7], ["line", "cut off"]),
    "short row": (lambda L: "\n".join(L[:199] + [",".join(L[199].split(",")[:3])] + L[200:]),
                  ["line 200", "fields"]),
    "wrong unit": (lambda L: "\n".join(L[:1] + [L[1].replace("Plate position (mm)", "Plate position (V)")]
                                       + L[2:]), ["column 'Plate position (V)'", "unit 'V'"]),
    "unknown unit": (lambda L: "\n".join(L[:1] + [L[1].replace("Time (s)", "Time (fortnight)")] + L[2:]),
                     ["column 'Time (fortnight)'", "unknown unit"]),
}


@pytest.mark.parametrize("case", list(CASES))
def test_bad_data(case, files, tmp_path):
    edit, words = CASES[case]
    code, output, exists = _bad(tmp_path, files, edit)
    assert code == 2, output
    assert not exists
    msg = output.strip()
    assert msg.count("\n") == 0 and msg.startswith("error:"), msg      # one line, no traceback
    for w in words:
        assert w in msg, msg


def test_bad_calibration(files, tmp_path):
    base = files["csv"][1].read_text()
    for text, words in ((base + "gian = 2\n", ["unknown key"]),
                        (base.replace("gain = 0.5", "gain = 0.0"), ["sensors.indenter.gain"]),
                        (base.replace("[sensors.plate]", "[sensors.plat]"), ["sensors"])):
        code, output, exists = _bad(tmp_path, files, lambda L: "\n".join(L), cal_text=text)
        assert code == 2 and not exists, output
        for w in words:
            assert w in output, output
    # L0 nowhere (no [geometry] L0, plain CSV has no parameters)
    code, output, exists = _bad(tmp_path, files, lambda L: "\n".join(L),
                                cal_text=base.replace("L0 = 0.1  # m\n", ""))
    assert code == 2 and "L0" in output and not exists
