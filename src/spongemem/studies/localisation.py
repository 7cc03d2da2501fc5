"""Dent localisation study (issue 3, claim 7): the decay length D of the dent profile in the
elastic and the plastic state, on a sample wide enough to constrain it.

The paper finds D(plastic) < D(elastic) (fig. 4). The demo's sample is too narrow for this
(the free surface beside its punch is about 3 D at gamma = 0.6). Here the demo's network and
motion on a wider sample: a 16 x 5 honeycomb (l = 0.5 mm, r/l = 0.16, L0 = 13.9 mm), the
demo's 4 l flat punch, one cycle to I_c = 2 l at gamma = 0.1 and at 0.6 (rod-rod, plate and
floor mu = 0.5), three network seeds; D from h = I exp(-x/D) (the paper's form) and from a free
amplitude, with standard errors, and the free surface beside the punch in units of D. Run::

    python -m spongemem.studies.localisation [--out DIR]

It prints the machine and sizes and writes ``localisation.md`` into DIR (default
the shipped ``results/``).
"""
from __future__ import annotations

from pathlib import Path
import tempfile

import numpy as np

from spongemem.demo import ELASTIC, PLASTIC, demo_dict
from spongemem.protocol import parse_config, run_config
from spongemem.studies import run_study
from spongemem.results.rundir import load_run

L = 5e-4
NX, NY, PUNCH, SEEDS = 16, 5, 4 * L, (1, 2, 3)


def state(gamma, seed, work):
    """One cycle to 2 l at ``gamma``: the cycle's observables and the free surface (m) between
    the punch's edge and the nearer plate."""
    d = demo_dict()
    d["network"].update(nx=NX, ny=NY, seed=seed)
    d["indenters"][0]["width"] = PUNCH
    d["output"].update(samples_per_rod=4, snapshots=False)
    d["steps"] = [{"type": "compress", "gamma": gamma}, {"type": "indent", "depth": 2 * L},
                  {"type": "withdraw"}]
    run_config(parse_config(d), work)
    cyc = load_run(work)["cycles"]
    c = {k: float(cyc[k][0]) for k in ("I_c", "I_d_surface", "D", "D_err", "D_free", "A_free")}
    L0 = NX * 3 ** 0.5 * L
    return c, 0.5 * L0 * (1 - gamma) - 0.5 * PUNCH


def _rows():
    for g in (ELASTIC, PLASTIC):
        for seed in SEEDS:
            with tempfile.TemporaryDirectory() as tmp:
                c, free = state(g, seed, Path(tmp) / "run")
            yield [f"{g:.2f}", str(seed), f"{c['D'] * 1e3:.3f} +- {c['D_err'] * 1e3:.3f}",
                   f"{c['D_free'] * 1e3:.3f}", f"{c['A_free'] / c['I_c']:.2f}",
                   f"{c['I_d_surface'] / c['I_c']:.3f}", f"{free / c['D']:.1f}"]


def _footer(rows):
    """Mean and standard deviation of D over the seeds in each state, and the ordering."""
    out = []
    means = {}
    for g in (ELASTIC, PLASTIC):
        D = np.array([float(r[2].split()[0]) for r in rows if r[0] == f"{g:.2f}"])
        if D.size:
            means[g] = D.mean()
            out.append(f"gamma = {g:.2f}: D = {D.mean():.3f} +- {D.std(ddof=1) if D.size > 1 else 0:.3f} mm "
                       f"(mean +- sd over {D.size} seeds)")
    if len(means) == 2:
        out.append("D(plastic) < D(elastic): " + ("yes" if means[PLASTIC] < means[ELASTIC]
                                                   else "no"))
    return "; ".join(out) + "."


def main():
    run_study(__doc__, "localisation", "Dent localisation study",
              f"{NX} x {NY} honeycomb, l = {L} m, r/l = 0.16, flat punch 4 l, I_c = 2 l, "
              f"seeds {list(SEEDS)}",
              ["gamma", "seed", "D paper form (mm)", "D free amplitude (mm)", "A / I_c",
               "I_d/I_c", "free surface / D"], _rows(), footer=_footer)


if __name__ == "__main__":
    main()
