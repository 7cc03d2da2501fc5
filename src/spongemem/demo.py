"""The embedded default run of ``spongemem demo``: the paper's experiment in one command.

On a 2D honeycomb: compress to an elastic strain and run P2; release; compress to a plastic
strain and run P2; release and re-compress (the erase check) and indent once more; then from
the pristine network the same plastic P2 with rod-rod mu = 0 (friction is the cause; the
plates, floor and punch keep mu = 0.5, since with frictionless plates the whole sample slides
and re-buckles under the punch, which is a different experiment).
"""
from __future__ import annotations

from spongemem.protocol.config import RunConfig, parse_config

L = 5e-4      # rod length, m
R = 8e-5      # rod radius, m (r/l = 0.16: struts thick enough to touch once buckled)
ELASTIC, PLASTIC = 0.1, 0.6


def demo_dict(quick: bool = False) -> dict:
    """The demo config as a plain dict (SI units)."""
    nx, ny = (6, 4) if quick else (10, 5)
    p2 = {"type": "p2", "I_c": [2 * L, 2.5 * L, 3 * L]}
    p2_short = {"type": "p2", "I_c": [2 * L, 3 * L]}
    return {
        "name": "demo-quick" if quick else "demo",
        "network": {"kind": "honeycomb", "nx": nx, "ny": ny, "l": L, "r": R, "segments": 4,
                    "perturbation": 0.05, "seed": 1},
        "contact": {"mu": 0.5},
        "indenters": [{"name": "indenter", "shape": "flat", "width": 4 * L}],
        "solver": {"mode": "rate", "inertial_number": 0.05, "max_iter": 10_000},
        "output": {"samples_per_rod": 8, "snapshots": True},
        "steps": [
            {"type": "compress", "gamma": ELASTIC}, p2_short, {"type": "release"},
            {"type": "compress", "gamma": PLASTIC}, p2, {"type": "release"},
            {"type": "compress", "gamma": PLASTIC}, {"type": "indent", "depth": 2 * L},
            {"type": "withdraw"},
            # the control: rod-rod friction off, plates, floor and punch unchanged
            {"type": "reset"}, {"type": "friction", "mu": 0.0, "bodies": False},
            {"type": "compress", "gamma": PLASTIC}, p2_short,
        ],
    }


def demo_config(quick: bool = False) -> RunConfig:
    """The validated demo config."""
    return parse_config(demo_dict(quick))
