"""Dissipation against depth on a sample four times the demo's (issue 3, claim 6): does the
exponent of dE ~ I_c^alpha come into the paper's 1.6-2.4 once the punch goes deep past the
yield onset?

On the demo's 10 x 5 sample the loops of P1 to 1-3 l give alpha of 2.3-2.5 at the rate and
1.7-3.9 quasi-statically (``dissipation`` study), and the first depths there are nearly
elastic on some seeds (at the rate I_d/I_c = 0.06-0.07 up to 1.5 l on seed 1;
quasi-statically <= 0.07 at 1 l on seeds 1 and 2): over 1-3 l the exponent measures the
onset of yield as much as the plastic loops. The paper's 1-18 mm are 2-36 rod lengths. Here:
the demo's material, rods and punch (flat, 4 l) on a 20 x 10 honeycomb (twice as wide and as
tall: 15 l high, so that 6 l is the same 40 % of the height as the demo's 3 l), gamma = 0.6,
one indentation to each of 1, 2, 3, 4.5 and 6 l, each from the pristine network (P1's erase
made exact: a reset, so that the depths run in parallel), with plates and punch at the
demo's I_n = 0.05 and quasi-statically (the demo's quasi-static P2 settings: plates in jumps
of r, the punch in jumps of l/4). Network seeds 1-3. Each row is one run: the loop areas,
alpha over all five depths and over those from 2 l, the exponents between successive depths
and I_d/I_c. Run::

    python -m spongemem.studies.dissipation_scale [--out DIR]

It prints the machine and sizes and writes ``dissipation_scale.md`` into DIR (default the
shipped ``results/``). 38 minutes on session 19's 2-core VM (the rate runs 3.6-4.1 minutes
each, the quasi-static ones 8.2-9.2).
"""
from __future__ import annotations

from pathlib import Path
import tempfile

import numpy as np

from spongemem.analysis.claims import ALPHA_TEXT, alpha_in_range, power_law_exponent
from spongemem.demo import PLASTIC, demo_dict, L
from spongemem.studies import by_motion, run_parallel, run_study

SEEDS = (1, 2, 3)
CELLS = (20, 10)
I_C = (1 * L, 2 * L, 3 * L, 4.5 * L, 6 * L)
FROM = 2 * L            # the second fit: depths from here on (past the onset on the demo)
MOTIONS = (("rate, I_n = 0.05", None),
           ("quasistatic", {"type": "solver", "mode": "quasistatic", "depth_increment": L / 4}))


def config(seed: int, solver: dict | None) -> dict:
    """One indentation per depth of :data:`I_C`, each from the pristine network."""
    d = demo_dict(seed=seed)
    d["network"]["nx"], d["network"]["ny"] = CELLS
    d["output"]["snapshots"] = False
    steps = []
    for k, depth in enumerate(I_C):
        steps += ([{"type": "reset"}] if k else []) + ([solver] if solver else []) \
            + [{"type": "p1", "gamma": PLASTIC, "I_c": [depth]}]
    d["steps"] = steps
    return d


def measure(seed: int, solver: dict | None, work: Path):
    """(loop areas in J, I_d/I_c) per depth of one run."""
    # the deepest first: the processes stay busy to the end
    cyc = run_parallel(config(seed, solver), work, tuple(range(len(I_C)))[::-1])[1]["cycles"]
    return (np.asarray(cyc["dissipated_energy"], float),
            np.asarray(cyc["I_d_surface"], float) / np.asarray(cyc["I_c"], float))


def _fit(Ic, dE):
    a, e = power_law_exponent(Ic, dE)
    return f"{a:.2f} +- {e:.2f}"


def _rows():
    Ic = np.array(I_C)
    deep = Ic >= FROM - 1e-12
    for name, solver in MOTIONS:
        for seed in SEEDS:
            with tempfile.TemporaryDirectory() as tmp:
                dE, ratio = measure(seed, solver, Path(tmp) / "run")
            local = np.diff(np.log(dE)) / np.diff(np.log(Ic))
            a_all = power_law_exponent(Ic, dE)[0]
            yield [name, str(seed), ", ".join(f"{1e9 * v:.0f}" for v in dE), _fit(Ic, dE),
                   "holds" if alpha_in_range(a_all) else "fails", _fit(Ic[deep], dE[deep]),
                   ", ".join(f"{v:.2f}" for v in local), ", ".join(f"{v:.3f}" for v in ratio)]


def _footer(rows):
    parts = []
    for col, what in ((3, "alpha over 1-6 l"), (5, "alpha over 2-6 l")):
        stats = by_motion(rows, MOTIONS, lambda r, c=col: float(r[c].split()[0]))
        parts += [f"{name}: {what} {m:.2f} +- {sd:.2f} (mean +- sd over seeds)"
                  + (f", {ALPHA_TEXT} on {ok} of {n}" if col == 3 else "")
                  for name, m, sd, ok, n in stats]
    return "; ".join(parts) + "."


def main():
    run_study(__doc__, "dissipation_scale", "Dissipation against depth on a 20 x 10 sample",
              f"{CELLS[0]} x {CELLS[1]} honeycomb, l = {L} m, the demo's rods and punch, "
              f"gamma = {PLASTIC}, one indentation from the pristine network to each of "
              f"{', '.join(f'{v / L:g}' for v in I_C)} l",
              ["motion", "seed", "dE (nJ)", "alpha (1-6 l)", "claim 6", "alpha (2-6 l)",
               "local exponents", "I_d/I_c"], _rows(), footer=_footer)


if __name__ == "__main__":
    main()
