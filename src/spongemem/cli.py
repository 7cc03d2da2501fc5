"""Command line: ``spongemem --version``, ``spongemem demo``.

Bad input exits with code 2 and a one-line message naming the parameter; internal errors
exit with code 1.
"""
from __future__ import annotations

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


@app.command()
def demo(gamma: float = typer.Option(0.5, help="Plate strain gamma of the plastic state, in [0, 0.9)."),
         mu: float = typer.Option(0.5, help="Friction coefficient (rods, plates, floor, indenter), >= 0."),
         depth: float = typer.Option(1.5, help="Indentation depth I_c in rod lengths, > 0."),
         nx: int = typer.Option(10, help="Honeycomb cells along x, >= 2."),
         ny: int = typer.Option(5, help="Honeycomb cells vertically, >= 2.")):
    """Compress the default network, indent it once, withdraw, print the force and the dent."""
    from rich.console import Console
    from rich.progress import Progress
    from rich.table import Table

    from spongemem.demo import run_demo
    from spongemem.errors import require

    try:
        require(mu >= 0, "mu", f"must be >= 0, got {mu}")
        require(nx >= 2, "nx", f"must be >= 2, got {nx}")
        require(ny >= 2, "ny", f"must be >= 2, got {ny}")
        with Progress(transient=True) as prog:
            task = prog.add_task("demo", total=1.0)
            res = run_demo(nx, ny, gamma, depth, mu,
                           progress=lambda phase, frac: prog.update(
                               task, completed=frac, description=phase))
    except InputError as exc:
        _fail(str(exc), 2)
    except PassThroughError as exc:
        _fail(str(exc), 1)
    con = Console()
    t = Table(title=f"spongemem demo: {nx} x {ny} honeycomb, l = 0.5 mm, r = 0.05 mm, mu = {mu}")
    for col in ("gamma", "sigma_plate (Pa)", "I_c (mm)", "F_max (mN)", "F_min (mN)",
                "I_d force (mm)", "I_d surface (mm)"):
        t.add_column(col)
    idf = "-" if res.I_d_force is None else f"{res.I_d_force * 1e3:.3f}"
    t.add_row(f"{res.gamma:.3f}", f"{res.sigma_plate:.4g}", f"{res.I_c * 1e3:.3f}",
              f"{res.force.max() * 1e3:.4f}", f"{res.force.min() * 1e3:.4f}", idf,
              f"{res.I_d_surface * 1e3:.4f}")
    con.print(t)
    con.print(f"I_d (surface) / I_c = {res.I_d_surface / res.I_c:.3f}   ({res.seconds:.1f} s)")


def main():
    try:
        app()
    except InputError as exc:  # pragma: no cover - commands catch their own
        typer.echo(f"error: {exc}", err=True)
        sys.exit(2)


if __name__ == "__main__":
    main()
