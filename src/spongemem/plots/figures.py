"""Publication figures of a run directory (matplotlib, SI units on every axis).

Each function takes the dict of :func:`~spongemem.results.rundir.load_run` and returns a
Figure; :func:`plot_run` writes all of them as PNG and PDF into ``plots/``.
"""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

from spongemem.analysis.observables import dent_profile, envelopes, fit_decay, k_eff  # noqa: E402
from spongemem.results.rundir import cycle_series  # noqa: E402

plt.rcParams.update({"font.size": 9, "axes.labelsize": 9, "legend.fontsize": 7,
                     "figure.dpi": 150, "savefig.bbox": "tight"})


def _cycle_series(run, c):
    return cycle_series(run, c)[:2]


def _groups(run):
    """Cycles grouped by (gamma, mu) state, protocol and motion, in order: {label: cycles}.
    A P2 sequence, P1 indentations into the erased sample and a quasi-static punch are
    different experiments at the same state, and one curve through them would mix them."""
    cyc = run["cycles"]
    n = len(cyc["index"])
    proto, motion = (list(cyc.get(k, [""] * n)) for k in ("protocol", "motion"))
    out = {}
    for c in range(n):
        mu = float(cyc["mu"][c])
        mu_txt = f"$\\mu$={mu:g}" if math.isfinite(mu) else ""
        how = " ".join(str(v) for v in (proto[c], motion[c]) if str(v) and str(v) != "rate")
        label = " ".join(t for t in (f"$\\gamma$={float(cyc['gamma'][c]):.2f}", mu_txt, how) if t)
        out.setdefault(label, []).append(c)
    return out


def _contiguous(mask):
    """[lo, hi) index runs where ``mask`` holds."""
    idx = np.flatnonzero(mask)
    if not idx.size:
        return []
    cuts = np.flatnonzero(np.diff(idx) > 1)
    return list(zip(idx[np.r_[0, cuts + 1]], idx[np.r_[cuts, idx.size - 1]] + 1))


def stress_strain(run):
    """sigma_plate vs gamma with gamma_c marked (paper fig. 2b)."""
    ser = run["series"]
    ph = run["attrs"]["phases"]
    fig, ax = plt.subplots(figsize=(3.4, 2.6))
    # each compression and release on its own (a line from one branch's last record to the
    # next one's first would be no path of the sample): compressions at the rate black,
    # quasi-static ones blue, releases grey
    qs = np.zeros(len(ser["phase"]), bool)
    for _, first, last, quasi in run["attrs"].get("loading_curves", []):
        qs[int(first):int(last) + 1] = bool(quasi)
    seen = set()
    for name in ("compress", "release"):
        for lo, hi in _contiguous(ser["phase"] == ph.index(name)):
            kind = name if name == "release" else ("compress, quasi-static" if qs[lo]
                                                   else "compress")
            color = {"release": "0.6", "compress": "k"}.get(kind, "C0")
            ax.plot(ser["gamma"][lo:hi], ser["sigma_plate"][lo:hi], ".-", ms=2, lw=0.8,
                    color=color, label=None if kind in seen else kind)
            seen.add(kind)
    gc = run["summary"]["compression"].get("gamma_c")
    if gc is not None:
        ax.axvline(gc, ls="--", color="C3", lw=0.8, label=f"$\\gamma_c$ = {gc:.3f}")
    if ax.get_legend_handles_labels()[0]:
        ax.legend()
    ax.set_xlabel("strain $\\gamma$")
    ax.set_ylabel("$\\sigma_{plate}$ (Pa)")
    return fig


def force_loops(run):
    """F_ind vs I loops coloured by I_c, one panel per state, protocol and motion (paper fig.
    3a), three panels to a row."""
    groups = _groups(run)
    n = max(1, len(groups))
    cols = min(n, 3)
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.0 * cols, 2.4 * rows), squeeze=False,
                             layout="constrained")
    cyc = run["cycles"]
    Ic_all = cyc["I_c"] if len(cyc["I_c"]) else np.array([1.0])
    norm = plt.Normalize(0, float(np.nanmax(Ic_all)) * 1e3)
    for ax, (label, cs) in zip(axes.flat, groups.items()):
        for c in cs:
            I, F = _cycle_series(run, c)
            ax.plot(I * 1e3, F * 1e3, lw=0.9, color=plt.cm.viridis(norm(cyc["I_c"][c] * 1e3)))
        ax.axhline(0, color="0.6", lw=0.5)
        ax.set_title(label, fontsize=8)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("I (mm)")
    for ax in axes[:, 0]:
        ax.set_ylabel("$F_{ind}$ (mN)")
    fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap="viridis"), ax=axes.ravel().tolist(),
                 label="$I_c$ (mm)")
    return fig


def keff_envelopes(run):
    """k_eff vs I with the envelopes Lambda_k and Lambda_r (paper fig. 3b)."""
    groups = _groups(run)
    fig, ax = plt.subplots(figsize=(3.4, 2.6))
    for q, (label, cs) in enumerate(groups.items()):
        loops = [_cycle_series(run, c) for c in cs]
        for I, F in loops:
            ax.plot(I * 1e3, k_eff(I, F, 0.05 * np.nanmax(I)), lw=0.5, color=f"C{q}", alpha=0.5)
        Imax = max(float(np.nanmax(I)) for I, _ in loops)
        # F/I is noise-dominated over the first sample or two: start at 5 % of the deepest I
        grid = np.linspace(0.05 * Imax, Imax, 200)
        lk, lr = envelopes(loops, grid)
        ax.plot(grid * 1e3, lk, color=f"C{q}", lw=1.6, label=f"$\\Lambda_k$ {label}")
        ax.plot(grid * 1e3, lr, color=f"C{q}", lw=1.6, ls="--", label="$\\Lambda_r$")
    ax.set_xlabel("I (mm)")
    ax.set_ylabel("$k_{eff}$ (N/m)")
    ax.set_ylim(bottom=0)
    ax.legend(ncol=1)
    return fig


def residual_depth(run):
    """I_d (force and surface) vs I_c (inset of paper fig. 2c)."""
    cyc = run["cycles"]
    fig, ax = plt.subplots(figsize=(3.4, 2.6))
    for q, (lab, cs) in enumerate(_groups(run).items()):
        cs = np.array(cs)
        ax.plot(cyc["I_c"][cs] * 1e3, cyc["I_d_surface"][cs] * 1e3, "o-", color=f"C{q}", ms=3,
                label=lab + " surface")
        ax.plot(cyc["I_c"][cs] * 1e3, cyc["I_d_force"][cs] * 1e3, "s:", color=f"C{q}", ms=3,
                mfc="none", label="force")
    ax.set_xlabel("$I_c$ (mm)")
    ax.set_ylabel("$I_d$ (mm)")
    ax.legend()
    return fig


def dissipation(run):
    """Dissipated energy vs I_c^2 per state, protocol and motion, with the power law that
    claim 6 fits (the same cycles: :func:`~spongemem.analysis.claims.dissipation_cycles`;
    paper fig. 2d)."""
    from spongemem.analysis.claims import dissipation_cycles, power_law_exponent

    cyc = run["cycles"]
    fig, ax = plt.subplots(figsize=(3.4, 2.6))
    for q, (lab, cs) in enumerate(_groups(run).items()):
        cs = np.array(cs)
        I2, E = cyc["I_c"][cs] ** 2, cyc["dissipated_energy"][cs]
        ax.plot(I2 * 1e6, E * 1e9, "o", color=f"C{q}", ms=3, label=lab)
    found = dissipation_cycles(run) if len(cyc["index"]) else None
    if found is not None:
        name, sel = found
        Ic, E = np.asarray(cyc["I_c"])[sel], np.asarray(cyc["dissipated_energy"])[sel]
        alpha, _ = power_law_exponent(Ic, E)
        c0 = np.exp(np.mean(np.log(E) - alpha * np.log(Ic)))
        xs = np.linspace(Ic.min(), Ic.max(), 50)
        ax.plot(xs ** 2 * 1e6, c0 * xs ** alpha * 1e9, color="k", lw=0.8,
                label=f"claim 6 ({name}): $\\propto I_c^{{{alpha:.2f}}}$")
    ax.set_xlabel("$I_c^2$ (mm$^2$)")
    ax.set_ylabel("$\\Delta\\epsilon$ (nJ)")
    ax.legend()
    return fig


def dent_profiles(run):
    """h/I vs distance from the indenter's edge at maximum depth, with D fits (paper fig. 4c)."""
    cyc, x = run["cycles"], run["x"]
    fig, ax = plt.subplots(figsize=(3.4, 2.6))
    for q, (lab, cs) in enumerate(_groups(run).items()):
        for c in cs:
            d, h = dent_profile(x, cyc["reference"][c] - cyc["profile_max"][c], cyc["x"][c],
                                cyc["half_width"][c])
            Ic = cyc["I_c"][c]
            o = np.argsort(d)
            ax.plot(d[o] * 1e3, h[o] / Ic, ".", ms=2, color=f"C{q}")
            f = fit_decay(d, h, I=Ic)
            if np.isfinite(f["D"]):
                xs = np.linspace(0, d.max(), 50)
                ax.plot(xs * 1e3, np.exp(-xs / f["D"]), lw=0.6, color=f"C{q}")
        ax.plot([], [], color=f"C{q}", label=lab)
    ax.set_xlabel("x from indenter edge (mm)")
    ax.set_ylabel("h / I")
    ax.legend()
    return fig


def _punch_outlines(run, label):
    """The outlines (mm) of the indenters of a cycle snapshot (``NNNN_cycleK_max.vtu`` or
    ``..._after.vtu``) where they were when the snapshot was taken (the cycle's last loading
    record, or its last record): a list of (x, y) arrays, empty where unknown."""
    import re
    m = re.search(r"cycle(\d+)_(max|after)", label)
    cyc, ser = run["cycles"], run["series"]
    if m is None or "indenter_position" not in ser:
        return []
    cfg = run["summary"]["config"]
    inds = cfg["indenters"]
    out, l_mean = [], None
    for c in np.flatnonzero(np.asarray(cyc["index"]) == int(m.group(1))):
        first, last = int(cyc["first_record"][c]), int(cyc["last_record"][c])
        if m.group(2) == "max":
            load = np.flatnonzero(np.asarray(ser["phase"][first:last + 1])
                                  == run["attrs"]["phases"].index("load"))
            last = first + int(load[-1]) if load.size else last
        k = [i["name"] for i in inds].index(cyc["indenter"][c])
        x, y = ser["indenter_position"][last, k]
        spec = inds[k]
        if spec.get("shape", "round") == "flat":
            w = 2.0 * float(cyc["half_width"][c])      # the flat footprint is the width
            xs = np.array([-0.5, -0.5, 0.5, 0.5]) * w + x
            ys = np.array([y + 2 * w, y, y, y + 2 * w])
        else:
            from spongemem.protocol.steps import indenter_size
            if spec.get("diameter") is None and l_mean is None:
                # the default size is set by the network's mean rod length
                from spongemem.protocol import build_network, parse_config
                l_mean = float(np.mean(build_network(parse_config(cfg)).rod_lengths()))
            R = 0.5 * indenter_size("round", spec.get("diameter"), None, l_mean or 0.0)
            t = np.linspace(0, 2 * np.pi, 100)
            xs, ys = x + R * np.sin(t), y + R - R * np.cos(t)
        out.append((xs * 1e3, ys * 1e3))
    return out


def snapshot(run, label):
    """The network of a VTU snapshot, rods coloured by contact state, with the indenter where
    it was."""
    import meshio
    path = Path(run["dir"]) / "snapshots" / label
    m = meshio.read(path)
    seg = m.cells_dict["line"]
    st = m.cell_data["contact_state"][0]
    xy = m.points[:, :2] * 1e3
    fig, ax = plt.subplots(figsize=(4.5, 2.4))
    colors = np.array(["0.55", "C0", "C3"])[np.clip(st, 0, 2)]
    ax.add_collection(LineCollection(xy[seg], colors=colors, linewidths=0.8))
    ax.autoscale()
    lim = ax.get_ylim()
    for punch in _punch_outlines(run, label):
        ax.fill(*punch, color="0.2", alpha=0.35, lw=0.8, ec="k")
        lim = (lim[0], max(lim[1], float(np.min(punch[1])) + 1.0))
    ax.set_ylim(*lim)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(label.replace(".vtu", "") + "  (grey free, blue sticking, red sliding)", fontsize=7)
    return fig


def packing(run):
    """After each compression: rod area fraction vs height, and the top-surface profile (the
    paper's slight U-shaped depression, SI fig. 3a)."""
    pk = run["packing"]
    fig, (a, b) = plt.subplots(1, 2, figsize=(6.8, 2.6))
    for k in range(len(pk["gamma"])):
        phi = pk["phi"][k]
        y = (np.arange(phi.size) + 0.5) / 8            # band centres in units of H0
        lab = f"$\\gamma$ = {pk['gamma'][k]:.2f}"
        a.plot(phi, y, ".-", lw=0.8, ms=3, label=lab)
        b.plot(run["x"] * 1e3, pk["surface"][k] * 1e3, lw=0.8, label=lab)
    a.set_xlabel("rod area fraction")
    a.set_ylabel("height / $H_0$")
    b.set_xlabel("x (mm)")
    b.set_ylabel("top surface h (mm)")
    b.legend(fontsize=6, frameon=False)
    fig.tight_layout()
    return fig


FIGURES = {"stress_strain": stress_strain, "force_loops": force_loops,
           "keff_envelopes": keff_envelopes, "residual_depth": residual_depth,
           "dissipation": dissipation, "dent_profiles": dent_profiles}


def plot_run(run) -> list[Path]:
    """Write every figure of ``run`` to ``plots/NAME.png`` and ``.pdf``; returns the PNG paths."""
    out = Path(run["dir"]) / "plots"
    out.mkdir(exist_ok=True)
    paths = []
    figs = dict(FIGURES) if len(run["cycles"]["index"]) else {"stress_strain": stress_strain}
    if len(run.get("packing", {}).get("gamma", [])):
        figs["packing"] = packing
    for name, fn in figs.items():
        fig = fn(run)
        for ext in ("png", "pdf"):
            fig.savefig(out / f"{name}.{ext}")
        plt.close(fig)
        paths.append(out / f"{name}.png")
    snaps = sorted((Path(run["dir"]) / "snapshots").glob("*.vtu"))
    chosen = [p for p in snaps if p.name.endswith(("_max.vtu", "_after.vtu"))]
    if chosen:
        # the deepest plastic cycle: its snapshot at maximum depth and after withdrawal
        cyc = run["cycles"]
        c = int(np.nanargmax(np.where(np.isfinite(cyc["I_d_surface"]), cyc["I_d_surface"], -np.inf)))
        idx = int(cyc["index"][c])
        for p in chosen:
            if p.name.split("_")[1] == f"cycle{idx}":
                fig = snapshot(run, p.name)
                name = "snapshot_" + p.stem.split("_", 1)[1]
                fig.savefig(out / f"{name}.png")
                fig.savefig(out / f"{name}.pdf")
                plt.close(fig)
                paths.append(out / f"{name}.png")
    return paths
