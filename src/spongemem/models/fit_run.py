"""Fit a reduced model to the F-I loops of a run directory (simulated or measured).

The cycles of one state (gamma, mu) are taken in time order as one continuous P2 depth
history, so the model carries its memory from cycle to cycle as the sample did.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from spongemem.errors import InputError
from spongemem.models.fit import fit_block, fit_chain, fit_preisach, plot_fit

MODELS = ("block", "chain", "preisach")


def cycles_of_state(run, gamma: float | None = None, mu: float | None = None,
                    indenter: str | None = None):
    """Depth (m) and F_ind (N) of the cycles at one state, in time order, with the state.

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
    a, b = int(cyc["first_record"][idx[0]]), int(cyc["last_record"][idx[-1]]) + 1
    depth = ser["depth"][a:b, k]
    force = ser["indenter_force"][a:b, k, 1]
    ok = np.isfinite(depth) & np.isfinite(force)
    # the models take I >= 0 (out of contact above the zero); F = 0 there in the data too
    return np.clip(depth[ok], 0.0, None), force[ok], {"gamma": gamma, "mu": mu,
                                                       "indenter": indenter, "cycles": len(idx)}


def fit_run(run, model: str, gamma=None, mu=None, indenter=None):
    """Fit ``model`` ('block', 'chain' or 'preisach'); returns (FitResult, depth, force, state)."""
    if model not in MODELS:
        raise InputError("model", f"must be one of {', '.join(MODELS)}, got {model!r}")
    depth, force, state = cycles_of_state(run, gamma, mu, indenter)
    if depth.max() <= 0 or force.max() <= 0:
        raise InputError("run", "the selected cycles never press on the sample")
    block = fit_block(depth, force)
    if model == "block":
        return block, depth, force, state
    Ic = float(depth.max())
    if model == "chain":
        n_punch = 5
        k = max(block.values["k"], 1e-9) / n_punch
        start = {"k": k, "k_c": 25.0 * k, "mu_f": max(block.values["mu_f"], 1e-9) / n_punch,
                 "mu_beta": 0.3, "k_e": 0.0, "n_blocks": 61, "n_punch": n_punch,
                 "a": 2.0 * Ic / n_punch}
        return fit_chain(depth, force, start), depth, force, state
    kb = max(block.values["k"], 1e-9)
    start = {"k0": 0.3 * kb, "k_sum": 0.7 * kb, "r_med": 0.3 * Ic, "sigma": 0.5}
    return fit_preisach(depth, force, start), depth, force, state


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
