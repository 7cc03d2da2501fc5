"""The paper's claims on a small network (the demo shows them on the default one).

A honeycomb of thick struts (r/l = 0.2) under a flat punch, P2 cycles to I_c = l and 2 l:
1. elastic state (gamma = 0.1, mu = 0.5): I_d (surface) / I_c <= 0.03 for every cycle;
2. plastic state (gamma = 0.6, mu = 0.5): I_d (surface) / I_c >= 0.1 for every cycle;
3. friction is the cause: the same plastic P2 from the pristine network with mu = 0 gives
   I_d (surface) / I_c <= 0.03 and at most a quarter of the mu = 0.5 value.
"""
import pytest

from spongemem.protocol import parse_config, run_config

L = 5e-4
NET = {"kind": "honeycomb", "nx": NX, "ny": NY, "l": L, "r": 1e-4, "segments": 4, "seed": 1} \
    if False else None


def _run(tmp_path, name, gamma, mu, nx, ny, width):
    cfg = parse_config({
        "name": name,
        "network": {"kind": "honeycomb", "nx": nx, "ny": ny, "l": L, "r": 1e-4, "segments": 4,
                    "seed": 1},
        "contact": {"mu": mu},
        "indenters": [{"shape": "flat", "width": width}],
        "solver": {"inertial_number": 0.02},
        "output": {"samples_per_rod": 2, "snapshots": False},
        "steps": [{"type": "compress", "gamma": gamma}, {"type": "p2", "I_c": [L, 2 * L]}]})
    s = run_config(cfg, tmp_path / name)
    return [c["I_d_surface"] / c["I_c"] for c in s["cycles"]]
