"""Dissipation against the plates' strain (issue 3, claim 6): is the exponent of
dE ~ I_c^alpha a property of the plastic state, or of the packing a given strain leaves?

The demo fits claim 6 on indentations into the erased sample to 1, 2 and 3 l at gamma = 0.6
(alpha = 2.43, just above the paper's 1.6-2.4), where its packing is past the densification
onset of its compression curve (0.51). Here the same indentations (P1 to 1, 2 and 3 l, each
cycle released, re-compressed and indented once; the demo's network, punch and rate, I_n =
0.05) at gamma = 0.5, 0.55, 0.6 and 0.65, network seeds 1-3, each strain from the pristine
network. Each row is one run: the loop areas, alpha with its standard error, I_d/I_c, the
largest punch force and the least return force (< 0: grip). Run::

    python -m spongemem.studies.dissipation_strain [--out DIR]

It prints the machine and sizes and writes ``dissipation_strain.md`` into DIR (default the
shipped ``results/``).
"""
from __future__ import annotations

from pathlib import Path
import tempfile

import numpy as np

from spongemem.analysis.claims import alpha_in_range, power_law_exponent
from spongemem.demo import demo_dict, L
from spongemem.studies import run_parallel, run_study
from spongemem.studies.dissipation import alpha_summary

SEEDS = (1, 2, 3)
GAMMAS = (0.5, 0.55, 0.6, 0.65)
I_C = (1 * L, 2 * L, 3 * L)


def config(seed: int) -> dict:
    """P1 to every depth of :data:`I_C` at each strain of :data:`GAMMAS`, each strain a
    branch from the pristine network."""
    d = demo_dict(seed=seed)
    d["output"]["snapshots"] = False
    steps = []
    for k, gamma in enumerate(GAMMAS):
        steps += ([{"type": "reset"}] if k else []) + [
            {"type": "p1", "gamma": gamma, "I_c": list(I_C)}]
    d["steps"] = steps
    return d


def measure(seed: int, work: Path) -> dict:
    """Per strain: (loop areas in J, I_d/I_c, largest and least punch force in N) of its
    cycles."""
    # the strongest compression first: the processes stay busy to the end
    cyc = run_parallel(config(seed), work, tuple(range(len(GAMMAS)))[::-1])[1]["cycles"]
    g = np.asarray(cyc["gamma"], float)
    out = {}
    for gamma in GAMMAS:
        s = np.isclose(g, gamma)
        Ic = np.asarray(cyc["I_c"], float)[s]
        out[gamma] = (np.asarray(cyc["dissipated_energy"], float)[s],
                      np.asarray(cyc["I_d_surface"], float)[s] / Ic,
                      np.asarray(cyc["F_max"], float)[s], np.asarray(cyc["F_min"], float)[s])
    return out


def _rows():
    for seed in SEEDS:
        with tempfile.TemporaryDirectory() as tmp:
            runs = measure(seed, Path(tmp) / "run")
        for gamma in GAMMAS:
            dE, ratio, fmax, fmin = runs[gamma]
            a, e = power_law_exponent(I_C, dE)
            yield [f"{gamma:.2f}", str(seed), ", ".join(f"{1e9 * v:.0f}" for v in dE),
                   f"{a:.2f} +- {e:.2f}", "holds" if alpha_in_range(a) else "fails",
                   ", ".join(f"{v:.3f}" for v in ratio),
                   ", ".join(f"{1e3 * v:.2f}" for v in fmax), f"{1e3 * fmin.min():.3f}"]


def _footer(rows):
    return alpha_summary(rows, tuple((f"{g:.2f}", None) for g in GAMMAS), "gamma = ")


def main():
    run_study(__doc__, "dissipation_strain", "Dissipation against the plates' strain",
              f"demo network (10 x 5 honeycomb, l = {L} m), its punch and rate, P1 to "
              f"{', '.join(f'{v / L:g}' for v in I_C)} l at gamma = "
              f"{', '.join(f'{g:g}' for g in GAMMAS)}, seeds {', '.join(map(str, SEEDS))}",
              ["gamma", "seed", "dE (nJ)", "alpha", "claim 6", "I_d/I_c", "F_max (mN)",
               "F_min (mN)"], _rows(), footer=_footer)


if __name__ == "__main__":
    main()
