"""How much of its footprint a shallow punch presses down (issue 3, claim 2): why the demo's
P1 indentation to 1 rod length keeps less of its depth than the deeper ones.

The depth I is counted from the punch's first contact with the unindented surface (the
paper's zero), and I_d (surface) is averaged over the footprint (CONVENTIONS.md). On a
surface as rough as the punch is deep, the first part of the depth only bends the highest
cell tops. The demo's P1 at gamma = 0.6 to 1, 2 and 3 l (at the rate, from the erased sample
each time), network seeds 1-3; per cycle (:func:`spongemem.analysis.observables.
footprint_contact`): the reference surface's peak to valley under the punch, the part of the
footprint touched at the deepest point (within 0.2 l of the punch's face, where the run
recorded it), the mean push of
the footprint's surface below the reference there, I_d/I_c and I_d over that mean push. Run::

    python -m spongemem.studies.footprint [--out DIR]

It prints the machine and sizes and writes ``footprint.md`` into DIR (default the shipped
``results/``).
"""
from __future__ import annotations

from pathlib import Path
import tempfile

import numpy as np

from spongemem.analysis.observables import footprint_contact
from spongemem.demo import L, PLASTIC, demo_dict
from spongemem.protocol import parse_config, run_config
from spongemem.results.rundir import load_run
from spongemem.studies import run_study

SEEDS = (1, 2, 3)
I_C = (1 * L, 2 * L, 3 * L)
TOL = 0.2 * L          # a bin within this of the punch's face counts as touched, m


def config(seed: int) -> dict:
    """The demo's config with only its P1 at the plastic strain, to I_C."""
    d = demo_dict(seed=seed)
    d["output"]["snapshots"] = False
    d["steps"] = [{"type": "p1", "gamma": PLASTIC, "I_c": list(I_C)}]
    return d


def measure(run) -> list[dict]:
    """Per cycle of a loaded run with one flat punch: I_c, I_d (surface) (m) and its
    footprint contact, the punch's face where it stood at the cycle's deepest record."""
    cyc, ser, x = run["cycles"], run["series"], np.asarray(run["x"], float)
    depth = np.asarray(ser["depth"], float)[:, 0]
    tip = np.asarray(ser["indenter_position"], float)[:, 0, 1]
    out = []
    for c in range(len(cyc["I_c"])):
        a, b = int(cyc["first_record"][c]), int(cyc["last_record"][c])
        face = float(tip[a + int(np.argmax(depth[a:b + 1]))])
        fc = footprint_contact(x, cyc["reference"][c], cyc["profile_max"][c], cyc["x"][c],
                               cyc["half_width"][c], face, TOL)
        out.append({"I_c": float(cyc["I_c"][c]), "I_d": float(cyc["I_d_surface"][c]), **fc})
    return out


def _rows():
    for seed in SEEDS:
        with tempfile.TemporaryDirectory() as tmp:
            run_config(parse_config(config(seed)), Path(tmp) / "run")
            cycles = measure(load_run(Path(tmp) / "run"))
        for m in cycles:
            yield [str(seed), f"{m['I_c'] / L:.0f}", f"{m['roughness'] / L:.2f}",
                   f"{m['touched']:.2f}", f"{m['push'] / m['I_c']:.2f}",
                   f"{m['I_d'] / m['I_c']:.3f}", f"{m['I_d'] / m['push']:.2f}"]


def main():
    run_study(__doc__, "footprint", "How much of its footprint a shallow punch presses down",
              f"demo network (10 x 5 honeycomb, l = {L} m), its 4 l flat punch and rate, P1 at "
              f"gamma = {PLASTIC} to 1, 2, 3 l, seeds {', '.join(map(str, SEEDS))}; touched: "
              f"within {TOL / L:g} l of the punch's face",
              ["seed", "I_c (l)", "roughness (l)", "touched", "mean push / I_c", "I_d/I_c",
               "I_d / mean push"], _rows())


if __name__ == "__main__":
    main()
