"""Parameter studies behind the demo report (issue 3): the demo over network seeds, over
networks and with other indenters, frictional grip, dent localisation, how the bodies move,
return-point memory, dissipation against depth (on the demo's sample and on one four times
its size), the plate stress during a hold after the compression, and how much of its
footprint a shallow punch presses down.

Each is a script, ``python -m spongemem.studies.NAME`` (seeds, networks, grip, localisation,
motion, return_point, dissipation, dissipation_scale, dissipation_strain, hold, indenters,
footprint), that prints the machine and sizes and writes a Markdown table; the tables shipped
in ``results/`` were made by exactly those commands and go into the demo's report.
"""
from __future__ import annotations

from importlib import resources

import numpy as np


STUDIES = ("seeds", "networks", "grip", "localisation", "motion", "return_point", "dissipation",
           "dissipation_scale", "dissipation_strain", "hold", "indenters", "footprint")


def _shipped(name: str):
    """The shipped file ``results/NAME`` (an importlib resource)."""
    return resources.files(__package__) / "results" / name


def shipped_tables() -> str:
    """The shipped study tables (Markdown), headings demoted to fit into a report; a study's
    figure (``results/NAME.png``) is linked as ``plots/study_NAME.png``
    (:func:`copy_shipped_figures` puts it there)."""
    parts = []
    for name in STUDIES:
        p = _shipped(f"{name}.md")
        if p.is_file():
            parts.append(p.read_text().replace("# ", "### ", 1))
            if _shipped(f"{name}.png").is_file():
                parts.append(f"![study_{name}](plots/study_{name}.png)")
    return "\n\n".join(parts)


def copy_shipped_figures(run_dir) -> None:
    """Copy the shipped study figures into ``run_dir/plots`` as ``study_NAME.png``."""
    from pathlib import Path

    dest = Path(run_dir) / "plots"
    dest.mkdir(parents=True, exist_ok=True)
    for name in STUDIES:
        p = _shipped(f"{name}.png")
        if p.is_file():
            (dest / f"study_{name}.png").write_bytes(p.read_bytes())


def by_motion(rows, motions, value, status_col=4):
    """Per motion (the rows' first cell): (name, mean, sd, holds, n) of ``value(row)`` over
    its rows, ``holds`` counting the rows whose ``status_col`` cell is 'holds'."""
    out = []
    for name, _ in motions:
        mine = [r for r in rows if r[0] == name]
        v = [value(r) for r in mine]
        out.append((name, float(np.mean(v)), float(np.std(v, ddof=1)),
                    sum(r[status_col] == "holds" for r in mine), len(mine)))
    return out


def claim_cells(claims) -> list[str]:
    """The two table cells of a run's claims: the numbers that hold, and those that fail."""
    return [" ".join(str(c.number) for c in claims if c.status == status)
            for status in ("holds", "fails")]


def claims_footer(rows, held: int) -> str:
    """Per group (the rows' first cell), the claims held summed over its rows (seeds), from
    the :func:`claim_cells` in columns ``held`` and ``held + 1``, and claim by claim.

    Examples
    --------
    >>> rows = [["a", "1", "1 2 8", "3"], ["a", "2", "1 8", "2 3"]]
    >>> claims_footer(rows, 2)
    'Claims held, summed over seeds: a 5 of 8 (claim 1: 2/2, 2: 1/2, 3: 0/2, 8: 2/2).'
    """
    out = []
    for name in dict.fromkeys(r[0] for r in rows):
        mine = [r for r in rows if r[0] == name]
        have = [set(r[held].split()) for r in mine]
        judged = [h | set(r[held + 1].split()) for h, r in zip(have, mine)]
        nums = sorted(set().union(*judged), key=int)
        per = ", ".join(f"{'claim ' if i == 0 else ''}{k}: {sum(k in h for h in have)}/"
                        f"{sum(k in j for j in judged)}" for i, k in enumerate(nums))
        out.append(f"{name} {sum(map(len, have))} of {sum(map(len, judged))} ({per})")
    return "Claims held, summed over seeds: " + "; ".join(out) + "."


def run_parallel(d: dict, work, start=None):
    """Run the config dict ``d`` into the run directory ``work`` with its branches in
    parallel (one worker process per branch, at most the cores, started in ``start``'s
    order, as the demo); returns (the validated config, the loaded run)."""
    from spongemem.protocol import parse_config
    from spongemem.protocol.branches import default_workers, run_branches
    from spongemem.results.rundir import load_run

    cfg = parse_config(d)
    run_branches(cfg, work, workers=default_workers(cfg), start=start)
    return cfg, load_run(work)


def run_study(doc: str, name: str, title: str, sizes: str, columns, rows, footer=None):
    """The command line the studies share: ``--out DIR`` (default the shipped ``results/``),
    a header with the machine and ``sizes``, one timed Markdown row per item of ``rows`` (an
    iterable of cell-string lists, computed as it is consumed) and ``NAME.md`` written at the
    end, with the line ``footer(rows)`` appended when given; returns DIR."""
    import argparse
    import os
    from pathlib import Path
    import platform
    import time

    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    head = f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; {sizes}"
    print(head, flush=True)
    table = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    done = []
    t0 = time.time()
    for cells in rows:
        done.append(cells)
        table.append("| " + " | ".join(cells) + " |")
        print(table[-1], f"({time.time() - t0:.0f} s)", flush=True)
    text = [f"# {title} (`python -m spongemem.studies.{name}`)", "", head, "", *table]
    if footer is not None:
        text += ["", footer(done)]
    (args.out / f"{name}.md").write_text("\n".join(text) + "\n")
    print(f"wrote {args.out / f'{name}.md'}")
    return args.out
