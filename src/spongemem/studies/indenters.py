"""The demo's protocol with other indenters (issue 3, claims 2, 4 and 6): does the punch's
shape or size decide what the shallow indentations keep and how the loop area grows?

The demo's config (elastic and plastic P2, the erase check, plastic P1 to 1 and 3 l, the
plastic P2 quasi-statically, the plastic P2 with rod-rod mu = 0; its branches in parallel, as
the demo) on the demo's 10 x 5 honeycomb, network seeds 1-3, with: the demo's flat punch 4 l
wide, a flat punch 2 l wide, and round indenters (the section of the paper's rod indenter) of
diameter 3 l (the issue's capsule prototype: radius 1.5 l), 4 l (the paper's small 2 mm
indenter, its SI fig. 1) and 6 l. At gamma = 0.6 the plates stand 6.9 l apart, so the demo's
punch covers 58 % of the compressed width, the 2 l punch 29 %. Per run: I_d(surface)/I_c of
the P1 indentation to 1 l, the weakest plastic cycle with I_c <= 3 l (claim 2), the largest
frictionless one (claim 3), claim 6's exponent alpha, the most negative F_ind on withdrawal
(claim 4) and the claims that hold and fail (:func:`spongemem.analysis.claims.evaluate`;
claim 7 is the wide sample's and is left out). Run::

    python -m spongemem.studies.indenters [--out DIR]

It prints the machine and sizes and writes ``indenters.md`` into DIR (default the shipped
``results/``).
"""
from __future__ import annotations

from pathlib import Path
import tempfile

import numpy as np

from spongemem.analysis.claims import dissipation_cycles, evaluate, power_law_exponent
from spongemem.demo import BRANCH_START, L, PLASTIC, demo_dict
from spongemem.studies import claim_cells, claims_footer, run_parallel, run_study

INDENTERS = (("flat 4 l (demo)", {"shape": "flat", "width": 4 * L}),
             ("flat 2 l", {"shape": "flat", "width": 2 * L}),
             ("round 3 l", {"shape": "round", "diameter": 3 * L}),
             ("round 4 l", {"shape": "round", "diameter": 4 * L}),
             ("round 6 l", {"shape": "round", "diameter": 6 * L}))
SEEDS = (1, 2, 3)


def config(shape: dict, seed: int) -> dict:
    """The demo's config dict with the indenter ``shape`` (keys of ``[[indenters]]``) on
    network seed ``seed``, without snapshots."""
    d = demo_dict(seed=seed)
    d["indenters"] = [{"name": "indenter", **shape}]
    d["output"]["snapshots"] = False
    return d


def figures(run) -> dict:
    """The figures of one run (see the module's docstring); NaN where the run has none."""
    cyc = run["cycles"]
    g, mu = np.asarray(cyc["gamma"], float), np.asarray(cyc["mu"], float)
    Ic = np.asarray(cyc["I_c"], float)
    ratio = np.asarray(cyc["I_d_surface"], float) / Ic
    p1 = np.array([str(p) == "P1" for p in cyc["protocol"]])
    pl = np.isclose(g, PLASTIC) & (mu > 0)
    shallow = pl & p1 & np.isclose(Ic, L, rtol=1e-6, atol=0.0)
    within = pl & (Ic <= 3 * L * (1 + 1e-6))
    zero = np.isclose(g, PLASTIC) & (mu == 0)
    found = dissipation_cycles(run)           # claim 6's cycles and its fit
    dE = np.asarray(cyc["dissipated_energy"], float)
    alpha = power_law_exponent(Ic[found[1]], dE[found[1]])[0] if found else np.nan

    def pick(f, v):
        return float(f(v)) if v.size else np.nan

    return {"shallow": pick(np.min, ratio[shallow]), "plastic": pick(np.min, ratio[within]),
            "zero": pick(np.max, ratio[zero]), "alpha": float(alpha),
            "F_min": pick(np.nanmin, np.asarray(cyc["F_min"], float)[pl])}


def _rows():
    for name, shape in INDENTERS:
        for seed in SEEDS:
            with tempfile.TemporaryDirectory() as tmp:
                run = run_parallel(config(shape, seed), Path(tmp) / "run", BRANCH_START)[1]
                claims = [c for c in evaluate(run) if c.number != 7]
                f = figures(run)
            yield [name, str(seed), f"{f['shallow']:.3f}", f"{f['plastic']:.3f}",
                   f"{f['zero']:.3f}", f"{f['alpha']:.2f}", f"{f['F_min'] * 1e3:.3f}",
                   *claim_cells(claims)]


def main():
    run_study(__doc__, "indenters", "The demo's protocol with other indenters",
              f"demo config (10 x 5 honeycomb, l = {L} m), indenters "
              f"{', '.join(n for n, _ in INDENTERS)}, network seeds "
              f"{', '.join(map(str, SEEDS))}",
              ["indenter", "seed", "I_d/I_c P1 1 l", "weakest plastic <= 3 l", "mu = 0 largest",
               "alpha", "F_min (mN)", "holds", "fails"], _rows(),
              footer=lambda rows: claims_footer(rows, 7))


if __name__ == "__main__":
    main()
