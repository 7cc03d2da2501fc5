"""Config validation: unknown keys and out-of-range values are rejected with the field's path;
the CLI turns them into one-line errors with exit code 2."""
import subprocess
import sys

import pytest

from spongemem.errors import InputError
from spongemem.protocol.config import example_config, parse_config
from spongemem.protocol.steps import expand

BASE = {"steps": [{"type": "compress", "gamma": 0.6}]}


def _err(data):
    with pytest.raises(InputError) as e:
        parse_config(data)
    return str(e.value)


def test_defaults_and_example_parse():
    import tomllib
    cfg = parse_config(BASE)
    assert cfg.contact.mu == 0.5 and cfg.network.kind == "honeycomb"
    ex = parse_config(tomllib.loads(example_config()))
    assert [s.type for s in ex.steps] == ["compress", "p2", "release", "compress", "p2"]
    # its commented "other steps", uncommented, are valid steps too (with their options)
    text = example_config()
    head, other = text.split("# Other steps")
    lines = [ln[2:] for ln in other.splitlines()[1:] if ln.startswith("# ")]
    more = parse_config(tomllib.loads(head.replace("# rate = 2e-3", "rate = 2e-3")
                                      + "\n".join(lines)))
    assert [s.type for s in more.steps][5:] == ["indent", "hold", "withdraw", "p1", "repeat",
                                                "friction", "reset"]
    assert more.steps[5].x == 4e-3 and more.steps[4].rate == 2e-3


@pytest.mark.parametrize("data, field", [
    ({**BASE, "bogus": 1}, "bogus: unknown key"),
    ({"steps": [{"type": "compress", "gamma": 1.2}]}, "steps[0].gamma:"),
    ({"steps": [{"type": "compress", "gamma": 0.2, "speed": 3}]}, "steps[0].speed: unknown key"),
    ({"steps": [{"type": "p2", "I_c": [2e-3, 1e-3]}]}, "steps[0]:"),
    ({"steps": [{"type": "p2", "I_c": [-1e-3]}]}, "steps[0].I_c[0]:"),
    ({"steps": [{"type": "jump"}]}, "steps[0]:"),
    ({**BASE, "network": {"nx": 1}}, "network.nx:"),
    ({**BASE, "contact": {"mu": 0.3, "mu_k": 0.5}}, "contact:"),
    ({**BASE, "indenters": [{"name": "a"}, {"name": "a"}]}, "indenters:"),
    ({"steps": [{"type": "indent", "depth": 1e-3, "indenter": "nope"}]}, "unknown indenter"),
    ({"steps": [{"type": "repeat", "times": 2, "steps": [{"type": "hold", "time": -1}]}]},
     "steps[0].steps[0].time:"),
    ({**BASE, "solver": {"mode": "fast"}}, "solver.mode:"),
    ({**BASE, "steps": [{"type": "solver", "mode": "fast"}]}, "steps[0].mode:"),
    ({**BASE, "steps": [{"type": "solver", "mode": "quasistatic", "depth_increment": 0}]},
     "steps[0].depth_increment:"),
    ({**BASE, "steps": [{"type": "solver", "mode": "quasistatic", "plate_increment": -1e-5}]},
     "steps[0].plate_increment:"),
])
def test_bad_fields_are_named(data, field):
    assert field in _err(data)


@pytest.mark.parametrize("network, field", [
    ({"r": 3e-4}, "network.r: must be in (0, rod_length/2)"),
    ({"kind": "reentrant", "aspect": 0.9}, "network.aspect: must exceed"),
    ({"kind": "voronoi", "width": 1e-3}, "network.width: must be > 4 rod lengths"),
])
def test_geometry_the_builder_rejects_is_named_in_the_config(network, field):
    from spongemem.protocol.steps import build_network
    with pytest.raises(InputError) as e:
        build_network(parse_config({**BASE, "network": network}))
    assert str(e.value).startswith(field), str(e.value)


def test_depth_range_and_protocol_expansion():
    cfg = parse_config({"steps": [
        {"type": "p1", "gamma": 0.5, "I_c": {"start": 1e-3, "stop": 3e-3, "step": 1e-3}},
        {"type": "repeat", "times": 2, "steps": [{"type": "hold", "time": 1e-3}]}]})
    ops = expand(cfg)
    assert [o.kind for o in ops[:4]] == ["release", "compress", "indent", "withdraw"]
    assert [round(o.value * 1e3, 9) for o in ops if o.kind == "indent"] == [1.0, 2.0, 3.0]
    assert [o.kind for o in ops[-2:]] == ["hold", "hold"]


def test_cli_bad_config_is_one_line_exit_2(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text('[[steps]]\ntype = "compress"\ngamma = 2.0\n')
    r = subprocess.run([sys.executable, "-m", "spongemem.cli", "run", str(p), "--out",
                        str(tmp_path / "o")], capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0 and "steps[0].gamma" in r.stderr
    p.write_text("not toml [")
    r = subprocess.run([sys.executable, "-m", "spongemem.cli", "run", str(p), "--out",
                        str(tmp_path / "o")], capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.startswith("error: config:")


def test_cli_init_writes_a_valid_config(tmp_path):
    p = tmp_path / "ex.toml"
    r = subprocess.run([sys.executable, "-m", "spongemem.cli", "init", str(p)],
                       capture_output=True, text=True)
    assert r.returncode == 0 and p.is_file()
    from spongemem.protocol.config import load_config
    assert load_config(p).name == "p2-elastic-plastic"
    r = subprocess.run([sys.executable, "-m", "spongemem.cli", "init", str(p)],
                       capture_output=True, text=True)
    assert r.returncode == 2
    r = subprocess.run([sys.executable, "-m", "spongemem.cli", "init", "-"],
                       capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout == p.read_text()
    r = subprocess.run([sys.executable, "-m", "spongemem.cli", "init",
                        str(tmp_path / "no" / "such" / "dir" / "x.toml")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.startswith("error: path: cannot write")
    assert r.stderr.strip().count("\n") == 0


def test_cli_out_that_cannot_be_a_run_directory(tmp_path):
    """--out naming a file, or a directory that cannot be created: one line, exit 2, before
    anything runs."""
    p = tmp_path / "ex.toml"
    subprocess.run([sys.executable, "-m", "spongemem.cli", "init", str(p)], check=True,
                   capture_output=True)
    for out, msg in ((p, "exists and is not a directory"), (p / "sub", "cannot create")):
        r = subprocess.run([sys.executable, "-m", "spongemem.cli", "run", str(p), "--out",
                            str(out)], capture_output=True, text=True)
        assert r.returncode == 2, r.stderr
        assert r.stderr.startswith("error: --out:") and msg in r.stderr
        assert r.stderr.strip().count("\n") == 0
