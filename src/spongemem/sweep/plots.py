"""Figures of a sweep (matplotlib, SI units on the axes), PNG + PDF in ``DIR/plots/``.

- ``phase_diagram``: the memory phase diagram, I_d (surface) / I_c over (gamma, mu): a colour
  map of the mean over cycles, seeds and any other grid axes, with the elastic/plastic
  boundary I_d/I_c = ``BOUNDARY`` drawn as a contour and the compression's gamma_c per mu
  as markers; beside it I_d/I_c against gamma, one line per mu, error bars one standard
  deviation over the seeds (and other axes).
- ``compression``: gamma_c and the plateau stress against mu, mean +- std over seeds and
  gammas.
- ``dissipation``: the dissipated energy per cycle over (gamma, mu), laid out as the phase
  diagram.

The horizontal axis is ``gamma`` when the grid has it (else the first axis) and the second
axis is ``mu`` (or ``contact.mu`` / ``model.params.mu``, else the next axis); a grid of one
axis gives line plots only, a grid of none plots against the seed. Failed points are marked
with a red x on the maps.
"""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from spongemem.sweep.table import grid_column  # noqa: E402

BOUNDARY = 0.1    # I_d/I_c separating the elastic (no memory) from the plastic state
_MU = ("mu", "contact.mu", "model.params.mu")
UNITS = {"gamma": "-", "mu": "-", "mu_k": "-", "plate_mu": "-", "floor_mu": "-", "nu": "-",
         "inertial_number": "-", "stiffness": "-", "tangential": "-", "beta": "-",
         "perturbation": "-", "disorder": "-", "radius_spread": "-", "rtol": "-",
         "nx": "cells", "ny": "cells", "segments": "-", "l": "m", "r": "m", "width": "m",
         "height": "m", "diameter": "m", "x": "m", "depth": "m", "step": "m", "a": "m",
         "E": "Pa", "rho": "kg/m$^3$", "tau": "s", "time": "s", "gravity": "m/s$^2$",
         "damping": "1/s", "k": "N/m", "k_c": "N/m", "k_e": "N/m", "k0": "N/m",
         "f_plate": "N", "gamma_c": "-", "seed": None}
_NAMES = {"gamma": "strain $\\gamma$", "mu": "friction $\\mu$", "contact.mu": "rod-rod $\\mu$",
          "model.params.mu": "model $\\mu$"}


def label(name: str) -> str:
    """Axis label of a grid axis, with its SI unit when known."""
    unit = UNITS.get(name.split(".")[-1].split("]")[-1])
    text = _NAMES.get(name, name)
    return f"{text} ({unit})" if unit else text


def pick_axes(names: list[str]) -> tuple[str, str | None]:
    """The horizontal axis (gamma or the first) and the second axis (mu or the next)."""
    if not names:
        return "seed", None
    x = "gamma" if "gamma" in names else names[0]
    rest = [n for n in names if n != x]
    y = next((n for n in _MU if n in rest), rest[0] if rest else None)
    return x, y


def _num(v) -> float:
    try:
        f = float(v)
    except (TypeError, ValueError):
        return math.nan
    return f if math.isfinite(f) else math.nan


def _key(row, name):
    return row["seed"] if name == "seed" else row[grid_column(name)]


def per_point(rows: list[dict], value) -> dict:
    """{point id: (row of its first cycle, mean of ``value(row)`` over its cycles)}."""
    acc: dict = {}
    for r in rows:
        v = _num(value(r))
        head, vals = acc.setdefault(r["point"], (r, []))
        if math.isfinite(v):
            vals.append(v)
    return {p: (h, float(np.mean(v)) if v else math.nan) for p, (h, v) in acc.items()}


def aggregate(rows: list[dict], value, x: str, y: str | None) -> dict:
    """{(x value, y value): (mean, std, n)} of the per-point means of ``value`` over the
    seeds and the other grid axes (std with ddof = 1, 0 for a single point)."""
    groups: dict = {}
    for head, v in per_point(rows, value).values():
        if math.isfinite(v):
            groups.setdefault((_key(head, x), _key(head, y) if y else None), []).append(v)
    return {k: (float(np.mean(v)), float(np.std(v, ddof=1)) if len(v) > 1 else 0.0, len(v))
            for k, v in groups.items()}


def ratio(row):
    Ic, Id = _num(row.get("I_c")), _num(row.get("I_d_surface"))
    return Id / Ic if Ic > 0 else math.nan


def energy(row):
    return row.get("dissipated_energy")


def _positions(values):
    """Numeric positions for axis values (categories get 0, 1, ...) and tick labels."""
    nums = [_num(v) for v in values]
    if all(math.isfinite(n) for n in nums):
        return nums, None
    return list(range(len(values))), [str(v) for v in values]


def _lines(ax, agg, x, y, ylabel, xs, ys):
    px, ticks = _positions(xs)
    for j, yv in enumerate(ys):
        pts = [(p, agg[(xv, yv)]) for p, xv in zip(px, xs) if (xv, yv) in agg]
        if not pts:
            continue
        ax.errorbar([p for p, _ in pts], [m for _, (m, s, n) in pts],
                    yerr=[s for _, (m, s, n) in pts], marker="o", ms=3, lw=0.9, capsize=2,
                    color=plt.cm.viridis(j / max(1, len(ys) - 1)) if y else "k",
                    label=f"{y} = {yv}" if y else None)
    if ticks:
        ax.set_xticks(px, ticks)
    ax.set_xlabel(label(x))
    ax.set_ylabel(ylabel)
    if y and len(ys) <= 12:
        ax.legend()


def _grid(agg, xs, ys):
    Z = np.full((len(ys), len(xs)), np.nan)
    for i, yv in enumerate(ys):
        for j, xv in enumerate(xs):
            if (xv, yv) in agg:
                Z[i, j] = agg[(xv, yv)][0]
    return Z


def _sorted_values(rows, name, manifest):
    vals = []
    if name == "seed":
        vals = manifest["seeds"] if manifest else sorted({r["seed"] for r in rows})
    elif manifest:
        vals = next(g["values"] for g in manifest["grid"] if g["name"] == name)
    else:
        vals = list(dict.fromkeys(_key(r, name) for r in rows))
    pos, ticks = _positions(vals)
    return [v for _, v in sorted(zip(pos, vals))] if ticks is None else vals


def _map_figure(rows, manifest, x, y, value, vlabel, title, gamma_c=None, boundary=True):
    xs = _sorted_values(rows, x, manifest)
    ys = _sorted_values(rows, y, manifest) if y else [None]
    agg = aggregate(rows, value, x, y)
    two_d = y is not None and len(xs) > 1 and len(ys) > 1
    fig, axes = plt.subplots(1, 2 if two_d else 1, figsize=(7.2 if two_d else 3.6, 2.8))
    axes = np.atleast_1d(axes)
    if two_d:
        ax = axes[0]
        px, xt = _positions(xs)
        py, yt = _positions(ys)
        Z = _grid(agg, xs, ys)
        m = ax.pcolormesh(px, py, np.ma.masked_invalid(Z), shading="nearest", cmap="viridis")
        fig.colorbar(m, ax=ax, label=vlabel)
        R = _grid(aggregate(rows, ratio, x, y), xs, ys)
        if boundary and np.nanmin(R, initial=np.inf) < BOUNDARY < np.nanmax(R, initial=-np.inf):
            cs = ax.contour(px, py, np.ma.masked_invalid(R), levels=[BOUNDARY], colors="w",
                            linewidths=1.2)
            ax.clabel(cs, fmt=f"$I_d/I_c$ = {BOUNDARY:g}", fontsize=6)
        if gamma_c:
            g = [(py[ys.index(k)], v) for k, v in gamma_c.items() if k in ys]
            ax.errorbar([v[0] for _, v in g], [p for p, _ in g], xerr=[v[1] for _, v in g],
                        fmt="D", ms=3, color="w", mec="k", lw=0.8, capsize=2,
                        label="$\\gamma_c$ ($\\sigma$-$\\gamma$)")
            ax.legend(loc="lower right", framealpha=0.6)
        failed = [p for p in (manifest or {}).get("points", []) if p["status"] == "failed"]
        for p in failed:
            kx = p["seed"] if x == "seed" else p["params"].get(x)
            if kx in xs and p["params"].get(y) in ys:
                ax.plot(px[xs.index(kx)], py[ys.index(p["params"][y])], "x", color="r", ms=6)
        if xt:
            ax.set_xticks(px, xt)
        if yt:
            ax.set_yticks(py, yt)
        ax.set_xlabel(label(x))
        ax.set_ylabel(label(y))
        ax.set_title(title)
    ax = axes[-1]
    _lines(ax, agg, x, y, vlabel, xs, ys)
    if boundary and value is ratio:
        ax.axhline(BOUNDARY, ls=":", color="0.5", lw=0.8)
    if gamma_c and x == "gamma" and not two_d:
        for v in gamma_c.values():
            ax.axvspan(v[0] - v[1], v[0] + v[1], color="C3", alpha=0.15, lw=0)
            ax.axvline(v[0], color="C3", ls="--", lw=0.8)
    if not two_d:
        ax.set_title(title)
    fig.tight_layout()
    return fig


def _gamma_c(rows, y) -> dict:
    """{y value (None without y): (mean, std)} of the compression's gamma_c over seeds and the
    other axes; empty when no point has one."""
    groups: dict = {}
    for head, v in per_point(rows, lambda r: r.get("gamma_c")).values():
        if math.isfinite(v):
            groups.setdefault(_key(head, y) if y else None, []).append(v)
    return {k: (float(np.mean(v)), float(np.std(v, ddof=1)) if len(v) > 1 else 0.0)
            for k, v in groups.items()}


def phase_diagram(rows, manifest, names):
    x, y = pick_axes(names)
    gc = _gamma_c(rows, y) if x == "gamma" else None
    return _map_figure(rows, manifest, x, y, ratio, "$I_d$ (surface) / $I_c$ (-)",
                       "memory phase diagram", gamma_c=gc)


def dissipation(rows, manifest, names):
    x, y = pick_axes(names)
    return _map_figure(rows, manifest, x, y, energy, "dissipated energy $\\Delta\\epsilon$ (J)",
                       "dissipation per cycle")


def compression(rows, manifest, names):
    x, y = pick_axes(names)
    along = y if y else x
    fig, axes = plt.subplots(1, 2, figsize=(7.2, 2.6))
    xs = _sorted_values(rows, along, manifest)
    for ax, key, lab in ((axes[0], "gamma_c", "$\\gamma_c$ (-)"),
                         (axes[1], "plateau_stress", "plateau stress (Pa)")):
        agg = aggregate(rows, lambda r, k=key: r.get(k), along, None)
        agg = {(k[0], None): v for k, v in agg.items()}
        if not agg:
            ax.text(0.5, 0.5, "no compression curve\n(reduced model)", ha="center",
                    va="center", transform=ax.transAxes)
            ax.set_xlabel(label(along))
            ax.set_ylabel(lab)
        else:
            _lines(ax, agg, along, None, lab, xs, [None])
    axes[0].set_title("critical strain")
    axes[1].set_title("plateau stress")
    fig.tight_layout()
    return fig


FIGURES = {"phase_diagram": phase_diagram, "compression": compression,
           "dissipation": dissipation}


def plot_sweep(out, rows: list[dict], manifest: dict) -> list[Path]:
    """Write the sweep figures to ``out/plots/NAME.png`` and ``.pdf``; returns the PNGs."""
    d = Path(out) / "plots"
    d.mkdir(parents=True, exist_ok=True)
    names = [g["name"] for g in manifest["grid"]]
    paths = []
    if not rows:
        return paths
    for name, fn in FIGURES.items():
        fig = fn(rows, manifest, names)
        for ext in ("png", "pdf"):
            fig.savefig(d / f"{name}.{ext}")
        plt.close(fig)
        paths.append(d / f"{name}.png")
    return paths
