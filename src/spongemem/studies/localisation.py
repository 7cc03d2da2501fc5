"""Dent localisation study (issue 3, claim 7): the decay length D of the dent profile in the
elastic and the plastic state, on samples wide enough to constrain it, at two heights.

The paper finds D(plastic) < D(elastic) (fig. 4). The demo's sample is too narrow for this
(the free surface beside its punch is about 2 D at gamma = 0.6), so the demo runs this
study's 28 x 8 cycles of its own seed beside it (:func:`spongemem.demo.wide_dict`, whose
config this study runs: on one numba thread, so that the numbers do not depend on the
cores). Here the demo's network, punch (flat, 4 l) and motion on a 28 cells wide honeycomb
(l = 0.5 mm, r/l = 0.16, L0 = 24.2 mm: at gamma = 0.6 the free surface beside the punch is
3.8 mm), 5 and 8 cells high; one cycle to I_c = 2 l at gamma = 0.1 and at 0.6 (rod-rod,
plate and floor mu = 0.5), five network seeds. D from h = I exp(-x/D) at the deepest point
(the paper's form) and from a free amplitude, with standard errors; the sample height H
(mean of the surface before the indentation), D / H, the free surface beside the punch in
units of D, and the RMS of h/I more than 2 l from the punch's edge (how much the surface
moves away from the dent; h > 0 is below the reference), and the floor gap after the cycle:
the largest height of the sample's underside above the floor over bands of 2 l
(:func:`~spongemem.analysis.surface.floor_gap`; a sample squeezed upward between the plates
arches or lifts off the floor). The two heights test where D comes from: a decay set by the
cells (open cells collapsing under the punch) does not change with H, one set by the layer
spreading the load over its thickness (a compacted, continuum-like layer on the floor) grows
with it. Run::

    python -m spongemem.studies.localisation [--out DIR]

It prints the machine and sizes and writes ``localisation.md`` and the profiles at the
deepest point, ``localisation.png`` (the paper's fig. 4c), into DIR (default the shipped
``results/``).
"""
from __future__ import annotations

from pathlib import Path
import tempfile

import numpy as np

from spongemem.analysis.observables import dent_profile
from spongemem.analysis.surface import floor_gap
from spongemem.demo import ELASTIC, PLASTIC, WIDE_CELLS, wide_dict
from spongemem.protocol import parse_config
from spongemem.protocol.runner import make_runner
from spongemem.studies import run_study
from spongemem.results.rundir import load_run

L = 5e-4
NX, HEIGHTS, PUNCH, SEEDS = WIDE_CELLS[0], (5, WIDE_CELLS[1]), 4 * L, (1, 2, 3, 4, 5)
PROFILES = []       # (ny, gamma, seed, distance (m), h / I, D (m)) of every run, for figure()


def state(ny, gamma, seed, work, mode="rate", kind="honeycomb"):
    """One cycle to 2 l at ``gamma`` on the NX x ``ny`` sample (``mode``: how the bodies move,
    the demo's rate or quasistatic; ``kind``: the network, the demo's honeycomb or the
    re-entrant one): the cycle's observables, the sample height (m) before the indentation and
    the free surface (m) between the punch's edge and the nearer plate."""
    d = wide_dict(seed, ny, (gamma,))
    d["solver"]["mode"] = mode
    d["network"]["kind"] = kind
    runner = make_runner(parse_config(d), work)
    runner.run()
    run = load_run(work)
    cyc = run["cycles"]
    c = {k: float(cyc[k][0]) for k in ("I_c", "I_d_surface", "D", "D_err", "D_free", "D_free_err",
                                        "A_free")}
    H = float(np.nanmean(cyc["reference"][0]))
    L0 = NX * 3 ** 0.5 * L
    dist, h = dent_profile(run["x"], cyc["reference"][0] - cyc["profile_max"][0], cyc["x"][0],
                           cyc["half_width"][0])
    PROFILES.append((ny, gamma, seed, dist, h / c["I_c"], c["D"]))
    # how much the surface moves away from the dent (more than 2 l from the punch's edge)
    c["far"] = float(np.sqrt(np.mean((h[dist > 2 * L] / c["I_c"]) ** 2)))
    c["gap"] = floor_gap(runner.sim.x, runner.sim.model.node_r, band=2 * L)
    return c, H, 0.5 * L0 * (1 - gamma) - 0.5 * PUNCH


def figure(path) -> None:
    """h/I against the distance from the punch's edge at the deepest point, every seed, one
    panel per sample height, with the paper-form fits (the paper's fig. 4c)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(HEIGHTS), figsize=(3.4 * len(HEIGHTS), 2.8), sharey=True)
    axes = np.atleast_1d(axes)
    for ax, ny in zip(axes, HEIGHTS):
        for q, g in enumerate((ELASTIC, PLASTIC)):
            color = ("C0", "C3")[q]
            for my_ny, my_g, seed, dist, hI, D in PROFILES:
                if my_ny != ny or my_g != g:
                    continue
                o = np.argsort(dist)
                ax.plot(dist[o] * 1e3, hI[o], ".", ms=2, color=color, alpha=0.6)
                if np.isfinite(D):
                    xs = np.linspace(0.0, 3e-3, 60)
                    ax.plot(xs * 1e3, np.exp(-xs / D), lw=0.6, color=color, alpha=0.8)
            ax.plot([], [], ".", color=color, label=f"$\\gamma$ = {g:.1f}")
        ax.set_xlim(0, 3.0)
        ax.set_ylim(-0.6, 1.1)
        ax.axhline(0.0, color="0.6", lw=0.5)
        ax.set_title(f"{NX} x {ny} cells", fontsize=9)
        ax.set_xlabel("x from the punch's edge (mm)")
    axes[0].set_ylabel("h / I at the deepest point")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def _rows():
    for ny in HEIGHTS:
        for g in (ELASTIC, PLASTIC):
            for seed in SEEDS:
                with tempfile.TemporaryDirectory() as tmp:
                    c, H, free = state(ny, g, seed, Path(tmp) / "run")
                yield [f"{NX} x {ny}", f"{g:.2f}", str(seed),
                       f"{c['D'] * 1e3:.3f} +- {c['D_err'] * 1e3:.3f}",
                       f"{c['D_free'] * 1e3:.3f} +- {c['D_free_err'] * 1e3:.3f}",
                       f"{c['A_free'] / c['I_c']:.2f}",
                       f"{c['I_d_surface'] / c['I_c']:.3f}", f"{H * 1e3:.2f}",
                       f"{c['D'] / H:.3f}", f"{free / c['D']:.1f}", f"{c['far']:.2f}",
                       f"{c['gap'] * 1e3:.2f}"]


def _fits(rows, ny, g):
    """{seed: (D, D_err, free surface / D, floor gap)} (mm, mm, 1, mm; the gap NaN in rows
    without that column) of one sample and state."""
    return {r[2]: (*(float(v) for v in r[3].split(" +- ")), float(r[9]),
                   float(r[11]) if len(r) > 11 else np.nan)
            for r in rows if r[0] == f"{NX} x {ny}" and r[1] == f"{g:.2f}"}


def _footer(rows):
    """Mean, standard deviation and median of D over the seeds per sample and state, the
    ordering (of the medians, and per seed: by more than the two fits' errors, counted over the
    seeds with >= 5 D of free surface in both states), and how D changes with the sample's
    height.

    Examples
    --------
    >>> row = lambda g, seed, D, err, free: ["28 x 8", g, seed, f"{D} +- {err}", "", "", "",
    ...                                      "", "", f"{free}"]
    >>> rows = [row("0.10", "1", 0.4, 0.03, 20.0), row("0.10", "2", 0.5, 0.04, 16.0),
    ...         row("0.60", "1", 0.1, 0.05, 30.0), row("0.60", "2", 0.01, 1.2, 200.0)]
    >>> _footer(rows).split("; ")[-1]      # seed 2's plastic fit does not constrain D
    "28 x 8: D(plastic) < D(elastic): yes for the medians (by more than the fits' errors on 1 of 2 seeds)."
    """
    out, medians = [], {}      # medians: robust to a sample that lifted
    for ny in HEIGHTS:
        fits = {g: _fits(rows, ny, g) for g in (ELASTIC, PLASTIC)}
        for g, f in fits.items():
            D = np.array([v[0] for v in f.values()])
            if D.size:
                medians[ny, g] = float(np.median(D))
                sd = D.std(ddof=1) if D.size > 1 else 0.0
                out.append(f"{NX} x {ny}, gamma = {g:.2f}: D = {D.mean():.3f} +- {sd:.3f} mm "
                           f"(mean +- sd over {D.size} seeds; median {medians[ny, g]:.3f} mm)")
                gaps = np.array([v[3] for v in f.values()])
                if np.all(np.isfinite(gaps)):
                    out[-1] += f", floor gap {gaps.min():.2f}-{gaps.max():.2f} mm"
        if (ny, ELASTIC) in medians and (ny, PLASTIC) in medians:
            both = [s for s in sorted(set(fits[ELASTIC]) & set(fits[PLASTIC]))
                    if min(fits[ELASTIC][s][2], fits[PLASTIC][s][2]) >= 5.0]
            ok = sum(fits[ELASTIC][s][0] - fits[PLASTIC][s][0]
                     > np.hypot(fits[ELASTIC][s][1], fits[PLASTIC][s][1]) for s in both)
            out.append(f"{NX} x {ny}: D(plastic) < D(elastic): "
                       + ("yes" if medians[ny, PLASTIC] < medians[ny, ELASTIC] else "no")
                       + " for the medians"
                       + f" (by more than the fits' errors on {ok} of {len(both)} seeds)")
    lo, hi = HEIGHTS
    for g in (ELASTIC, PLASTIC):
        if (lo, g) in medians and (hi, g) in medians:
            out.append(f"gamma = {g:.2f}: median D({NX} x {hi}) / D({NX} x {lo}) = "
                       f"{medians[hi, g] / medians[lo, g]:.2f}")
    return "; ".join(out) + "."


def main():
    out = run_study(__doc__, "localisation", "Dent localisation study",
              f"{NX} x {HEIGHTS} honeycombs, l = {L} m, r/l = 0.16, flat punch 4 l, I_c = 2 l, "
              f"seeds {list(SEEDS)}",
              ["sample", "gamma", "seed", "D paper form (mm)", "D free amplitude (mm)", "A / I_c",
               "I_d/I_c", "H (mm)", "D / H", "free surface / D", "RMS h/I beyond 2 l",
               "floor gap (mm)"], _rows(),
              footer=_footer)
    figure(out / "localisation.png")
    print(f"wrote {out / 'localisation.png'}")


if __name__ == "__main__":
    main()
