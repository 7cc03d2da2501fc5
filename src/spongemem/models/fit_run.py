"""Fit a reduced model to the F-I loops of a run directory (simulated or measured).

The cycles of one state (gamma, mu) are taken in time order as continuous P2 depth histories,
so the model carries its memory from cycle to cycle as the sample did.  A release or
re-compression between two cycles (the erase) starts a new history from the erased model.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from spongemem.errors import InputError
from spongemem.models.fit import fit_block, fit_chain, fit_preisach, plot_fit
from spongemem.results.rundir import PHASES

MODELS = ("block", "chain", "preisach")
CHAIN_FREE = ("k", "k_c", "mu_f", "mu_beta", "k_e", "u_g")


def cycles_of_state(run, gamma: float | None = None, mu: float | None = None,
                    indenter: str | None = None):
    """Depth (m) and F_ind (N) histories of the cycles at one state, with the state.

    Returns lists of arrays, one per history between erases (see the module docstring).
    Default state: the largest gamma with the largest mu (the plastic, frictional state)."""
    cyc = run["cycles"]
    n = len(cyc["index"])
    if n == 0:
        raise InputError("run", "has no finished cycles to fit")
    g = np.round(np.asarray(cyc["gamma"], float), 3)
    m = np.asarray(cyc["mu"], float)
    names = np.asarray(cyc["indenter"])
    if gamma is None:
        gamma = float(g.max())
    sel = np.abs(g - round(gamma, 3)) < 5e-4
    if not sel.any():
        raise InputError("gamma", f"no cycle at gamma = {gamma:g}; the run has {sorted(set(g))}")
    if mu is None:
        mm = m[sel]
        mu = float(np.nanmax(mm)) if np.isfinite(mm).any() else math.nan
    if math.isfinite(mu):
        sel &= np.abs(m - mu) < 1e-12
    if indenter is None:
        indenter = str(names[sel][0]) if sel.any() else ""
    sel &= names == indenter
    if not sel.any():
        raise InputError("mu", f"no cycle at gamma = {gamma:g} with mu = {mu:g}")
    ind_names = [i["name"] for i in run["summary"]["config"].get("indenters", [{"name": indenter}])]
    k = ind_names.index(indenter) if indenter in ind_names else 0
    ser = run["series"]
    idx = np.nonzero(sel)[0]
    first = np.asarray(cyc["first_record"], int)[idx]
    last = np.asarray(cyc["last_record"], int)[idx]
    g_ser, ph = np.asarray(ser["gamma"], float), np.asarray(ser["phase"])
    strain_steps = [PHASES.index("compress"), PHASES.index("release")]
    groups = [[0]]
    for j in range(1, idx.size):
        gap = slice(last[j - 1] + 1, first[j])
        erased = (np.any(np.abs(g_ser[gap] - g_ser[first[j]]) > 1e-3)
                  or np.isin(ph[gap], strain_steps).any())
        (groups.append([j]) if erased else groups[-1].append(j))
    depths, forces = [], []
    for grp in groups:
        a, b = first[grp[0]], last[grp[-1]] + 1
        d, f = ser["depth"][a:b, k], ser["indenter_force"][a:b, k, 1]
        ok = np.isfinite(d) & np.isfinite(f)
        # the models take I >= 0 (out of contact above the zero); F = 0 there in the data too
        depths.append(np.clip(d[ok], 0.0, None))
        forces.append(f[ok])
    return depths, forces, {"gamma": gamma, "mu": mu, "indenter": indenter,
                            "cycles": len(idx), "histories": len(groups)}


def fit_run(run, model: str, gamma=None, mu=None, indenter=None):
    """Fit ``model`` ('block', 'chain' or 'preisach'); returns (FitResult, depth, force, state)."""
    if model not in MODELS:
        raise InputError("model", f"must be one of {', '.join(MODELS)}, got {model!r}")
    depth, force, state = cycles_of_state(run, gamma, mu, indenter)
    if max(d.max() for d in depth) <= 0 or max(f.max() for f in force) <= 0:
        raise InputError("run", "the selected cycles never press on the sample")
    block = fit_block(depth, force)
    if model == "block":
        return block, depth, force, state
    Ic = float(max(d.max() for d in depth))
    if model == "chain":
        return _fit_chain_multistart(depth, force, block, Ic, _punch_geometry(run, state)), \
            depth, force, state
    kb = max(block.values["k"], 1e-9)
    start = {"k0": 0.3 * kb, "k_sum": 0.7 * kb, "r_med": 0.3 * Ic, "sigma": 0.5}
    return fit_preisach(depth, force, start), depth, force, state


def _punch_geometry(run, state) -> tuple[float, int]:
    """Block spacing a (m) and blocks under the punch: a = the rod length of a simulated
    network, else a fifth of the punch width; the punch width from the indenter config."""
    cfg = run["summary"].get("config", {})
    mp = (cfg.get("model") or {}).get("params") or {}
    if (cfg.get("model") or {}).get("kind") == "chain":      # a chain run: its own geometry
        from spongemem.models.chain import ChainModel
        m = ChainModel.from_params(mp)
        return m.a, m.n_punch
    ind = next((i for i in cfg.get("indenters", []) if i.get("name") == state["indenter"]), {})
    width = ind.get("width") or ind.get("diameter")
    a = (cfg.get("network") or {}).get("l")
    if not width:
        return (a or 1e-3), 5
    a = a or width / 5.0
    n = max(1, int(round(width / a)))
    return width / (n + (n % 2 == 0)), n + (n % 2 == 0)


def _fit_chain_multistart(depth, force, block, Ic, geometry):
    """Chain fit from a grid of physical starts: the block's stiffness and friction shared
    over the punched blocks, coupling from strong to weak, densification stops at fractions of
    the deepest indentation. Two variants: one stop (free: k, k_c, mu_f, mu_beta, k_e, u_g)
    and two stops (+ k_e2, u_g2, a two-knot densification law); the lower AIC wins
    (n ln(RSS / n) + 2 p), so the second stop is kept only when the data ask for it."""
    a, n_punch = geometry
    k = max(block.values["k"], 1e-9) / n_punch
    mu_f = max(block.values["mu_f"], 1e-9) / n_punch
    n = sum(np.size(d) for d in depth)
    best, best_aic = None, math.inf
    knots = [((ug,), CHAIN_FREE) for ug in (0.3, 0.6, 0.9)] + \
        [((ug, ug2), CHAIN_FREE + ("k_e2", "u_g2")) for ug in (0.3, 0.6) for ug2 in (0.8, 0.95)]
    for kc in (1.0, 5.0, 25.0):
        for mu_beta in (0.05, 0.4):
            for ugs, free in knots:
                start = {"k": k, "k_c": kc * k, "mu_f": mu_f, "mu_beta": mu_beta, "k_e": k,
                         "u_g": ugs[0] * Ic, "n_blocks": 2 * n_punch + 31, "n_punch": n_punch,
                         "a": a}
                if len(ugs) == 2:
                    start.update({"k_e2": 2 * k, "u_g2": ugs[1] * Ic})
                try:
                    r = fit_chain(depth, force, start, free=free)
                except (ValueError, RuntimeError):      # a start outside mu*beta < 1 etc.
                    continue
                aic = n * math.log(max(r.rms, 1e-300) ** 2) + 2 * len(free)
                if aic < best_aic:
                    best, best_aic = r, aic
    if best is None:
        raise InputError("model", "the chain fit failed from every start")
    best.notes.append(f"best AIC of a grid of starts ({'two stops' if 'k_e2' in best.free else 'one stop'}); "
                      f"a = {a:.4g} m, {n_punch} blocks under the punch")
    return best


def write_fit(run_dir, result, depth, force, state, model: str) -> tuple[Path, Path]:
    """Write ``fit_MODEL.json`` (parameters, errors, rms; SI) and ``plots/fit_MODEL.png``."""
    run_dir = Path(run_dir)
    out = {"model": model, "state": state, "params": {k: _num(v) for k, v in result.params.items()},
           "fitted": {n: {"value": _num(result.values[n]), "stderr": _num(result.stderr[n])}
                      for n in result.free},
           "rms_N": _num(result.rms), "rms_relative": _num(result.rms_rel),
           "condition": _num(result.condition), "success": result.success,
           "notes": list(result.notes)}
    jp = run_dir / f"fit_{model}.json"
    jp.write_text(json.dumps(out, indent=2))
    fig = plot_fit(result, depth, force, title=f"{model} fit, gamma = {state['gamma']:.2f}: "
                   f"rms {100 * result.rms_rel:.2f} %")
    (run_dir / "plots").mkdir(exist_ok=True)
    pp = run_dir / "plots" / f"fit_{model}.png"
    fig.savefig(pp, dpi=150, bbox_inches="tight")
    import matplotlib.pyplot as plt
    plt.close(fig)
    return jp, pp


def _num(v):
    try:
        f = float(v)
    except (TypeError, ValueError):
        return v
    return f if math.isfinite(f) else None
