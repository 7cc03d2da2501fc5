"""The demo's protocol on four networks (issue 3: "prefer network geometries that behave like a
sponge, and say which geometry the demo uses and why"): which of the paper's claims hold on
each, with the figures that tell a sponge from a lattice.

The demo's config (elastic and plastic P2, the erase check, plastic P1, the plastic P2
quasi-statically, the plastic P2 with rod-rod mu = 0; its branches in parallel, as the demo;
l = 0.5 mm, r/l = 0.16, a 4 l flat punch) on 10 x 5 cells of: the demo's
honeycomb with one rod family vertical ("honeycomb y"), the same honeycomb turned so that a
rod family lies along the compression axis ("honeycomb x", Gibson-Ashby's X2 loading), a
Voronoi network of the demo's size (``disorder`` 0.5, radius spread 0.1) and the re-entrant
(auxetic) honeycomb of the same cell pitches (walls 2 l, re-entrant angle 30 degrees,
Poisson's ratio -1 at small strain; the paper's sponge has a negative one, its SI fig. 3a),
network seeds 1-3. Per run: the mean height of the top surface after the compressions to
gamma = 0.1 and 0.6 over the uncompressed sample height H0 (the sign of the Poisson effect
with plate friction), the floor gap after the one to 0.6 (the largest height of the sample's
underside above the floor over 2 l bands), gamma_c, I_d(surface)/I_c of the elastic cycles
(largest magnitude), of the plastic P2 cycles (smallest) and of the frictionless ones
(largest), the most negative F_ind on withdrawal, the claims that hold and those that fail
(:func:`spongemem.analysis.claims.evaluate`). Run::

    python -m spongemem.studies.networks [--out DIR]

It prints the machine and sizes and writes ``networks.md`` and ``networks.png`` (each network
uncompressed and at gamma = 0.1 and 0.6, seed 1) into DIR (default the shipped ``results/``).
"""
from __future__ import annotations

from pathlib import Path
import tempfile

import numpy as np

from spongemem.analysis.claims import evaluate
from spongemem.demo import BRANCH_START, ELASTIC, L, PLASTIC, demo_dict
from spongemem.protocol import parse_config
from spongemem.protocol.steps import build_network
from spongemem.studies import claim_cells, claims_footer, run_parallel, run_study

NETWORKS = (("honeycomb y", {}), ("honeycomb x", {"orientation": "x"}),
            ("Voronoi", {"kind": "voronoi"}), ("re-entrant", {"kind": "reentrant"}))
SEEDS = (1, 2, 3)


def run_network(overrides: dict, seed: int, work) -> tuple[dict, float]:
    """The demo on the network ``overrides`` (keys of ``[network]``) with network seed
    ``seed``, into the run directory ``work``: the loaded run and H0 (m)."""
    d = demo_dict(seed=seed)
    d["network"].update(overrides)
    d["output"]["snapshots"] = False
    cfg, run = run_parallel(d, work, BRANCH_START)
    return run, build_network(cfg).height


def figures(run, H0: float) -> dict:
    """The figures of one run (see the module's docstring); NaN where the run has none."""
    cyc, pk = run["cycles"], run["packing"]
    g, mu = np.asarray(cyc["gamma"], float), np.asarray(cyc["mu"], float)
    ratio = np.asarray(cyc["I_d_surface"], float) / np.asarray(cyc["I_c"], float)
    p2 = np.array([str(p) == "P2" for p in cyc["protocol"]])
    el, pl = np.isclose(g, ELASTIC) & (mu > 0), np.isclose(g, PLASTIC) & (mu > 0)
    zero = np.isclose(g, PLASTIC) & (mu == 0)
    pg = np.asarray(pk["gamma"], float)

    def packing(name, gamma):
        """The first compression to ``gamma``'s record ``name`` (NaN without one)."""
        k = np.nonzero(np.isclose(pg, gamma))[0]
        return pk[name][k[0]] if k.size else np.nan

    def pick(f, sel):
        return float(f(sel)) if sel.size else np.nan

    return {"H01": float(np.nanmean(packing("surface", ELASTIC))) / H0,
            "H06": float(np.nanmean(packing("surface", PLASTIC))) / H0,
            "gap": float(packing("floor_gap", PLASTIC)),
            "gamma_c": run["summary"]["compression"].get("gamma_c") or np.nan,
            "elastic": pick(lambda v: v[np.argmax(np.abs(v))], ratio[el & p2]),
            "plastic": pick(np.min, ratio[pl & p2]), "zero": pick(np.max, ratio[zero]),
            "F_min": pick(np.nanmin, np.asarray(cyc["F_min"], float)[pl])}


def figure(path, seed: int = 1) -> None:
    """Each network (network seed ``seed``) uncompressed and after the demo's rate
    compression to gamma = 0.1 and to 0.6 (positions in mm; grey lines: the plates)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    from spongemem.protocol.runner import make_runner

    fig, axes = plt.subplots(len(NETWORKS), 3, figsize=(9.0, 1.9 * len(NETWORKS)),
                             sharex=True, sharey=True, squeeze=False)
    for row, (name, overrides) in zip(axes, NETWORKS):
        for ax, gamma in zip(row, (0.0, ELASTIC, PLASTIC)):
            d = demo_dict(seed=seed)
            d["network"].update(overrides)
            d["output"]["snapshots"] = False
            d["steps"] = [{"type": "compress", "gamma": max(gamma, ELASTIC)}]
            with tempfile.TemporaryDirectory() as tmp:
                runner = make_runner(parse_config(d), Path(tmp) / "run")
                if gamma > 0:
                    runner.run()
            md, x = runner.sim.model, runner.sim.x * 1e3
            ax.add_collection(LineCollection(x[md.seg], linewidths=0.8, colors="C0",
                                             capstyle="round"))
            for p in runner.sim.plates:
                ax.axvline(p.position[0] * 1e3, color="0.4", lw=0.8)
            ax.axhline(0.0, color="k", lw=0.8)
            ax.set_aspect("equal")
            ax.set_title(f"{name}, $\\gamma$ = {gamma:.1f}", fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("x (mm)")
    for ax in axes[:, 0]:
        ax.set_ylabel("y (mm)")
    axes[0, 0].autoscale()
    axes[0, 0].set_ylim(-0.3, None)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def _rows():
    for name, overrides in NETWORKS:
        for seed in SEEDS:
            with tempfile.TemporaryDirectory() as tmp:
                run, H0 = run_network(overrides, seed, Path(tmp) / "run")
                f, claims = figures(run, H0), evaluate(run)
            yield [name, str(seed), f"{f['H01']:.2f}", f"{f['H06']:.2f}",
                   f"{f['gap'] * 1e3:.2f}", f"{f['gamma_c']:.3f}", f"{f['elastic']:.3f}",
                   f"{f['plastic']:.3f}", f"{f['zero']:.3f}", f"{f['F_min'] * 1e3:.3f}",
                   *claim_cells(claims)]


def main():
    out = run_study(__doc__, "networks", "The demo's protocol on four networks",
              f"demo config on 10 x 5 cells (l = {L} m, r/l = 0.16) of "
              f"{', '.join(n for n, _ in NETWORKS)}; network seeds {list(SEEDS)}",
              ["network", "seed", "H/H0 at 0.1", "H/H0 at 0.6", "floor gap at 0.6 (mm)",
               "gamma_c", "elastic I_d/I_c", "plastic I_d/I_c (min)", "mu = 0 I_d/I_c (max)",
               "min F_ind (mN)", "claims held", "claims failed"], _rows(),
              footer=lambda rows: claims_footer(rows, 10))
    figure(out / "networks.png")
    print(f"wrote {out / 'networks.png'}")


if __name__ == "__main__":
    main()
