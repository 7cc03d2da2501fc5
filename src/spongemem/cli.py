"""Command line: ``spongemem demo | run | sweep | analyse | plot | init | fit | rig (run | check | init)``.

Exit codes (CONVENTIONS): 0 success, 2 bad input (one line naming the field, no traceback),
1 internal or physical failure, 130 interrupted (everything finished is kept on disk).
"""
from __future__ import annotations

import os
from pathlib import Path
import signal
import sys

import typer

from spongemem import __version__
from spongemem.errors import InputError, PassThroughError

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="spongemem: frictional soft-rod networks and their mechanical memory.")


def _version(value: bool):
    if value:
        typer.echo(f"spongemem {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                       help="Print the version and exit.")):
    pass


def _fail(msg: str, code: int):
    typer.echo(f"error: {msg}", err=True)
    raise typer.Exit(code)


class _Interrupt:
    """SIGINT handler that also remembers the signal: Python can swallow the
    KeyboardInterrupt when it lands in a garbage-collector callback ("Exception ignored"), and
    the run must still stop at the next chance."""

    def __init__(self):
        self.hit = False

    def __call__(self, signum, frame):
        self.hit = True
        raise KeyboardInterrupt

    def check(self):
        if self.hit:
            raise KeyboardInterrupt


def _workers(value: int | None, *cfgs) -> int:
    """``--workers``: an integer >= 1; None: one per branch of the configs, at most the
    cores."""
    from spongemem.protocol.branches import default_workers

    if value is None:
        return default_workers(*cfgs)
    if value < 1:
        _fail(f"--workers: must be an integer >= 1, got {value}", 2)
    return value


_WORKERS_HELP = ("Processes for the config's branches (the steps from one reset to the next), "
                 "an integer >= 1; the run directory is the same as with 1.")


def _out_dir(out: Path) -> bool:
    """``--out`` must be (or become) a writable directory: else the one-line error, exit 2.
    Returns whether it was created here (a run that fails on its input before writing
    anything leaves no directory behind)."""
    if out.exists() and not out.is_dir():
        _fail(f"--out: {out} exists and is not a directory", 2)
    created = not out.exists()
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        _fail(f"--out: cannot create {out} ({exc.strerror or exc})", 2)
    if not os.access(out, os.W_OK | os.X_OK):
        _fail(f"--out: {out} is not writable", 2)
    return created


def _execute(cfg, out: Path, title: str, workers: int = 1, start=None, wide=None):
    """Run a config with a progress bar, then write plots and report and print the cycles;
    ``wide``: a second config (the demo's wide sample) run into ``out/wide`` beside it, its
    branches and the first's in one pool, ``start`` then (run, branch) pairs."""
    created = _out_dir(out)
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from spongemem.protocol.branches import run_branches, run_many

    from spongemem.demo import WIDE

    if wide is None and (out / WIDE / "results.h5").is_file():
        # a wide-sample run an earlier demo left here would decide this run's claim 7
        import shutil
        shutil.rmtree(out / WIDE)
    con = Console()
    latch = _Interrupt()
    previous = signal.signal(signal.SIGINT, latch)

    def progress(f, text):
        latch.check()
        prog.update(task, completed=f, description=text)

    try:
        with Progress(TextColumn("[bold]{task.description:<18}"), BarColumn(),
                      TextColumn("{task.percentage:>5.1f} %"), TimeElapsedColumn(),
                      console=con, transient=False) as prog:
            task = prog.add_task(title, total=1.0)
            try:
                if wide is None:
                    run_branches(cfg, out, progress=progress, workers=workers, start=start)
                else:
                    run_many([(cfg, out), (wide, out / WIDE)], progress, workers, start)
            except InputError:
                prog.live.transient = True      # the error's one line, without a bar above
                raise
            latch.check()
    except InputError as exc:
        if created and not any(out.iterdir()):
            out.rmdir()
        _fail(str(exc), 2)
    except (KeyboardInterrupt, PassThroughError) as exc:
        if isinstance(exc, PassThroughError) and not latch.hit:
            _fail(f"{exc} (the run so far is kept in {out})", 1)
        typer.echo(f"interrupted: the finished cycles are kept in {out}", err=True)
        raise typer.Exit(130)
    finally:
        signal.signal(signal.SIGINT, previous)
    _plot(out, con)


def _plot(out: Path, con=None, extra: str = ""):
    from rich.console import Console
    from rich.table import Table

    from spongemem.demo import NAMES, WIDE
    from spongemem.demo_notes import SUMMARY, report_appendix
    from spongemem.plots.figures import plot_run
    from spongemem.results.report import HEADER, _g, cycle_table, write_report
    from spongemem.results.rundir import load_run

    con = con or Console()
    run = load_run(out)
    figs = plot_run(run)
    wide = None
    if (out / WIDE / "results.h5").is_file():
        # a run with a wide-sample run inside (the demo's): its own figures and report, and
        # it decides claim 7 of this one
        wide = load_run(out / WIDE)
        write_report(wide, plot_run(wide))
    appendix = notes = ""
    if run["attrs"].get("config", {}).get("name") in NAMES:
        # a demo's report, drawn by `demo` or redrawn by `plot`, closes with its summary;
        # the notes and the studies' tables go beside it (notes.md), with the study
        # figures they link
        from spongemem.studies import copy_shipped_figures

        appendix, notes = SUMMARY, report_appendix()
        copy_shipped_figures(out)
    from spongemem.analysis.claims import evaluate

    claims = evaluate(run, wide)
    rep = write_report(run, figs, extra, appendix, wide, notes, claims)
    # the console gets the columns that decide the paper's claims, narrow enough for 80
    # columns; report.md has them all
    from rich import box

    short = {"cycle": "#", "protocol": "prot.", "I_d surface (mm)": "I_d (mm)"}
    # (several indenters: one row each per cycle, so the table names them)
    several = len(set(run["cycles"].get("indenter", []))) > 1
    keep = [HEADER.index(h) for h in ("cycle", "protocol") + ("indenter",) * several
            + ("gamma", "mu", "I_c (mm)", "I_d surface (mm)", "I_d/I_c", "dE (nJ)", "D (mm)",
               "F_max (mN)")]
    # no padding: the box's blank separators are the gaps between columns
    t = Table(title=f"cycles ({out})", box=box.SIMPLE_HEAD, padding=(0, 0))
    for q in keep:
        t.add_column(short.get(HEADER[q], HEADER[q]).replace(" (", "\n("), justify="right",
                     no_wrap=True)
    for row in cycle_table(run):
        t.add_row(*[row[q] for q in keep])
    con.print(t)
    comp = run["summary"]["compression"]
    con.print(f"compression: gamma_c = {_g(comp['gamma_c'], '{:.3g}')}, plateau = "
              f"{_g(comp['plateau_stress'], '{:.3g} Pa')}, densification = "
              f"{_g(comp['densification_gamma'], '{:.3g}')}")
    if wide is not None:
        wc = wide["cycles"]
        con.print(f"wide sample ({out / WIDE}): " + ", ".join(
            f"gamma = {g:.2f}: D = {_g(D * 1e3, '{:.3f}')} +- {_g(e * 1e3, '{:.3f}')} mm"
            for g, D, e in zip(wc["gamma"], wc["D"], wc["D_err"])))
    by = {}
    for c in claims:
        by.setdefault(c.status, []).append(str(c.number))
    con.print("paper's claims: " + "; ".join(f"{k} {', '.join(v)}" for k, v in by.items()
                                             if v) + " (report: the evidence)")
    con.print(f"report: {rep}")
    return run


@app.command()
def demo(out: Path = typer.Option(Path("spongemem-demo"), "--out", help="Run directory to write."),
         quick: bool = typer.Option(False, help="A smaller, faster network, without the wide "
                                    "sample (for a first look)."),
         seed: int = typer.Option(1, "--seed", help="Network seed, an integer >= 0 (the "
                                  "report's seed table compares 1, 2 and 3)."),
         workers: int = typer.Option(None, "--workers", help=_WORKERS_HELP + " Default: one "
                                     "per branch (7, 5 without the wide sample), at most the "
                                     "cores."),
         wide: bool = typer.Option(True, "--wide/--no-wide", help="Also run the wide sample "
                                   "(28 x 8 cells, into OUT/wide) on which claim 7 measures "
                                   "the dent's decay length D; about 40-50 s of the demo's 95-111 "
                                   "on a 2-core VM.")):
    """The paper's experiment on the embedded default network: elastic and plastic P2,
    release and re-compression (the erase check), plastic P1, and the plastic P2 again with
    mu = 0, and the plastic P2 quasi-statically (five branches), and a cycle in each state
    on a wide sample (two more), all in parallel on the cores there are."""
    from spongemem.demo import BRANCH_START, DEMO_START, demo_config, wide_config

    if seed < 0:
        _fail(f"--seed: must be an integer >= 0, got {seed}", 2)
    cfg = demo_config(quick=quick, seed=seed)
    if quick or not wide:
        _execute(cfg, out, "demo", workers=_workers(workers, cfg), start=BRANCH_START)
    else:
        wcfg = wide_config(seed)
        _execute(cfg, out, "demo", workers=_workers(workers, cfg, wcfg), start=DEMO_START,
                 wide=wcfg)


@app.command()
def run(config: Path = typer.Argument(..., help="TOML config (see `spongemem init`)."),
        out: Path = typer.Option(..., "--out", help="Run directory to write."),
        workers: int = typer.Option(1, "--workers", help=_WORKERS_HELP)):
    """Run the protocol steps of CONFIG and write the run directory OUT."""
    from spongemem.protocol.config import load_config

    try:
        cfg = load_config(config)
    except InputError as exc:
        _fail(str(exc), 2)
    _execute(cfg, out, cfg.name, workers=_workers(workers, cfg))


@app.command()
def sweep(config: Path = typer.Argument(..., help="TOML config of one point (see `spongemem init`)."),
          grid: list[str] = typer.Option([], "--grid", help="NAME=START:STOP:COUNT (inclusive) or "
                                         "NAME=V1,V2,..., repeatable; NAME: gamma (every compress "
                                         "and p1 strain), mu (rod-rod, or the model's mu) or a "
                                         "config path such as contact.mu, steps[2].gamma."),
          seeds: int = typer.Option(1, "--seeds", help="Replicates per point: network.seed = "
                                    "seed, seed + 1, ..."),
          out: Path = typer.Option(..., "--out", help="Sweep directory (re-running resumes it)."),
          scheduler: str = typer.Option(None, "--scheduler", help="Address of a running Dask "
                                        "scheduler (default: a local cluster)."),
          workers: int = typer.Option(None, "--workers", help="Worker processes of the local "
                                      "cluster (default: all cores)."),
          point_plots: bool = typer.Option(True, "--point-plots/--no-point-plots",
                                           help="Draw each point's figures and report.")):
    """Run CONFIG over a grid of parameters on Dask: one run directory per point in
    OUT/points/, the table OUT/table.csv, the manifest OUT/sweep.json and the memory phase
    diagram in OUT/plots/. Finished points are skipped when the command is run again;
    exit code 1 when a point failed."""
    from spongemem.sweep.command import sweep_command

    try:
        man = sweep_command(config, grid, seeds, out, scheduler=scheduler, workers=workers,
                            point_plots=point_plots)
    except InputError as exc:
        _fail(str(exc), 2)
    except KeyboardInterrupt:
        typer.echo(f"interrupted: finished points are kept in {out}; run again to resume",
                   err=True)
        raise typer.Exit(130)
    if man["counts"]["failed"]:
        raise typer.Exit(1)


@app.command()
def plot(run_dir: Path = typer.Argument(..., help="A run directory.")):
    """(Re)draw the figures and the report of a run directory."""
    if not (run_dir / "summary.json").is_file() or not (run_dir / "results.h5").is_file():
        _fail(f"run_dir: {run_dir} is not a run directory (summary.json and results.h5 needed)", 2)
    try:
        _plot(run_dir)
    except (OSError, KeyError, ValueError) as exc:
        _fail(f"run_dir: cannot read {run_dir} ({exc})", 2)


def _analyse_into(data: Path, calibration: Path, out: Path, fmt: str = "auto",
                  over: dict | None = None, force: bool = False):
    """Analyse a rig record into the run directory ``out`` (validated before ``out`` is
    created), then draw its plots and report."""
    from spongemem.data import analyse_file
    from spongemem.data.output import check_out, write_run

    try:
        check_out(out, force)
        rec, cfg, an = analyse_file(data, calibration, fmt, over)
        write_run(an, rec, cfg, out, replace=force)
    except InputError as exc:
        _fail(str(exc), 2)
    _plot(out)


@app.command()
def analyse(data: Path = typer.Argument(..., help="Rig record: plain CSV or a PyMeasure results file."),
            calibration: Path = typer.Option(..., "--calibration",
                                             help="Calibration/mapping TOML (sensor offsets in V, gains in N/V)."),
            out: Path = typer.Option(..., "--out", help="Run directory to write (must not exist)."),
            fmt: str = typer.Option("auto", "--format", help="csv, pymeasure or auto."),
            column: list[str] = typer.Option([], "--column",
                                             help="ROLE=NAME column mapping, repeatable; roles: time, "
                                                  "plate, indenter, plate_voltage, indenter_voltage."),
            L0: float = typer.Option(None, "--L0", help="Uncompressed sample width in m."),
            indenter_axis: str = typer.Option(None, "--indenter-axis",
                                              help="up or down: the direction in which the indenter-stage position increases."),
            smooth: int = typer.Option(None, "--smooth",
                                       help="Savitzky-Golay window for the forces (odd, samples; default none)."),
            force: bool = typer.Option(False, "--force", help="Replace an existing run directory OUT.")):
    """Analyse a measured rig record DATA into the run directory OUT (same files as a simulated
    run). Everything is validated before OUT is created."""
    over: dict = {}
    for item in column:
        role, eq, name = item.partition("=")
        if not eq or not name.strip():
            _fail(f"--column: expected ROLE=NAME, got '{item}'", 2)
        over.setdefault("columns", {})[role.strip()] = name.strip()
    for table, key, value in (("geometry", "L0", L0), ("geometry", "indenter_axis", indenter_axis),
                              ("processing", "smooth", smooth)):
        if value is not None:
            over.setdefault(table, {})[key] = value
    _analyse_into(data, calibration, out, fmt, over, force)


@app.command()
def init(path: Path = typer.Argument(Path("spongemem.toml"), help="Where to write the example "
                                     "('-': print it)."),
         force: bool = typer.Option(False, help="Overwrite an existing file.")):
    """Write a commented example config."""
    from spongemem.protocol.config import example_config

    if str(path) == "-":
        typer.echo(example_config(), nl=False)
        return
    if path.exists() and not force:
        _fail(f"path: {path} exists (use --force to overwrite)", 2)
    try:
        path.write_text(example_config())
    except OSError as exc:
        _fail(f"path: cannot write {path} ({exc.strerror or exc})", 2)
    typer.echo(f"wrote {path}")


@app.command()
def fit(run_dir: Path = typer.Argument(..., help="A run directory (simulated or analysed), or a "
                                        "measured rig record (then --calibration)."),
        model: str = typer.Option("chain", help="block, chain or preisach."),
        gamma: float = typer.Option(None, help="Fit the cycles at this strain (default: the largest)."),
        mu: float = typer.Option(None, help="... and this friction coefficient (default: the largest)."),
        indenter: str = typer.Option(None, help="Indenter name (default: the first)."),
        calibration: Path = typer.Option(None, "--calibration",
                                         help="For a rig record: its calibration TOML (as for analyse)."),
        out: Path = typer.Option(None, "--out", help="For a rig record: the run directory to analyse "
                                 "it into (default: RECORD's name + '-run' beside it).")):
    """Fit a reduced model to the F-I loops of a run; writes fit_MODEL.json and plots/fit_MODEL.png.
    A rig record is first analysed (as `spongemem analyse`) into a run directory."""
    from spongemem.models.fit_run import fit_run, write_fit
    from spongemem.results.rundir import load_run

    if run_dir.is_file():
        if calibration is None:
            _fail(f"--calibration: needed to fit the rig record {run_dir}", 2)
        dest = out or run_dir.with_name(run_dir.stem + "-run")
        _analyse_into(run_dir, calibration, dest)
        run_dir = dest

    if not (run_dir / "summary.json").is_file() or not (run_dir / "results.h5").is_file():
        _fail(f"run_dir: {run_dir} is not a run directory (summary.json and results.h5 needed)", 2)
    try:
        run = load_run(run_dir)
        res, depth, force, state = fit_run(run, model, gamma, mu, indenter)
    except InputError as exc:
        _fail(str(exc), 2)
    jp, pp = write_fit(run_dir, res, depth, force, state, model)
    typer.echo(f"{state['cycles']} cycles at gamma = {state['gamma']:.3f}, mu = {state['mu']:g}")
    typer.echo(res.summary())
    typer.echo(f"wrote {jp} and {pp}")


rig_app = typer.Typer(no_args_is_help=True, help="The bench of the paper (section 2): the same "
                      "protocol steps on motorized stages and two Keithley 2010 multimeters.")
app.add_typer(rig_app, name="rig")


@rig_app.command("run")
def rig_run(config: Path = typer.Argument(..., help="Rig config TOML (see `spongemem rig init`)."),
            out: Path = typer.Option(..., "--out", help="Run directory to write (must not exist)."),
            force: bool = typer.Option(False, "--force", help="Replace an existing run directory OUT.")):
    """Run the protocol steps of CONFIG on the bench, streaming every sample to
    OUT/rig_record.csv, then analyse it into OUT as `spongemem analyse` does. On a limit breach,
    an instrument error, a timeout or Ctrl-C the plates stop, the indenter retracts and what was
    measured is kept (exit 1, or 130 for Ctrl-C)."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from spongemem.rig import load_rig_config, run_rig
    from spongemem.rig.instruments import InstrumentError

    try:
        cfg = load_rig_config(config)
    except InputError as exc:
        _fail(str(exc), 2)
    con = Console()
    try:
        with Progress(TextColumn("[bold]{task.description:<18}"), BarColumn(),
                      TextColumn("{task.percentage:>5.1f} %"), TimeElapsedColumn(),
                      console=con, transient=False) as prog:
            task = prog.add_task(cfg.name, total=1.0)
            res = run_rig(cfg, out, force=force, progress=lambda f, text: prog.update(
                task, completed=f, description=text))
    except InputError as exc:
        _fail(f"{exc} (nothing moved)", 2)
    except InstrumentError as exc:
        _fail(f"instrument error: {exc} (nothing moved)", 1)
    except KeyboardInterrupt:
        _fail("interrupted before the run started (nothing moved)", 130)
    if res.analysis is not None:
        _plot(out, con, extra="" if res.fault is None else f"**Run stopped early:** {res.fault}")
    else:
        con.print(f"not analysed: {res.analysis_error}")
    if res.fault is not None:
        _fail(res.message(), res.code)
    if res.analysis is None and any(c.type in ("indent", "p1", "p2") for c in cfg.protocol.steps):
        _fail(f"the run completed but its record could not be analysed ({res.analysis_error}); "
              f"{res.samples} samples kept in {res.record}", 1)
    con.print(res.message())


@rig_app.command("check")
def rig_check(config: Path = typer.Argument(..., help="Rig config TOML.")):
    """Talk to each instrument of CONFIG - identify it, take one reading of each multimeter,
    read each stage's position - and print what was found. Nothing is moved."""
    from spongemem.rig import load_rig_config
    from spongemem.rig.bench import check_bench, open_bench
    from spongemem.rig.instruments import InstrumentError

    try:
        cfg = load_rig_config(config)
        bench = open_bench(cfg)
    except InputError as exc:
        _fail(str(exc), 2)
    except InstrumentError as exc:
        _fail(f"instrument error: {exc}", 1)
    try:
        rows = check_bench(cfg, bench)
    finally:
        bench.close()
    for r in rows:
        found = f"{r.get('identity', '?')}: {r['text']}" if r["ok"] else f"FAILED: {r['error']}"
        typer.echo(f"{r['kind']:<10} {r['name']:<8} {r['address']:<22} {found}")
    typer.echo(f"{cfg.backend} bench; nothing was moved")
    bad = [f"{r['name']} {r['kind']}" for r in rows if not r["ok"]]
    if bad:
        _fail(f"{len(bad)} instrument(s) did not answer properly: {', '.join(bad)}", 1)


@rig_app.command("init")
def rig_init(path: Path = typer.Argument(Path("rig.toml"), help="Where to write the example."),
             force: bool = typer.Option(False, help="Overwrite an existing file.")):
    """Write a commented example rig config: a simulated bench (no hardware needed), with the
    settings to change for the real one."""
    from spongemem.rig.config import EXAMPLE

    if path.exists() and not force:
        _fail(f"path: {path} exists (use --force to overwrite)", 2)
    path.write_text(EXAMPLE)
    typer.echo(f"wrote {path}; try: spongemem rig check {path} && "
               f"spongemem rig run {path} --out rig-run")


def main():
    try:
        app()
    except InputError as exc:  # pragma: no cover - commands catch their own
        typer.echo(f"error: {exc}", err=True)
        sys.exit(2)


if __name__ == "__main__":
    main()
