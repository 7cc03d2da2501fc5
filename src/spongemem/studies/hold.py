"""Is the compressed sample at rest? The plate stress during a hold after the demo's
compression (issue 3: "make sure compression is quasi-static (no stress drift during a
hold) and the sample stays on the floor").

The demo's network (10 x 5 cells, seeds 1-3) and its wide sample (28 x 8, seed 1) are
compressed to the plastic gamma = 0.6 as the demo compresses them (at the rate, I_n = 0.05,
then relaxed; the 10 x 5 one also quasi-statically, as in the demo's erase check). Then the
plates and the punch are held and the sample runs free, damped dynamics for HOLD bending
periods T_b = l^2 sqrt(rho A / EI) (gravity on, the demo's numerical damping 1/T_b). A
sample at rest keeps its plate stress; one still rearranging (a capped relaxation, a creeping
packing) drifts. Per run: sigma_plate at the end of the compression, its change over the
hold (relative), the largest relative deviation during it, the floor gap after the
compression (the underside's largest height above the floor over 2 l bands) and the
compression's relaxations stopped at the iteration cap. Run::

    python -m spongemem.studies.hold [--out DIR]

It prints the machine and sizes and writes ``hold.md`` into DIR (default the shipped
``results/``).
"""
from __future__ import annotations

from pathlib import Path
import tempfile

import numpy as np

from spongemem.demo import PLASTIC, demo_dict, wide_dict
from spongemem.protocol import build_network, parse_config, run_config
from spongemem.protocol.runner import bending_period
from spongemem.results.rundir import load_run
from spongemem.studies import run_study

HOLD = 50          # bending periods
CASES = [("10 x 5", "rate", s) for s in (1, 2, 3)] + \
    [("10 x 5", "quasistatic", s) for s in (1, 2, 3)] + [("28 x 8", "rate", 1)]


def config(sample: str, motion: str, seed: int) -> dict:
    """The demo's (or its wide sample's) config with only the compression to PLASTIC and a
    hold of HOLD x T_b (``T_b`` filled in by :func:`hold_run`)."""
    d = wide_dict(seed, gammas=()) if sample == "28 x 8" else demo_dict(seed=seed)
    d["output"].update(snapshots=False)
    d["solver"]["threads"] = 1
    if motion == "quasistatic":
        d["solver"].update(mode="quasistatic", depth_increment=d["network"]["l"] / 16)
    d["steps"] = [{"type": "compress", "gamma": PLASTIC}, {"type": "hold", "time": 1.0}]
    return d


def hold_run(d: dict, work) -> dict:
    """Run ``d`` with its hold set to HOLD bending periods; the loaded run."""
    d["steps"][1]["time"] = HOLD * bending_period(build_network(parse_config(d)))
    run_config(parse_config(d), work)
    return load_run(work)


def _rows():
    for sample, motion, seed in CASES:
        with tempfile.TemporaryDirectory() as tmp:
            run = hold_run(config(sample, motion, seed), Path(tmp) / "run")
        ser, ph = run["series"], list(run["attrs"]["phases"])
        comp = np.flatnonzero(ser["phase"] == ph.index("compress"))
        hold = ser["phase"] == ph.index("hold")
        s0 = float(ser["sigma_plate"][comp[-1]])
        s = ser["sigma_plate"][hold]
        gap = float(run["packing"]["floor_gap"][0])
        yield [sample, motion, str(seed), f"{s0 / 1e3:.3f}", f"{(s[-1] - s0) / s0:+.2e}",
               f"{np.max(np.abs(s - s0)) / s0:.2e}", f"{gap * 1e3:.3f}",
               f"{run['attrs']['unconverged_relaxations']} of {run['attrs']['relaxations']}"]


def _footer(rows) -> str:
    worst = max(rows, key=lambda r: float(r[5]))
    return (f"Largest deviation of sigma_plate during a hold of {HOLD} T_b: "
            f"{float(worst[5]) * 100:.2g} % ({worst[0]}, {worst[1]}, seed {worst[2]}).")


def main():
    run_study(__doc__, "hold", "Plate stress during a hold after the compression",
              f"the demo's compression to gamma = {PLASTIC} (10 x 5 seeds 1-3 at the rate and "
              f"quasi-statically, 28 x 8 seed 1 at the rate), then a hold of {HOLD} T_b",
              ["sample", "compression", "seed", "sigma_plate (kPa)", "change over the hold",
               "largest deviation", "floor gap (mm)", "capped relaxations"], _rows(), _footer)


if __name__ == "__main__":
    main()
