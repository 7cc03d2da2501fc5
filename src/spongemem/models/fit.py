"""Least-squares fits of the reduced models to F-I loops, with Jacobian-based uncertainties.

All fits minimise ``sum ((F_model(I) - F_data) / F_scale)^2`` with
``scipy.optimize.least_squares`` (trust-region reflective, parameters scaled by their start
values, non-negative bounds).  Uncertainties are the square roots of the diagonal of
``s^2 (J^T J)^-1`` at the optimum (``s^2`` = residual variance with ``n - p`` degrees of
freedom), i.e. they assume independent Gaussian force noise; sensor drift and model error are not
in them.  The correlation matrix and the condition number of ``J`` flag poorly identified
combinations.

Identifiability.  Block: F-I loops depend on ``k`` and ``mu * f_plate`` only, so those two are
fitted and ``mu`` is reported only when ``f_plate`` is given (from sigma_plate * area).  Chain:
``mu`` enters only as ``mu * f_plate`` and ``mu * beta``, which are fitted; ``k_c`` is strongly
correlated with ``k`` through the loading stiffness and is best fixed from the dent decay length
D (``k_c = k / (2 (cosh(a/D) - 1))``) - it is fixed by default.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from spongemem.errors import require
from spongemem.models.block import BlockModel
from spongemem.models.chain import ChainModel
from spongemem.models.preisach import PreisachModel


@dataclass
class FitResult:
    """Outcome of a fit; values in SI (see each model's ``params``)."""

    model: object
    params: dict
    free: list
    values: dict
    stderr: dict
    correlation: np.ndarray
    rms: float                  # N
    rms_rel: float              # rms / max |F_data|
    condition: float
    success: bool
    message: str
    notes: list = field(default_factory=list)

    def summary(self) -> str:
        """One line per fitted parameter: value +- stderr (relative)."""
        lines = [f"{type(self.model).__name__}: rms {self.rms:.4g} N ({100 * self.rms_rel:.2f} %)"]
        for n in self.free:
            v, e = self.values[n], self.stderr[n]
            lines.append(f"  {n} = {v:.6g} +- {e:.2g} ({100 * e / abs(v) if v else np.inf:.2f} %)")
        return "\n".join(lines + [f"  note: {t}" for t in self.notes])


def _runs(depth, force):
    if isinstance(depth, (list, tuple)):
        require(len(depth) == len(force), "force", "needs one array per depth array")
        return [np.asarray(d, float) for d in depth], np.concatenate([np.asarray(f, float)
                                                                      for f in force])
    d, f = np.asarray(depth, float), np.asarray(force, float)
    require(d.shape == f.shape and d.ndim == 1, "force", "must have the shape of depth")
    return [d], f


def fit_model(build, depth, force, start: dict, free, fixed: dict | None = None) -> FitResult:
    """Generic fit: ``build(params) -> model``; ``start`` holds start values of ``free`` names.

    ``depth``/``force`` are arrays of one continuous record (P2: one path, no erase) or lists of
    arrays (P1: each run starts from the erased state).
    """
    runs, F_data = _runs(depth, force)
    fixed = dict(fixed or {})
    free = list(free)
    s0 = np.array([abs(float(start[n])) or 1.0 for n in free])
    f_scale = float(np.max(np.abs(F_data))) or 1.0

    def params_of(x):
        return {**fixed, **{n: float(v) for n, v in zip(free, x * s0)}}

    def resid(x):
        m = build(params_of(x))
        F = np.concatenate([m.force(r, reset=True) for r in runs])
        return (F - F_data) / f_scale

    x0 = np.array([float(start[n]) for n in free]) / s0
    res = least_squares(resid, x0, bounds=(0.0, np.inf), x_scale=1.0, diff_step=1e-4,
                        method="trf", xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=400)
    J = res.jac
    dof = max(F_data.size - len(free), 1)
    s2 = float(np.sum(res.fun ** 2)) / dof
    sv = np.linalg.svd(J, compute_uv=False)
    cov = np.linalg.pinv(J.T @ J) * s2 * np.outer(s0, s0)
    err = np.sqrt(np.abs(np.diag(cov)))
    corr = cov / np.outer(err, err) if np.all(err > 0) else np.full_like(cov, np.nan)
    p = params_of(res.x)
    model = build(p)
    rms = float(np.sqrt(np.mean((res.fun * f_scale) ** 2)))
    return FitResult(model=model, params=model.params, free=free,
                     values={n: p[n] for n in free}, stderr=dict(zip(free, err.tolist())),
                     correlation=corr, rms=rms, rms_rel=rms / f_scale,
                     condition=float(sv[0] / sv[-1]) if sv[-1] > 0 else np.inf,
                     success=bool(res.success), message=str(res.message))


def fit_block(depth, force, k0: float = None, mu_f0: float = None,
              f_plate: float | None = None) -> FitResult:
    """Fit the paper's block: free ``k`` (N/m) and ``mu_f = mu * f_plate`` (N).

    ``f_plate`` (N, from sigma_plate * area) only converts mu_f into mu; it cannot be fitted.
    """
    runs, F = _runs(depth, force)
    I_all = np.concatenate(runs)
    if k0 is None or mu_f0 is None:        # crude start: slope and offset of the upper envelope
        sel = I_all > 0.5 * I_all.max()
        A = np.column_stack([I_all[sel], np.ones(sel.sum())])
        slope, off = np.linalg.lstsq(A, F[sel], rcond=None)[0]
        k0 = k0 or max(slope, 1e-6)
        mu_f0 = mu_f0 or max(abs(off), 1e-3 * F.max())
    r = fit_model(lambda p: BlockModel.from_params({"k": p["k"], "mu_f": p["mu_f"]}),
                  depth, force, {"k": k0, "mu_f": mu_f0}, ["k", "mu_f"])
    r.notes.append("only k and mu*f_plate are identifiable from F-I loops")
    if f_plate:
        mu = r.values["mu_f"] / f_plate
        r.model = BlockModel(r.values["k"], mu, f_plate)
        r.params = r.model.params
        r.notes.append(f"mu = mu_f / f_plate = {mu:.4g} +- {r.stderr['mu_f'] / f_plate:.2g} "
                       f"with f_plate = {f_plate:.4g} N fixed")
    return r


CHAIN_FREE = ("k", "mu_f", "mu_beta")


def fit_chain(depth, force, start: dict, free=CHAIN_FREE, fixed: dict | None = None) -> FitResult:
    """Fit the block chain.  ``start`` holds start values (``k``, ``k_c``, ``mu_f``, ``mu_beta``,
    ...); names not in ``free`` are held at their ``start``/``fixed`` values (geometry always)."""
    base = {"k_c": 125.0, "k_e": 0.0, "n_blocks": 121, "n_punch": 5, "a": 1e-3}
    base.update({n: v for n, v in start.items() if n not in free})
    base.update(fixed or {})
    base["mu"] = 1.0
    r = fit_model(ChainModel.from_params, depth, force, start, free, base)
    r.notes.append("mu enters only as mu*f_plate and mu*beta (fitted with mu = 1)")
    if "k_c" not in free:
        r.notes.append(f"k_c fixed at {base['k_c']:.4g} N/m (set it from the dent length D)")
    return r


def fit_preisach(depth, force, start: dict, free=("k0", "k_sum", "r_med", "sigma"),
                 n: int = 32) -> FitResult:
    """Fit a log-normal Jenkins ensemble (``k0``, ``k_sum`` in N/m; ``r_med`` in m; ``sigma``).

    Elements whose slip length exceeds the deepest indentation never slip and act as part of
    ``k0``: ``k0``/``k_sum`` are separately identifiable only if the data reach beyond
    ``r_med * exp(3 sigma)``.
    """
    fixed = {"n": n, **{k: v for k, v in start.items() if k not in free}}
    return fit_model(PreisachModel.from_params, depth, force, start, free, fixed)


def plot_fit(result: FitResult, depth, force, ax=None, title: str | None = None):
    """Overlay of data (points) and the fitted model (line): F_ind (N) against I (m)."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    runs, F = _runs(depth, force)
    if ax is None:
        fig, ax = plt.subplots(figsize=(6, 4.2))
    else:
        fig = ax.figure
    F_model = np.concatenate([result.model.force(r, reset=True) for r in runs])
    I = np.concatenate(runs)
    ax.plot(I, F, ".", ms=2, color="0.55", label="data")
    start = 0
    for i, r in enumerate(runs):
        ax.plot(r, F_model[start:start + r.size], "-", lw=1.2, color="C3",
                label="fit" if i == 0 else None)
        start += r.size
    ax.set_xlabel("indentation depth I (m)")
    ax.set_ylabel("F_ind (N)")
    ax.set_title(title or f"{type(result.model).__name__}: rms {100 * result.rms_rel:.2f} %")
    ax.legend(frameon=False)
    return fig
