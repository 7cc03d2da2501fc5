"""The embedded default run of ``spongemem demo``: the paper's experiment in one command.

On a 2D honeycomb: compress to an elastic strain and run P2; release; compress to a plastic
strain and run P2; from the pristine network, quasi-statically, compress to the plastic strain,
indent, withdraw, release, re-compress and indent again (the erase check); P1 at the plastic
strain to 1 and 3 rod lengths (with the first plastic P2 cycle, the paper's loops of fig.
2c-d); the plastic P2 quasi-statically from the pristine network (the paper's slow
indentation: return-point memory); then from the pristine network the same plastic P2 with
rod-rod mu = 0 (friction is the cause; the plates, floor and punch keep mu = 0.5, since with
frictionless plates the whole sample slides and re-buckles under the punch, which is a
different experiment). Each ``reset`` starts a branch. Beside it ``spongemem demo`` runs the
wide sample of claim 7 (:func:`wide_dict`, 28 x 8 cells: the demo's sample is too narrow to
constrain the dent's decay length D) into the run directory's ``wide/``, the seven branches
in parallel (:mod:`spongemem.protocol.branches`).
"""
from __future__ import annotations

from spongemem.protocol.config import RunConfig, parse_config

L = 5e-4      # rod length, m
R = 8e-5      # rod radius, m (r/l = 0.16: struts thick enough to touch once buckled)
ELASTIC, PLASTIC = 0.1, 0.6
NAMES = ("demo", "demo-quick")      # the run names of the demo's configs (full, quick)


def demo_dict(quick: bool = False, seed: int = 1) -> dict:
    """The demo config as a plain dict (SI units); ``seed`` is the network seed."""
    nx, ny = (6, 4) if quick else (10, 5)
    p2 = {"type": "p2", "I_c": [2 * L, 2.5 * L, 3 * L]}
    p2_short = {"type": "p2", "I_c": [2 * L, 3 * L]}
    indent = {"type": "indent", "depth": 2 * L}
    # the paper's fig. 2c-d protocol, every indentation into the erased, re-compressed
    # sample; with the first plastic P2 cycle (the same protocol, to 2 l) the loops of claim 6
    p1 = {"type": "p1", "gamma": PLASTIC, "I_c": [1 * L, 3 * L]}
    # the erase check's punch moves in jumps of l/16: with the l/8 of the recording, two
    # loadings of the same packing (within 0.002 l) differed by 10 % RMS, with l/16 to l/64
    # by 0.7-1.4 % (see demo_notes.MOTION_NOTE)
    qs = {"type": "solver", "mode": "quasistatic", "depth_increment": L / 16}
    rate = {"type": "solver", "mode": "rate"}
    return {
        "name": NAMES[1] if quick else NAMES[0],
        "network": {"kind": "honeycomb", "nx": nx, "ny": ny, "l": L, "r": R, "segments": 4,
                    "perturbation": 0.05, "seed": seed},
        "contact": {"mu": 0.5},
        "indenters": [{"name": "indenter", "shape": "flat", "width": 4 * L}],
        "solver": {"mode": "rate", "inertial_number": 0.05, "max_iter": 10_000,
                   "plate_increment": R},
        "output": {"samples_per_rod": 8, "snapshots": True},
        "steps": [
            {"type": "compress", "gamma": ELASTIC}, p2_short, {"type": "release"},
            {"type": "compress", "gamma": PLASTIC}, p2,
            # the erase check, quasi-static (see demo_notes): compress, indent, withdraw,
            # release (at the rate: it only has to come back), re-compress, indent again
            {"type": "reset"}, qs, {"type": "compress", "gamma": PLASTIC}, indent,
            {"type": "withdraw"}, rate, {"type": "release"}, qs,
            {"type": "compress", "gamma": PLASTIC}, indent, {"type": "withdraw"}, rate,
            # dissipation against depth (claim 6), at the rate, after the erase check so that
            # its rate re-compressions are not the erase check's
            {"type": "reset"}, p1,
            # the paper's slow indentation: the plastic P2 again, quasi-statically (plates in
            # jumps of r, the punch in jumps of l/4, each relaxed): return-point memory
            # (claim 9), which the rate P2 above does not show (demo_notes.MOTION_NOTE)
            {"type": "reset"}, {**qs, "depth_increment": L / 4},
            {"type": "compress", "gamma": PLASTIC}, p2, rate,
            # the control: rod-rod friction off, plates, floor and punch unchanged
            {"type": "reset"}, {"type": "friction", "mu": 0.0, "bodies": False},
            {"type": "compress", "gamma": PLASTIC}, p2_short,
        ],
    }


# the wide sample on which the demo measures the dent's decay length D (claim 7): the demo's
# rods, punch and motion on 28 x 8 cells (L0 = 24.2 mm; at gamma = 0.6 the free surface
# beside the punch is 3.8 mm, 14-290 D in the localisation study), one cycle to 2 l in each
# state, each from the pristine network; written as its own run directory, WIDE, inside the
# demo's
WIDE, WIDE_CELLS = "wide", (28, 8)


def wide_dict(seed: int = 1, ny: int = WIDE_CELLS[1], gammas=(ELASTIC, PLASTIC)) -> dict:
    """The demo's wide-sample run (claim 7) as a plain dict (SI units): on WIDE_CELLS[0] x
    ``ny`` cells, from the pristine network at each of ``gammas``: compress, indent to 2 l,
    withdraw (the localisation study's cycles)."""
    d = demo_dict(seed=seed)
    d["name"] = "demo-wide"
    d["network"].update(nx=WIDE_CELLS[0], ny=ny)
    d["output"].update(samples_per_rod=4, snapshots=False)
    # one numba thread: its 2440 nodes would step in two chunks on two, whose sums round
    # differently, and the packing follows the last bits (the demo's own network is one
    # chunk whatever the threads); so the numbers do not depend on --workers or the cores
    d["solver"]["threads"] = 1
    d["steps"] = []
    for g in gammas:
        d["steps"] += [{"type": "reset"}] * bool(d["steps"]) + [
            {"type": "compress", "gamma": g}, {"type": "indent", "depth": 2 * L},
            {"type": "withdraw"}]
    return d


# the order in which ``spongemem demo`` starts its five branches (0 elastic and plastic P2,
# 1 erase check, 2 P1, 3 quasi-static P2, 4 mu = 0: 43, 38, 30, 26 and 25 s on session 18's
# VM): on two cores 0 then 1 run on one, 2, 3 and 4 on the other, and both end at about 81 s
# (started in the config's order, the mu = 0 branch ran last, alone, to 93 s)
BRANCH_START = (0, 2, 3, 1, 4)
# with the wide sample (run 1; its branches 0 elastic, 1 plastic): (run, branch) pairs
DEMO_START = [(1, 1), (0, 1), (0, 0), (1, 0), (0, 3), (0, 2), (0, 4)]


def demo_config(quick: bool = False, seed: int = 1) -> RunConfig:
    """The validated demo config."""
    return parse_config(demo_dict(quick, seed))


def wide_config(seed: int = 1) -> RunConfig:
    """The validated config of the demo's wide-sample run (claim 7)."""
    return parse_config(wide_dict(seed))
