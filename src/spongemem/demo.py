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


GEOMETRY_NOTE = """\
### Why this geometry

The demo uses a 10 x 5 honeycomb with one rod family vertical (`orientation = "y"`),
l = 0.5 mm, r/l = 0.16, 4 segments per rod, a 2 mm (4 l) flat punch. It was chosen from
single-seed probes of I_d(surface)/I_c at gamma = 0.6 (P2 to 1, 2, 3 l or 2, 3 l), rod-rod
mu = 0.5 vs 0 (plates, floor and indenter mu = 0.5). They were measured with the earlier
rod-rod contact rule, which took only the closest segment of a rod: its force flipped
direction in the crook of a bend, FIRE chattered there, and the frictionless controls kept
spurious dents. Since the fix (every segment with an interior closest point, and convex
corners once) the demo's frictionless control springs back (claim 3 holds on it); the table
is kept as the record of the choice:

| network | indenter | mu = 0.5 | mu = 0 |
|---|---|---|---|
| honeycomb y, r/l = 0.16, 10 x 5 | flat 4 l | 0.04, 0.37, 0.34 | 0.16, 0.11 |
| honeycomb y, r/l = 0.16, 6 x 4 | flat 3 l | 0.34, 0.37 | 0.30, 0.27 |
| honeycomb y, r/l = 0.16, 10 x 4 | flat 2 l | 0.17, 0.09 | 0.03, 0.02 |
| honeycomb y, r/l = 0.16, 10 x 5 | flat 2 l | 0.06, 0.17 | 0.30, 0.33 |
| honeycomb x, r/l = 0.10, 10 x 4 | round 3 l | 0.11, 0.07, 0.07 | 0.03, 0.01, 0.00 |
| honeycomb x, r/l = 0.16, 10 x 4 | round 3 l | 0.07, 0.04, 0.03 | 0.01, 0.01, 0.03 |
| Voronoi, r/l = 0.12, 10 x 6 | round 3 l | 0.02, 0.01, 0.06 | - |

Only the vertical-family honeycomb with thick struts kept dents of more than 0.1 I_c. At
gamma = 0.6 its struts are packed (rod area fraction 0.7-0.9 over the height) and buckled;
which stable configuration a cycle ends in changes with perturbations as small as the
recording interval, so single runs scatter by about 0.1 I_c: compare states over seeds
(`spongemem sweep ... --seeds N`)."""
