"""Dent localisation study (issue 3, claim 7): the decay length D of the dent profile in the
elastic and the plastic state, on a sample wide enough to constrain it.

The paper finds D(plastic) < D(elastic) (fig. 4). The demo's sample is too narrow for this
(the free surface beside its punch is 2-3 D). Here: a 24 x 4 honeycomb (l = 0.5 mm, r/l = 0.16,
L0 = 20.8 mm), a flat punch of width 2 l, one cycle to I_c = 2 l at gamma = 0.1 and at 0.6
(rod-rod, plate and floor mu = 0.5); D from h = I exp(-x/D) (the paper's form) and from a
free amplitude, with standard errors, and the free surface beside the punch in units of D.
Run::

    python -m spongemem.studies.localisation [--out DIR]

It prints the machine and sizes and writes ``localisation.md`` into DIR (default
the shipped ``results/``).
"""
from __future__ import annotations

from pathlib import Path
import tempfile

from spongemem.protocol import parse_config, run_config
from spongemem.studies import run_study
from spongemem.results.rundir import load_run

L = 5e-4
NX, NY = 24, 4


def state(gamma, work):
    cfg = parse_config({
        "name": "localisation", "network": {"kind": "honeycomb", "nx": NX, "ny": NY, "l": L,
                                            "r": 0.16 * L, "segments": 4, "perturbation": 0.05,
                                            "seed": 1},
        "contact": {"mu": 0.5}, "indenters": [{"shape": "flat", "width": 2 * L}],
        "solver": {"inertial_number": 0.05, "max_iter": 10_000},
        "output": {"samples_per_rod": 4, "snapshots": False},
        "steps": [{"type": "compress", "gamma": gamma}, {"type": "indent", "depth": 2 * L},
                  {"type": "withdraw"}]})
    run_config(cfg, work)
    cyc = load_run(work)["cycles"]
    c = {k: float(cyc[k][0]) for k in ("I_c", "I_d_surface", "D", "D_err", "D_free", "A_free")}
    L0 = NX * 3 ** 0.5 * L
    free = 0.5 * L0 * (1 - gamma) - L      # centre to plate minus the punch half-width, m
    return c, free


def _rows():
    for g in (0.1, 0.6):
        with tempfile.TemporaryDirectory() as tmp:
            c, free = state(g, Path(tmp) / "run")
        yield [f"{g:.2f}", f"{c['D'] * 1e3:.3f} +- {c['D_err'] * 1e3:.3f}",
               f"{c['D_free'] * 1e3:.3f}", f"{c['A_free'] / c['I_c']:.2f}",
               f"{c['I_d_surface'] / c['I_c']:.3f}", f"{free / c['D']:.1f}"]


def main():
    run_study(__doc__, "localisation", "Dent localisation study",
              f"{NX} x {NY} honeycomb, l = {L} m, r/l = 0.16, flat punch 2 l, I_c = 2 l",
              ["gamma", "D paper form (mm)", "D free amplitude (mm)", "A / I_c", "I_d/I_c",
               "free surface / D"], _rows())


if __name__ == "__main__":
    main()
