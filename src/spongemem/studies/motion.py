"""Motion study (issue 3, claims 2-6, 8 and 9): the demo's experiment with the bodies moving at a
constant rate (I_n = 0.05, as the demo's cycles), quasi-statically (relaxed increments), and
compressed at the rate but indented quasi-statically.

On the demo's network (10 x 5 honeycomb, l = 0.5 mm, r/l = 0.16, flat punch 4 l, plate
increments r): compress to gamma = 0.6, P2 to 2, 2.5, 3 l, release, re-compress, indent to
2 l (the erase check); then from the pristine network with rod-rod mu = 0 (plates, floor and
punch mu = 0.5) compress and P2 to 2, 3 l. Every way of moving runs the same steps, and the
claims are evaluated as in the demo report. Run::

    python -m spongemem.studies.motion [--out DIR]

It prints the machine and sizes and writes ``motion.md`` into DIR (default the shipped
``results/``).
"""
from __future__ import annotations

from pathlib import Path
import tempfile

from spongemem.analysis.claims import evaluate
from spongemem.demo import PLASTIC, demo_dict, L
from spongemem.protocol import parse_config, run_config
from spongemem.results.rundir import load_run
from spongemem.studies import run_study

# (name, how plates move, how the indenter moves; None: as the plates)
MOTIONS = [("rate, I_n = 0.05", "rate", None), ("quasistatic", "quasistatic", None),
           ("rate compression, quasi-static indentation", "rate", "quasistatic")]
CLAIMS = (2, 3, 4, 5, 6, 8, 9)


def claims(mode: str, work: Path, indent_mode: str | None = None):
    """The claims (:class:`~spongemem.analysis.claims.Claim`) of the study's steps, the plates
    moved ``mode`` and the indenter ``indent_mode`` ("rate" at I_n = 0.05 or "quasistatic")."""
    d = demo_dict()
    d["solver"]["mode"] = mode
    d["solver"]["inertial_number"] = 0.05
    d["output"]["snapshots"] = False

    def indent(*steps):
        if indent_mode is None:
            return list(steps)
        return [{"type": "solver", "mode": indent_mode}, *steps, {"type": "solver", "mode": mode}]

    d["steps"] = [{"type": "compress", "gamma": PLASTIC},
                  *indent({"type": "p2", "I_c": [2 * L, 2.5 * L, 3 * L]}), {"type": "release"},
                  {"type": "compress", "gamma": PLASTIC},
                  *indent({"type": "indent", "depth": 2 * L}, {"type": "withdraw"}),
                  {"type": "reset"}, {"type": "friction", "mu": 0.0, "bodies": False},
                  {"type": "compress", "gamma": PLASTIC},
                  *indent({"type": "p2", "I_c": [2 * L, 3 * L]})]
    run_config(parse_config(d), work)
    return [c for c in evaluate(load_run(work)) if c.number in CLAIMS]


def _rows():
    for name, mode, indent_mode in MOTIONS:
        with tempfile.TemporaryDirectory() as tmp:
            out = claims(mode, Path(tmp) / "run", indent_mode)
        for c in out:
            yield [name, f"{c.number} {c.title}", c.measured, c.status]


def main():
    run_study(__doc__, "motion", "Motion study: constant rate against quasi-static",
              f"demo network (10 x 5 honeycomb, l = {L} m), gamma = {PLASTIC}",
              ["motion", "claim", "measured", "status"], _rows())


if __name__ == "__main__":
    main()
