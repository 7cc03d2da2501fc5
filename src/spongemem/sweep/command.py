"""``spongemem sweep``: validate the grid, run it on Dask with a progress bar, then write the
table and the figures and print what failed."""
from __future__ import annotations

from pathlib import Path

from spongemem.errors import InputError


def sweep_command(config: Path, grid: list[str], seeds: int, out: Path, *,
                  scheduler: str | None = None, workers: int | None = None,
                  point_plots: bool = True, console=None) -> dict:
    """Run the sweep and return its manifest. Raises :class:`InputError` for bad input
    (before anything is written) and ``KeyboardInterrupt`` when interrupted."""
    from rich.console import Console
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                               TimeElapsedColumn, TimeRemainingColumn)

    from spongemem.protocol.config import load_config
    from spongemem.sweep.execute import check_cluster, run_sweep, sweep_info
    from spongemem.sweep.grid import build_points
    from spongemem.sweep.plots import plot_sweep
    from spongemem.sweep.table import TABLE, gather, write_table

    con = console or Console()
    cfg = load_config(config)
    axes, points = build_points(cfg, grid, seeds)
    check_cluster(scheduler, workers)
    if out.exists() and not out.is_dir():
        raise InputError("--out", f"{out} exists and is not a directory")
    shape = " x ".join([f"{len(a.values)} {a.name}" for a in axes] + [f"{seeds} seed(s)"])
    what = f"reduced model '{cfg.model.kind}'" if cfg.model is not None else "network"
    con.print(f"sweep of {cfg.name} ({what}): {shape} = {len(points)} points -> {out}")
    if cfg.model is not None and seeds > 1:
        con.print("note: a reduced model has no randomness; its seeds are identical replicates")
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), TimeRemainingColumn(), console=con) as prog:
        task = prog.add_task("sweep", total=len(points))

        def report(done, failed, total, reused):
            prog.update(task, completed=done + failed,
                        description=f"sweep ({done} done, {reused} reused, {failed} failed)")

        man = run_sweep(axes, points, out, info=sweep_info(config, cfg), scheduler=scheduler,
                        workers=workers, point_plots=point_plots, progress=report)
    rows = gather(out, man)
    table = write_table(out / TABLE, rows, [a.name for a in axes])
    figs = plot_sweep(out, rows, man)
    c = man["counts"]
    reused = sum(p["reused"] for p in man["points"])
    con.print(f"{c['done']} points done ({reused} reused from an earlier run), "
              f"{c['failed']} failed; table: {table} ({len(rows)} rows)")
    if figs:
        con.print(f"plots: {', '.join(str(f) for f in figs)}")
    for p in man["points"]:
        if p["status"] == "failed":
            con.print(f"[red]failed[/red] {p['id']}: {p['error']}", soft_wrap=True,
                      markup=True, highlight=False)
    return man
