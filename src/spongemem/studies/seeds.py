"""The demo over network seeds (issue 3): which of the paper's claims hold on each realization
of the demo's network, with what was measured.

Runs the demo's config (``spongemem demo --seed N``: elastic and plastic P2, the erase check,
plastic P1, the plastic P2 quasi-statically, the plastic P2 with rod-rod mu = 0, and the
wide sample of claim 7; their branches in parallel, as the demo) on network seeds 1-3 and
checks the claims on each run (:func:`spongemem.analysis.claims.evaluate`). Each row is one claim of one run. Run::

    python -m spongemem.studies.seeds [--out DIR]

It prints the machine and sizes and writes ``seeds.md`` into DIR (default the shipped
``results/``).
"""
from __future__ import annotations

from pathlib import Path
import tempfile

from spongemem.analysis.claims import evaluate
from spongemem.demo import DEMO_START, L, WIDE, WIDE_CELLS, demo_dict, wide_config
from spongemem.protocol import parse_config
from spongemem.protocol.branches import default_workers, run_many
from spongemem.results.rundir import load_run
from spongemem.studies import run_study

SEEDS = (1, 2, 3)


def _rows():
    for seed in SEEDS:
        d = demo_dict(seed=seed)
        d["output"]["snapshots"] = False
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "run"
            cfg, wide = parse_config(d), wide_config(seed)
            run_many([(cfg, out), (wide, out / WIDE)], workers=default_workers(cfg, wide),
                     start=DEMO_START)
            claims = evaluate(load_run(out), load_run(out / WIDE))
        for c in claims:
            yield [str(seed), str(c.number), c.title, c.measured, c.status]


def _footer(rows):
    by = {}
    for r in rows:
        by.setdefault((int(r[1]), r[2]), []).append(r[4] == "holds")
    return "Holds on: " + "; ".join(f"claim {k} ({t}) {sum(v)} of {len(v)}"
                                   for (k, t), v in sorted(by.items())) + "."


def main():
    run_study(__doc__, "seeds", "The demo's claims over network seeds",
              f"demo config (10 x 5 honeycomb, l = {L} m; claim 7 on the "
              f"{WIDE_CELLS[0]} x {WIDE_CELLS[1]} wide sample), network seeds "
              f"{', '.join(map(str, SEEDS))}",
              ["seed", "#", "claim", "measured", "status"], _rows(), footer=_footer)


if __name__ == "__main__":
    main()
