"""Network builders, files and bad input."""
import math

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

import spongemem as sm
from spongemem.cli import app
from spongemem.engine import Contact, Indenter, Simulation


@pytest.mark.parametrize("orientation", ["x", "y"])
def test_honeycomb_geometry(orientation):
    l, r = 5e-4, 5e-5
    net = sm.honeycomb(8, 6, l=l, r=r, segments=4, orientation=orientation)
    L = net.rod_lengths()
    full = L > 0.99 * l
    assert np.allclose(L[full], l, rtol=1e-9)
    # clipped rods only at the boundary, all within the sample and one radius inside
    assert net.nodes[:, 0].min() >= r - 1e-12 and net.nodes[:, 0].max() <= net.width - r + 1e-12
    assert net.nodes[:, 1].min() >= r - 1e-12 and net.nodes[:, 1].max() <= net.height - r + 1e-12
    # interior junctions join three rods at 120 degrees
    deg = np.diff(net.junction_ptr)
    assert set(deg.tolist()) <= {2, 3} and (deg == 3).mean() > 0.8
    for angs in net.junction_rest_angles():
        if len(angs) == 3:
            gaps = np.diff(np.sort(np.mod(angs, 2 * math.pi)))
            assert np.allclose(np.sort(np.r_[gaps, 2 * math.pi - gaps.sum()]), 2 * math.pi / 3)
    # one rod family along the named axis
    seg = net.segments()
    d = net.nodes[seg[:, 1]] - net.nodes[seg[:, 0]]
    ax = 0 if orientation == "x" else 1
    assert np.sum(np.abs(d[:, 1 - ax]) < 1e-12 * l) > 0.25 * len(seg)
    assert np.all(np.diff(net.rod_ptr) - 1 >= 1)


@pytest.mark.parametrize("orientation", ["x", "y"])
def test_reentrant_geometry(orientation):
    """Walls of 2 l and inclined walls of l; every interior junction joins one wall and two
    inclined walls, each 60 degrees from the wall (the re-entrant angle 30 degrees from the
    cross axis), and the two inclined walls 240 degrees apart around the cell's outside."""
    l, r = 5e-4, 5e-5
    net = sm.reentrant(8, 6, l=l, r=r, segments=4, orientation=orientation)
    ref = sm.honeycomb(8, 6, l=l, r=r, segments=4, orientation=orientation)
    assert math.isclose(net.width, ref.width) and math.isclose(net.height, ref.height)
    L = net.rod_lengths()
    seg = net.segments()
    d = net.nodes[seg[:, 1]] - net.nodes[seg[:, 0]]
    ax = 0 if orientation == "x" else 1
    along = np.abs(d[:, 1 - ax]) < 1e-12 * l           # segments of the walls
    wall = np.zeros(net.n_rods, bool)
    wall[net.segment_rod()[along]] = True
    assert np.allclose(L[wall & (L > 1.99 * l)], 2 * l, rtol=1e-9)
    assert np.allclose(L[~wall & (L > 0.99 * l)], l, rtol=1e-9)
    assert (L[wall] > 1.99 * l).sum() > 0.3 * wall.sum()
    assert np.all(np.diff(net.rod_ptr) - 1 == np.maximum(1, np.round(4 * L / l)))
    assert net.nodes[:, 0].min() >= r - 1e-12 and net.nodes[:, 0].max() <= net.width - r + 1e-12
    assert net.nodes[:, 1].min() >= r - 1e-12 and net.nodes[:, 1].max() <= net.height - r + 1e-12
    three = 0
    for angs in net.junction_rest_angles():
        if len(angs) == 3:
            three += 1
            gaps = np.diff(np.sort(np.mod(angs, 2 * math.pi)))
            gaps = np.sort(np.r_[gaps, 2 * math.pi - gaps.sum()])
            assert np.allclose(gaps, np.radians([60, 60, 240])), np.degrees(gaps)
    assert three > 0.8 * net.n_junctions


def test_voronoi_seeded_and_polydisperse():
    a = sm.voronoi(1e-2, 5e-3, disorder=0.6, radius_spread=0.2, seed=4)
    b = sm.voronoi(1e-2, 5e-3, disorder=0.6, radius_spread=0.2, seed=4)
    c = sm.voronoi(1e-2, 5e-3, disorder=0.6, radius_spread=0.2, seed=5)
    np.testing.assert_array_equal(a.nodes, b.nodes)
    assert a.nodes.shape != c.nodes.shape or not np.allclose(a.nodes, c.nodes)
    L = a.rod_lengths()
    inner = L > 0.25 * 5e-4
    assert 0.7 < L[inner].mean() / 5e-4 < 1.3
    assert 0.15 < L[inner].std() / L[inner].mean() < 0.6
    cv = a.rod_radius.std() / a.rod_radius.mean()
    assert 0.1 < cv < 0.3
    assert abs(a.rod_radius.mean() / 5e-5 - 1) < 0.1
    regular = sm.voronoi(1e-2, 5e-3, disorder=0.0, radius_spread=0.0)
    Lr = regular.rod_lengths()
    assert np.allclose(Lr[Lr > 0.99 * 5e-4], 5e-4, rtol=1e-6)


def test_network_file_round_trip(tmp_path):
    net = sm.voronoi(6e-3, 4e-3, seed=2)
    with h5py.File(tmp_path / "n.h5", "w") as f:
        net.write(f.create_group("network"))
    with h5py.File(tmp_path / "n.h5", "r") as f:
        back = sm.Network.read(f["network"])
        assert f["network/nodes"].attrs["units"] == "m"
    for name in sm.Network._ARRAYS:
        np.testing.assert_array_equal(getattr(net, name), getattr(back, name))
    assert (back.width, back.height, back.thickness) == (net.width, net.height, net.thickness)


@pytest.mark.parametrize("call, field", [
    (lambda: sm.honeycomb(4, 4, l=1e-3, r=6e-4), "radius"),
    (lambda: sm.honeycomb(4, 4, segments=0), "segments"),
    (lambda: sm.Material(E=0.0), "E"),
    (lambda: sm.Material(E=1e6, nu=0.7), "nu"),
    (lambda: Contact(mu=-0.1), "contact.mu"),
    (lambda: Contact(mu=0.3, mu_k=0.5), "contact.mu_k"),
    (lambda: Simulation(sm.honeycomb(3, 2)).set_gamma(1.0), "gamma"),
    (lambda: Simulation(sm.honeycomb(3, 2), indenters=[Indenter(1.0, 1e-3, diameter=1e-3)]),
     "indenter.x"),
    (lambda: Indenter(1e-3, 1e-3, shape="round"), "indenter.diameter"),
    (lambda: sm.voronoi(1e-2, 5e-3, disorder=2.0), "disorder"),
    (lambda: sm.reentrant(4, 4, aspect=1.0), "aspect"),
    (lambda: sm.reentrant(4, 4, angle_deg=0.0), "angle_deg"),
    (lambda: sm.reentrant(4, 4, orientation="z"), "orientation"),
])
def test_bad_input_names_the_field(call, field):
    with pytest.raises(sm.InputError) as err:
        call()
    assert str(err.value).startswith(field + ":"), str(err.value)


def test_cli_version_and_bad_input():
    run = CliRunner()
    res = run.invoke(app, ["--version"])
    assert res.exit_code == 0 and sm.__version__ in res.output
    for args, field in ((["run", "missing.toml", "--out", "x"], "config"),
                        (["plot", "/nonexistent-run"], "run_dir"),
                        (["demo", "--seed", "-1", "--out", "x"], "--seed")):
        res = run.invoke(app, args)
        assert res.exit_code == 2, res.output
        lines = [ln for ln in res.output.splitlines() if ln.strip()]
        assert len(lines) == 1 and lines[0].startswith(f"error: {field}:"), res.output
        assert "Traceback" not in res.output


def test_cli_geometry_error_found_when_the_run_builds_its_network(tmp_path):
    """A config that parses but whose network cannot be built (r >= l/2): the one-line error,
    exit code 2, no progress bar left above it and no run directory."""
    import re

    from spongemem.protocol.config import example_config
    text = re.sub(r"(?m)^r = .*$", "r = 0.0003", example_config(), count=1)
    (tmp_path / "bad.toml").write_text(text)
    res = CliRunner().invoke(app, ["run", str(tmp_path / "bad.toml"), "--out",
                                   str(tmp_path / "out")])
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: network.r:"), res.output
    assert not (tmp_path / "out").exists()
