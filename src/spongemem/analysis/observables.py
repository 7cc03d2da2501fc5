"""Observables of indentation cycles, dent profiles and compression curves (SI units).

Pure functions of arrays, so that simulated runs, reduced models and measured rig data go
through the same code. Definitions follow ``shared/CONVENTIONS.md``.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import curve_fit


def _trapz(y, x):
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x))) if len(x) > 1 else 0.0


def cycle_observables(depth, force) -> dict:
    """I_c, I_d (force), dissipated energy, F_max, F_min of one indent + withdraw.

    Parameters
    ----------
    depth : (n,) indentation depth I along the cycle in m (I > 0 into the sample), in time order.
    force : (n,) F_ind in N (positive when the sample pushes the indenter up).

    Returns
    -------
    dict with ``I_c`` (m, the largest depth), ``I_d_force`` (m: the depth at which F_ind first
    returns to zero during withdrawal, linearly interpolated; None when it never does),
    ``dissipated_energy`` (J: the loop integral of F_ind dI along the path, the area enclosed
    by the loop), ``F_max``, ``F_min`` (N).

    Examples
    --------
    >>> I = np.r_[np.linspace(0, 1, 11), np.linspace(1, 0, 11)[1:]]
    >>> F = np.r_[np.linspace(0, 2, 11), np.linspace(2, -0.5, 11)[1:]]  # returns to 0 at 0.2
    >>> ob = cycle_observables(I * 1e-3, F)
    >>> round(ob["I_d_force"] * 1e3, 6), round(ob["dissipated_energy"] * 1e3, 6)
    (0.2, 0.25)
    """
    I = np.asarray(depth, float)
    F = np.asarray(force, float)
    if I.shape != F.shape or I.ndim != 1 or len(I) < 2:
        raise ValueError("depth and force must be 1-D arrays of the same length >= 2")
    ok = np.isfinite(I) & np.isfinite(F)
    I, F = I[ok], F[ok]
    k = int(np.argmax(I))
    I_d = None
    for q in range(k + 1, len(I)):
        if F[q] <= 0.0:
            f0, f1 = F[q - 1], F[q]
            w = f0 / (f0 - f1) if f0 > 0 else 0.0
            I_d = float(I[q - 1] + w * (I[q] - I[q - 1]))
            break
    return {"I_c": float(I[k]), "I_d_force": I_d, "dissipated_energy": _trapz(F, I),
            "F_max": float(F.max()), "F_min": float(F.min())}


def k_eff(depth, force, min_depth: float = 0.0):
    """Effective stiffness k_eff = F_ind / I (N/m) where I > ``min_depth`` (m), else NaN."""
    I = np.asarray(depth, float)
    F = np.asarray(force, float)
    out = np.full(I.shape, np.nan)
    m = I > max(min_depth, 0.0)
    out[m] = F[m] / I[m]
    return out


def envelopes(cycles, grid):
    """Envelopes of k_eff over P2 cycles on a depth ``grid`` (m).

    ``cycles`` is a sequence of (depth, force) arrays in time order. Lambda_k, the pristine
    loading envelope, is k_eff on the virgin parts of the loading branches (depths beyond every
    earlier cycle's I_c). Lambda_r, the return envelope, is the lowest k_eff of any unloading
    branch at each depth. Both in N/m, NaN where no branch reaches.
    """
    grid = np.asarray(grid, float)
    lam_k = np.full(grid.shape, np.nan)
    lam_r = np.full(grid.shape, np.nan)
    reached = 0.0
    for depth, force in cycles:
        I, F = np.asarray(depth, float), np.asarray(force, float)
        k = int(np.argmax(I))
        for part, virgin in ((slice(0, k + 1), True), (slice(k, None), False)):
            Ib, Fb = I[part], F[part]
            order = np.argsort(Ib, kind="stable")
            Ib, Fb = Ib[order], Fb[order]
            if len(Ib) < 2:
                continue
            inside = (grid >= Ib[0]) & (grid <= Ib[-1]) & (grid > 0)
            kb = np.full(grid.shape, np.nan)
            kb[inside] = np.interp(grid[inside], Ib, Fb) / grid[inside]
            if virgin:
                m = inside & (grid > reached)
                lam_k[m] = kb[m]
            else:
                lam_r = np.fmin(lam_r, kb)
        reached = max(reached, float(I[k]))
    return lam_k, lam_r


def dent_profile(centres, h, xc: float, half_width: float):
    """Distances from the indenter's edge (m) and the depths below the reference (m) outside
    the footprint, both sides pooled (x >= 0)."""
    c = np.asarray(centres, float)
    d = np.abs(c - xc) - half_width
    m = (d >= 0) & np.isfinite(h)
    return d[m], np.asarray(h, float)[m]


def fit_decay(x, h, I: float | None = None) -> dict:
    """Fit the dent profile h(x) = I exp(-x/D) (``I`` given: the paper's form) or
    A exp(-x/D) (``I`` None: free amplitude) by least squares.

    Returns ``D`` (m) and its standard error ``D_err`` (m) from the fit covariance, ``A`` (m),
    and ``rms`` (m) of the residual; NaN entries when fewer than three points or no decay.

    Examples
    --------
    >>> x = np.linspace(0, 5e-3, 20)
    >>> f = fit_decay(x, 1e-3 * np.exp(-x / 1.5e-3), I=1e-3)
    >>> round(f["D"] * 1e3, 6)
    1.5
    """
    x = np.asarray(x, float)
    h = np.asarray(h, float)
    bad = {"D": math.nan, "D_err": math.nan, "A": math.nan, "rms": math.nan}
    m = np.isfinite(x) & np.isfinite(h)
    x, h = x[m], h[m]
    if len(x) < 3 or not np.any(h > 0):
        return bad
    span = max(float(x.max() - x.min()), 1e-12)
    D0 = 0.3 * span
    try:
        if I is not None:
            p, cov = curve_fit(lambda s, D: I * np.exp(-s / D), x, h, p0=[D0],
                               bounds=([1e-6 * span], [1e3 * span]))
            A, D, dD = float(I), float(p[0]), float(math.sqrt(max(cov[0, 0], 0.0)))
        else:
            p, cov = curve_fit(lambda s, A, D: A * np.exp(-s / D), x, h,
                               p0=[max(float(h.max()), 1e-12), D0],
                               bounds=([0.0, 1e-6 * span], [np.inf, 1e3 * span]))
            A, D, dD = float(p[0]), float(p[1]), float(math.sqrt(max(cov[1, 1], 0.0)))
    except (RuntimeError, ValueError):
        return bad
    rms = float(np.sqrt(np.mean((A * np.exp(-x / D) - h) ** 2)))
    return {"D": D, "D_err": dD, "A": A, "rms": rms}


def dent_observables(centres, reference, at_max, after, xc: float, half_width: float,
                     I_c: float) -> dict:
    """The surface observables of one indentation from profiles h(x) (m) on bins at
    ``centres`` (m): the unindented ``reference``, the surface ``at_max`` depth and ``after``
    the withdrawal; the indenter at ``xc`` (m) with footprint half-width ``half_width`` (m)
    at its deepest, I_c (m).

    Returns ``I_d_surface`` (m: the mean depth of the surface below the reference over the
    footprint after withdrawal, at least the bin under the axis; < 0 above it), the decay
    length of the dent at maximum depth in the paper's form h = I_c exp(-x/D), ``D`` and
    ``D_err`` (m), and with a free amplitude, ``D_free``, ``D_free_err`` and ``A_free`` (m).

    Examples
    --------
    >>> x = np.linspace(-5e-3, 5e-3, 101)
    >>> ref = np.zeros_like(x)
    >>> at_max = -1e-3 * np.exp(-np.clip(np.abs(x) - 1e-3, 0, None) / 5e-4)
    >>> ob = dent_observables(x, ref, at_max, 0.2 * at_max, 0.0, 1e-3, 1e-3)
    >>> round(ob["I_d_surface"] * 1e3, 6), round(ob["D"] * 1e3, 4)
    (0.2, 0.5)
    """
    c = np.asarray(centres, float)
    ref = np.asarray(reference, float)
    foot = footprint_mask(c, xc, half_width)
    I_d = float(np.nanmean(ref[foot] - np.asarray(after, float)[foot]))
    x, h = dent_profile(c, ref - np.asarray(at_max, float), xc, half_width)
    paper, free = fit_decay(x, h, I=I_c), fit_decay(x, h)
    return {"I_d_surface": I_d, "D": paper["D"], "D_err": paper["D_err"], "D_free": free["D"],
            "D_free_err": free["D_err"], "A_free": free["A"]}


def footprint_mask(centres, xc: float, half_width: float) -> np.ndarray:
    """The profile bins (centres in m) under an indenter at ``xc`` (m) with footprint
    half-width ``half_width`` (m): at least the bin under its axis."""
    c = np.asarray(centres, float)
    return np.abs(c - xc) <= max(half_width, 0.5 * (c[1] - c[0]))


def footprint_contact(centres, reference, at_max, xc: float, half_width: float, face: float,
                      tol: float) -> dict:
    """How much of a flat punch's footprint one indentation presses down, from profiles h(x)
    (m) on bins at ``centres`` (m): the unindented ``reference`` and the surface ``at_max``
    depth, when the punch's face stood at height ``face`` (m); the punch at ``xc`` (m),
    footprint half-width ``half_width`` (m). For a flat punch only: a round indenter has no
    face at one height. Bins where either profile is NaN are left out.

    Returns ``roughness`` (m: the reference's peak to valley over the footprint),
    ``touched`` (the fraction of the footprint's bins whose surface at maximum depth reaches
    up to within ``tol``, m, of the face) and ``push`` (m: the mean depth of the surface
    below the reference over the footprint at maximum depth; I_c on a flat surface pressed
    flat). All NaN when no bin of the footprint has both profiles.

    Examples
    --------
    A surface with one bump of 1 mm on a flat bed, pressed 0.5 mm below the bump's top: the
    bump's bin is pushed 0.5 mm, the rest of the footprint untouched.

    >>> x = np.linspace(-2e-3, 2e-3, 9)
    >>> ref = np.where(x == 0, 1e-3, 0.0)
    >>> at_max = np.minimum(ref, 0.5e-3)
    >>> fc = footprint_contact(x, ref, at_max, 0.0, 2e-3, 0.5e-3, tol=1e-4)
    >>> round(fc["roughness"] * 1e3, 6), round(fc["touched"], 6), round(fc["push"] * 1e3, 6)
    (1.0, 0.111111, 0.055556)
    """
    ref, low = np.asarray(reference, float), np.asarray(at_max, float)
    foot = footprint_mask(centres, xc, half_width) & np.isfinite(ref) & np.isfinite(low)
    if not foot.any():
        return {"roughness": math.nan, "touched": math.nan, "push": math.nan}
    return {"roughness": float(np.ptp(ref[foot])),
            "touched": float(np.mean(low[foot] >= face - tol)),
            "push": float(np.mean(ref[foot] - low[foot]))}


def compression_observables(gamma, sigma) -> dict:
    """gamma_c, plateau stress (Pa) and densification onset of a loading curve sigma(gamma).

    - Densification onset: the strain of maximal energy-absorption efficiency
      eta(gamma) = (integral of sigma dgamma) / sigma(gamma) (Li, Mines & Birch 2006); None
      when eta still rises at the end of the curve (densification not reached).
    - gamma_c: the knee of a continuous two-line fit (sigma = E0 gamma through the origin up to
      gamma_c, a straight plateau after), by least squares over every candidate knee, on the
      curve up to densification.
    - Plateau stress: the mean sigma between gamma_c and densification (or the curve's end).
    All None when the curve has fewer than six points with gamma > 0.
    """
    g = np.asarray(gamma, float)
    s = np.asarray(sigma, float)
    m = np.isfinite(g) & np.isfinite(s)
    g, s = g[m], s[m]
    order = np.argsort(g, kind="stable")
    g, s = g[order], s[order]
    out = {"gamma_c": None, "plateau_stress": None, "densification_gamma": None}
    pos = g > 0
    if pos.sum() < 6:
        return out
    work = np.concatenate([[0.0], np.cumsum(0.5 * (s[1:] + s[:-1]) * np.diff(g))])
    with np.errstate(divide="ignore", invalid="ignore"):
        eta = np.where(s > 0, work / s, np.nan)
    end = len(g)
    if np.isfinite(eta).any():
        q = int(np.nanargmax(eta))
        if q < len(g) - 2 and g[q] > 0:
            out["densification_gamma"] = float(g[q])
            end = q + 1
    gg, ss = g[:end], s[:end]
    best = (math.inf, None)
    for k in range(2, len(gg) - 2):
        gc = gg[k]
        # sigma = E0 min(g, gc) + E1 max(g - gc, 0): linear in (E0, E1)
        A = np.stack([np.minimum(gg, gc), np.maximum(gg - gc, 0.0)], 1)
        coef, *_ = np.linalg.lstsq(A, ss, rcond=None)
        res = float(np.sum((A @ coef - ss) ** 2))
        if coef[0] > 0 and res < best[0]:
            best = (res, k)
    if best[1] is None:
        return out
    gc = float(gg[best[1]])
    out["gamma_c"] = gc
    out["plateau_stress"] = float(np.mean(ss[gg >= gc]))
    return out
