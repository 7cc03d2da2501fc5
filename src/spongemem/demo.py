"""The embedded default run of ``spongemem demo``: the paper's experiment in one command.

On a 2D honeycomb: compress to an elastic strain and run P2; release; compress to a plastic
strain and run P2; release and re-compress (the erase check) and indent once more; then from
the pristine network the same plastic P2 with mu = 0 (friction is the cause).
"""
from __future__ import annotations

from spongemem.protocol.config import RunConfig, parse_config

L = 5e-4      # rod length, m
R = 1e-4      # rod radius, m (r/l = 0.2: struts thick enough to touch once buckled)
ELASTIC, PLASTIC = 0.1, 0.6


def demo_dict(quick: bool = False) -> dict:
    """The demo config as a plain dict (SI units)."""
    nx, ny = (6, 4) if quick else (10, 5)
    depths = [L, 2 * L, 3 * L]
    p2 = {"type": "p2", "I_c": depths}
    return {
        "name": "demo-quick" if quick else "demo",
        "network": {"kind": "honeycomb", "nx": nx, "ny": ny, "l": L, "r": R, "segments": 4,
                    "perturbation": 0.05, "seed": 1},
        "contact": {"mu": 0.5},
        "indenters": [{"name": "indenter", "shape": "flat", "width": 4 * L}],
        "solver": {"mode": "rate", "inertial_number": 0.02},
        "output": {"samples_per_rod": 4, "snapshots": True},
        "steps": [
            {"type": "compress", "gamma": ELASTIC}, p2, {"type": "release"},
            {"type": "compress", "gamma": PLASTIC}, p2, {"type": "release"},
            {"type": "compress", "gamma": PLASTIC}, {"type": "indent", "depth": 2 * L},
            {"type": "withdraw"},
            {"type": "reset"}, {"type": "friction", "mu": 0.0},
            {"type": "compress", "gamma": PLASTIC}, p2,
        ],
    }


def demo_config(quick: bool = False) -> RunConfig:
    """The validated demo config."""
    return parse_config(demo_dict(quick))
