"""Return-point memory study (issue 3, claim 9): is the P2 reload's meeting with the pristine
envelope a matter of how fast the punch moves, or of the network?

On the demo's network (10 x 5 honeycomb, l = 0.5 mm, flat punch 4 l), network seeds 1-3:
compress to gamma = 0.6 and run P2 to 2, 2.5 and 3 l, once with plates and punch at the
demo's constant rate (I_n = 0.05) and once quasi-statically (relaxed increments). Each row is
one run: the claim-9 join error (|F_n - Lambda_k| / Lambda_k at I_c^(n-1), worst of the two
reloads), whether the reloads stayed below the envelope before it, and I_d/I_c. Run::

    python -m spongemem.studies.return_point [--out DIR]

It prints the machine and sizes and writes ``return_point.md`` into DIR (default the shipped
``results/``).
"""
from __future__ import annotations

from pathlib import Path
import tempfile

from spongemem.analysis.claims import _Run, return_point_memory
from spongemem.demo import PLASTIC, demo_dict, L
from spongemem.protocol import parse_config, run_config
from spongemem.results.rundir import load_run
from spongemem.studies import by_motion, run_study

SEEDS = (1, 2, 3)
MOTIONS = (("rate, I_n = 0.05", "rate"), ("quasistatic", "quasistatic"))
I_C = (2 * L, 2.5 * L, 3 * L)


def measure(seed: int, mode: str, work: Path):
    """(join error, stayed below, I_d/I_c per cycle) of one P2 run on the demo network."""
    d = demo_dict()
    d["network"]["seed"] = seed
    d["solver"]["mode"] = mode
    d["solver"]["inertial_number"] = 0.05
    d["output"]["snapshots"] = False
    d["steps"] = [{"type": "compress", "gamma": PLASTIC}, {"type": "p2", "I_c": list(I_C)}]
    run_config(parse_config(d), work)
    r = _Run(load_run(work))
    err, below, _ = return_point_memory([(r.col("I_c")[c], *r.branch(c, "load"))
                                         for c in range(r.n)])
    return err, below, r.ratio()


def _rows():
    for name, mode in MOTIONS:
        for seed in SEEDS:
            with tempfile.TemporaryDirectory() as tmp:
                err, below, ratio = measure(seed, mode, Path(tmp) / "run")
            yield [name, str(seed), f"{100 * err:.0f} %", "yes" if below else "no",
                   "holds" if below and err <= 0.1 else "fails",
                   ", ".join(f"{v:.3f}" for v in ratio)]


def _footer(rows):
    return "; ".join(f"{name}: join error {m:.0f} +- {sd:.0f} % (mean +- sd), claim 9 holds "
                     f"on {ok} of {n} seeds" for name, m, sd, ok, n in
                     by_motion(rows, MOTIONS, lambda r: float(r[2].rstrip(" %")))) + "."


def main():
    run_study(__doc__, "return_point", "Return-point memory over seeds and motions",
              f"demo network (10 x 5 honeycomb, l = {L} m), gamma = {PLASTIC}, "
              f"P2 to {', '.join(f'{v / L:g}' for v in I_C)} l",
              ["motion", "seed", "join error", "below before", "claim 9", "I_d/I_c"], _rows(),
              footer=_footer)


if __name__ == "__main__":
    main()
