"""Dissipation study (issue 3, claim 6): how the loop area of an indentation into the erased
sample grows with its depth, at the demo's constant rate and quasi-statically.

On the demo's network (10 x 5 honeycomb, l = 0.5 mm, flat punch 4 l), network seeds 1-3:
P1 at gamma = 0.6 to 1, 1.5, 2 and 3 l (every cycle released, re-compressed and indented
once, as for the paper's fig. 2c-d), once with plates and punch at I_n = 0.05 and once
quasi-statically; then at the rate on a taller (10 x 8) and a wider (16 x 5) sample, to see
whether the exponent depends on how deep the punch goes relative to the sample's height
(the demo's 3 l are 40 % of it) or on the plates' distance from the punch. Each row is one
run: the loop areas, the exponent alpha of dE ~ I_c^alpha with its standard error, and
I_d/I_c. Run::

    python -m spongemem.studies.dissipation [--out DIR]

It prints the machine and sizes and writes ``dissipation.md`` into DIR (default the shipped
``results/``).
"""
from __future__ import annotations

from pathlib import Path
import tempfile

import numpy as np

from spongemem.analysis.claims import ALPHA_TEXT, alpha_in_range, power_law_exponent
from spongemem.demo import PLASTIC, demo_dict, L
from spongemem.protocol import parse_config, run_config
from spongemem.studies import by_motion, run_study

SEEDS = (1, 2, 3)
# (label, motion, cells): the demo's sample both ways, a taller and a wider one at the rate
RUNS = (("rate, I_n = 0.05", "rate", (10, 5)), ("quasistatic", "quasistatic", (10, 5)),
        ("rate, 10 x 8", "rate", (10, 8)), ("rate, 16 x 5", "rate", (16, 5)))
MOTIONS = tuple((name, mode) for name, mode, _ in RUNS)
I_C = (1 * L, 1.5 * L, 2 * L, 3 * L)


def measure(seed: int, mode: str, work: Path, cells=(10, 5)):
    """(loop areas in J, I_d/I_c) of the P1 cycles of one run on the demo network (``cells``:
    its nx, ny)."""
    d = demo_dict(seed=seed)
    d["network"]["nx"], d["network"]["ny"] = cells
    d["solver"]["mode"] = mode
    d["output"]["snapshots"] = False
    d["steps"] = [{"type": "p1", "gamma": PLASTIC, "I_c": list(I_C)}]
    cyc = run_config(parse_config(d), work)["cycles"]
    return (np.array([c["dissipated_energy"] for c in cyc]),
            np.array([c["I_d_surface"] / c["I_c"] for c in cyc]))


def _rows():
    for name, mode, cells in RUNS:
        for seed in SEEDS:
            with tempfile.TemporaryDirectory() as tmp:
                dE, ratio = measure(seed, mode, Path(tmp) / "run", cells)
            alpha, err = power_law_exponent(I_C, dE)
            yield [name, str(seed), ", ".join(f"{1e9 * v:.0f}" for v in dE),
                   f"{alpha:.2f} +- {err:.2f}", "holds" if alpha_in_range(alpha) else "fails",
                   ", ".join(f"{v:.3f}" for v in ratio)]


def alpha_summary(rows, groups, label: str = "") -> str:
    """Per group of ``groups`` ((name, _) pairs, named by the rows' first cell): the mean and
    sd over its seeds of alpha (the rows' fourth cell, "alpha +- err") and on how many rows
    claim 6 holds (fifth cell); each name after ``label``."""
    return "; ".join(f"{label}{name}: alpha {m:.2f} +- {sd:.2f} (mean +- sd over seeds), "
                     f"{ALPHA_TEXT} on {ok} of {n}" for name, m, sd, ok, n in
                     by_motion(rows, groups, lambda r: float(r[3].split()[0]))) + "."


def _footer(rows):
    return alpha_summary(rows, MOTIONS)


def main():
    run_study(__doc__, "dissipation", "Dissipation against depth over seeds and motions",
              f"demo network (10 x 5 honeycomb, l = {L} m; 10 x 8 and 16 x 5 where the motion "
              f"says), gamma = {PLASTIC}, "
              f"P1 to {', '.join(f'{v / L:g}' for v in I_C)} l",
              ["motion", "seed", "dE (nJ)", "alpha", "claim 6", "I_d/I_c"], _rows(),
              footer=_footer)


if __name__ == "__main__":
    main()
