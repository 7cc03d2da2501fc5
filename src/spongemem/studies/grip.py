"""Frictional grip study (issue 3, claim 4): the minimum return force on withdrawal over a small
grid of strain, indenter friction, indenter radius and withdrawal speed, in the plastic state.

The paper's return branch goes negative (the sponge grips the rod indenter). A 2D capsule
prototype found no grip anywhere in this grid; this engine finds it at some points of it,
close to the threshold (the shipped table). Run::

    python -m spongemem.studies.grip [--out DIR]

It prints the machine and sizes, one line per point and writes ``grip.md`` (a Markdown
table, SI units) into DIR (default: the shipped ``results/``). Each point: a 10 x 4 honeycomb
(l = 0.5 mm, r/l = 0.16), compressed to gamma, one cycle with a round indenter of radius R to
I_c = min(4 R, 3 l); rod-rod, plate and floor mu = 0.5. A point the pass-through guard stops
says what its records showed before. The strains are 0.6 and the paper's 0.7: at gamma =
0.8 (the top of the issue's range) this network's rods would fill 1.3 of the compressed
sample (its struts, r/l = 0.16, are far thicker than a foam's), so they overlapped by up to
1.1 r and crossed at every point there (the table before session 23): that strain lies
beyond the 2D network's full density, not within the contact model's reach.
"""
from __future__ import annotations

import itertools
from pathlib import Path
import tempfile

import numpy as np

from spongemem.errors import PassThroughError
from spongemem.protocol import parse_config, run_config
from spongemem.studies import run_study

L = 5e-4
GAMMAS = (0.6, 0.7)


def point(gamma, mu_ind, radius, speed, work):
    I_c = min(4 * radius, 3 * L)
    cfg = parse_config({
        "name": "grip", "network": {"kind": "honeycomb", "nx": 10, "ny": 4, "l": L, "r": 0.16 * L,
                                    "segments": 4, "perturbation": 0.05, "seed": 1},
        "contact": {"mu": 0.5},
        "indenters": [{"shape": "round", "diameter": 2 * radius, "mu": mu_ind}],
        "solver": {"inertial_number": speed, "max_iter": 10_000},
        "output": {"samples_per_rod": 4, "snapshots": False},
        "steps": [{"type": "compress", "gamma": gamma}, {"type": "indent", "depth": I_c},
                  {"type": "withdraw"}]})
    s = run_config(cfg, work)
    c = s["cycles"][0]
    return I_c, c["F_min"], c["F_max"], c["I_d_surface"]


def _num(cell: str) -> float:
    try:
        return float(cell)
    except ValueError:
        return float("nan")


def _before_the_stop(run_dir: Path) -> str:
    """What the records of a run stopped by the pass-through guard show: its largest rod-rod
    overlap (fraction of r) and plate stress, and the least rod area fraction the compressed
    sample would have had, had nothing overlapped (rod area over the plate gap times the
    highest point of its top surface)."""
    from spongemem.protocol import build_network
    from spongemem.results.rundir import load_run
    run = load_run(run_dir)
    ser = run["series"]
    g = float(np.max(ser["gamma"]))
    net = build_network(parse_config(run["summary"]["config"]))
    top = float(np.nanmax(ser["profile"]))
    area = float(np.sum(2 * net.rod_radius * net.rod_lengths()))
    phi = area / ((1 - g) * net.width * top)
    return (f"before: overlap up to {np.nanmax(ser['max_overlap']):.2f} r, sigma_plate up to "
            f"{np.nanmax(ser['sigma_plate']) / 1e3:.0f} kPa at gamma {g:.2f}, where the rods "
            f"would fill at least {phi:.2f} of the sample without overlap")


def _rows(grid):
    for g, mu, R, sp in grid:
        with tempfile.TemporaryDirectory() as tmp:
            try:
                I_c, fmin, fmax, ids = point(g, mu, R, sp, Path(tmp) / "run")
                cells = [f"{I_c * 1e3:.3f}", f"{fmin * 1e3:.4g}", f"{fmax * 1e3:.4g}",
                         f"{ids * 1e3:.3f}"]
            except PassThroughError as exc:       # a point that fails is reported, not fatal
                cells = ["-", "-", "-", f"- (stopped: {str(exc).split(' came')[0]}; "
                         f"{_before_the_stop(Path(tmp) / 'run')})"]
        yield [f"{g:.2f}", f"{mu:g}", f"{R * 1e3:.3f}", f"{sp:g}", *cells]


def _verdict(rows) -> str:
    if any(_num(r[5]) < 0 for r in rows):
        return "Grip (F_min < 0) found."
    return "No grip: the return force never goes negative anywhere in this grid."


def main():
    # gamma 0.6 and the paper's 0.7: at 0.8 this network's rods would fill 1.3 of the
    # compressed sample (the pass-through guard stopped every point there; module docstring)
    grid = list(itertools.product(GAMMAS, (0.5, 2.0), (0.75 * L, 1.5 * L), (0.05,)))
    grid += [(0.6, 2.0, 1.5 * L, 0.01)]            # the slower withdrawal at the grippiest point
    run_study(__doc__, "grip", "Frictional grip study",
              f"10 x 4 honeycomb, l = {L} m, r/l = 0.16, {len(grid)} points",
              ["gamma", "indenter mu", "R (mm)", "I_n", "I_c (mm)", "F_min (mN)", "F_max (mN)",
               "I_d surface (mm)"], _rows(grid), _verdict)


if __name__ == "__main__":
    main()
