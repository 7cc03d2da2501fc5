"""The paper's claims, checked on any run directory (simulated, reduced model or measured).

:func:`evaluate` turns a loaded run (:func:`spongemem.results.rundir.load_run`) into a list of
:class:`Claim` rows, each with what was measured, the criterion (issue 3 / the paper) and
whether it holds; a claim whose data the run does not contain is ``n/a``.  States:

- elastic: cycles at gamma <= ``ELASTIC_MAX`` with mu > 0;
- plastic: cycles at gamma >= ``PLASTIC_MIN`` with mu > 0;
- frictionless: cycles at gamma >= ``PLASTIC_MIN`` with rod-rod mu = 0.

Lengths are compared with the mean rod length l of the network (``config.network.l``).
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from pathlib import Path

import numpy as np
from scipy.signal import savgol_filter

from spongemem.results.rundir import PHASES, cycle_energy, cycle_residual, cycle_series

ELASTIC_MAX, PLASTIC_MIN = 0.2, 0.4
ALPHA_RANGE = (1.6, 2.4)      # claim 6: the range of the exponent round the paper's 2
ALPHA_TEXT = f"{ALPHA_RANGE[0]} <= alpha <= {ALPHA_RANGE[1]}"


def alpha_in_range(alpha: float) -> bool:
    """Whether a dissipation exponent lies in claim 6's ALPHA_RANGE."""
    return ALPHA_RANGE[0] <= alpha <= ALPHA_RANGE[1]


@dataclass
class Claim:
    """One checked claim: ``status`` is 'holds', 'fails' or 'n/a'."""

    number: int
    title: str
    measured: str
    criterion: str
    status: str


def _status(ok) -> str:
    return "n/a" if ok is None else ("holds" if ok else "fails")


def _f(v, fmt="{:.3g}") -> str:
    return "-" if v is None or not np.isfinite(v) else fmt.format(v)


class _Run:
    """Column access to a loaded run's cycles and series."""

    def __init__(self, run):
        self.run, self.cyc, self.ser = run, run["cycles"], run["series"]
        self.n = len(self.cyc.get("index", []))
        cfg = run["summary"].get("config", {})
        self.l = float((cfg.get("network") or {}).get("l") or math.nan)
        self.L0 = pristine_width(run)

    def col(self, k):
        return np.asarray(self.cyc[k], float) if self.n else np.zeros(0)

    def text(self, k):
        """A string column ('' throughout for a file written before it existed)."""
        return [str(v) for v in self.cyc.get(k, [""] * self.n)]

    def ratio(self):
        return self.col("I_d_surface") / self.col("I_c")

    def state(self, which):
        g, m = self.col("gamma"), self.col("mu")
        if which == "elastic":
            return (g <= ELASTIC_MAX) & (m > 0)
        return (g >= PLASTIC_MIN) & ((m > 0) if which == "plastic" else (m == 0))

    def protocol(self, name):
        return np.array([str(p) == name for p in self.cyc.get("protocol", [])], bool)

    def branch(self, c, phase, equilibrium=False):
        """Depth (m) and F_ind (N) of cycle ``c`` on its load or unload branch; with
        ``equilibrium``, without the records whose relaxation stopped short of its tolerance."""
        d, f, ph = cycle_series(self.run, c)
        ok = (ph == PHASES.index(phase)) & np.isfinite(d) & np.isfinite(f)
        if equilibrium:
            ok &= ~(cycle_residual(self.run, c) > 1.0)
        return d[ok], f[ok]


def _elastic(r: _Run) -> Claim:
    sel = r.state("elastic")
    v = r.ratio()[sel]
    # a surface left above the reference has not sprung back to it either
    ok = bool(np.all(np.abs(v) <= 0.03)) if v.size else None
    return Claim(1, "elastic state springs back", f"I_d/I_c = {', '.join(_f(x) for x in v) or '-'}",
                 "|I_d(surface)|/I_c <= 0.03 in every elastic cycle", _status(ok))


def _plastic_cycles(r: _Run):
    """The cycles claim 2 covers: "every cycle" in the plastic state with mu > 0 and I_c up
    to 3 rod lengths, whatever its protocol (P1, P2, single indentations)."""
    sel = r.state("plastic")
    if np.isfinite(r.l):
        sel &= r.col("I_c") <= 3.0 * r.l * (1 + 1e-6)
    return sel


def _plastic(r: _Run) -> Claim:
    sel = np.nonzero(_plastic_cycles(r))[0]
    v = r.ratio()[sel]
    ok = bool(np.all(v >= 0.1)) if v.size else None
    txt = f"I_d/I_c = {', '.join(_f(x) for x in v) or '-'}"
    if v.size:
        # which cycle is the weakest: protocol, depth, motion
        c = sel[np.argmin(v)]
        how = [r.text("protocol")[c], f"{_f(r.col('I_c')[c] * 1e3)} mm", r.text("motion")[c]]
        txt += f"; lowest {_f(v.min())} ({', '.join(w for w in how if w)})"
    return Claim(2, "plastic state keeps the dent", txt,
                 "I_d(surface)/I_c >= 0.1 in every plastic cycle with I_c <= 3 l", _status(ok))


def _frictionless(r: _Run) -> Claim:
    rat, Ic = r.ratio(), r.col("I_c")
    motion, proto = np.array(r.text("motion")), np.array(r.text("protocol"))
    zero = np.nonzero(r.state("frictionless"))[0]
    plastic = np.nonzero(_plastic_cycles(r))[0]
    pairs = []
    for c in zero:
        # the same run with mu = 0: the same protocol and depth, the punch moved the same way
        same = plastic[np.isclose(Ic[plastic], Ic[c], rtol=1e-3) & (motion[plastic] == motion[c])
                       & (proto[plastic] == proto[c])]
        if same.size:
            pairs.append((rat[c], float(np.mean(rat[same]))))
    # a frictionless surface left above the reference has not sprung back, and a frictional
    # run that kept no dent (a surface above the reference) has nothing to compare with
    ok = all(abs(v0) <= 0.03 and abs(v0) <= 0.25 * v for v0, v in pairs) if pairs else None
    txt = ", ".join(f"{_f(v0)} (mu > 0: {_f(v)})" for v0, v in pairs) or "-"
    return Claim(3, "friction is the cause", f"mu = 0: I_d/I_c = {txt}",
                 "mu = 0 gives |I_d/I_c| <= 0.03 and <= 1/4 of the frictional value",
                 _status(ok))


def _grip(r: _Run) -> Claim:
    sel = r.state("plastic")
    fmin = r.col("F_min")[sel]
    ok = bool(np.nanmin(fmin) < 0) if fmin.size else None
    return Claim(4, "frictional grip on withdrawal",
                 f"min F_ind = {_f(np.nanmin(fmin) * 1e3) if fmin.size else '-'} mN",
                 "the plastic return branch goes negative (F_ind < 0)", _status(ok))


def _loading_correlation(r: _Run, c0, c1):
    """Correlation of the fluctuations of F(I) about a smooth trend of two loading branches,
    over their records in equilibrium (a quasi-static record whose relaxation stopped short
    of its tolerance is no point of the quasi-static curve: its force is off by up to the
    residual; on the demo's erase check such records carried errors of 0.5 mN on 3.5 mN),
    and the number of grid points."""
    (d0, f0), (d1, f1) = r.branch(c0, "load", True), r.branch(c1, "load", True)
    out = sum(r.branch(c, "load")[0].size for c in (c0, c1)) - d0.size - d1.size
    top = min(d0.max(initial=0), d1.max(initial=0))
    n = int(min(np.sum(d0 > 0), np.sum(d1 > 0)))
    if n < 7 or top <= 0:
        return math.nan, n, out
    grid = np.linspace(0.0, top, n)
    a, b = (np.interp(grid, *_sorted(d, f)) for d, f in ((d0, f0), (d1, f1)))
    w = max(5, (n // 3) | 1)
    fa, fb = a - savgol_filter(a, w, 2), b - savgol_filter(b, w, 2)
    if np.std(fa) == 0 or np.std(fb) == 0:
        return math.nan, n, out
    return float(np.corrcoef(fa, fb)[0, 1]), n, out


def _sorted(d, f):
    o = np.argsort(d, kind="stable")
    return d[o], f[o]


def _erase(r: _Run) -> Claim:
    er = r.run.get("erase", {})
    if not len(er.get("gamma", [])) or not r.n:
        return Claim(5, "erase", "-", "release and re-compression erase the dent", "n/a")
    k = 0
    g, rec = float(er["gamma"][k]), int(er["record"][k]) if "record" in er else -1
    node = float(er["node_rms"][k]) if "node_rms" in er else math.nan
    # the cycles written between the reference compression (after a reset, if any) and the
    # erase: their dents are the ones to erase, their first loading the curve to reproduce
    since = int(er["since"][k]) if "since" in er else 0
    first = r.col("first_record")
    at = np.isclose(r.col("gamma"), g, atol=1e-3) & (r.col("mu") > 0)
    before = np.nonzero(at & (first >= since) & (first < rec))[0]
    after = np.nonzero(at & (first >= rec))[0]
    left = float(er["I_d_old_sites"][k])
    dent = float(np.mean(r.col("I_d_surface")[before])) if before.size else math.nan
    corr, npts, out = (_loading_correlation(r, before[0], after[0])
                       if before.size and after.size else (math.nan, 0, 0))
    l = r.l
    # (value, limit, sense): each must hold; unmeasured (NaN) ones leave the claim n/a
    checks = [(node, 0.05 * l, 1), (float(er["rms"][k]), 0.1 * l, 1), (left, 0.2 * dent, 1),
              (corr, 0.9, -1)]
    measured = [(v, lim, sg) for v, lim, sg in checks if np.isfinite(v) and np.isfinite(lim)]
    failed = any(sg * (v - lim) > 0 for v, lim, sg in measured)
    ok = False if failed else (True if len(measured) == len(checks) else None)
    return Claim(5, "erase", f"node RMS {_f(node / l)} l; surface RMS {_f(er['rms'][k] / l)} l; "
                 f"dent left {_f(100 * left / dent, '{:.0f}')} % of {_f(dent * 1e3)} mm; "
                 f"fluctuation correlation {_f(corr, '{:.2f}')} ({npts} points"
                 + (f"; {out} records out of equilibrium left out)" if out else ")"),
                 "node RMS <= 0.05 l, surface RMS <= 0.1 l, dent left <= 20 %, correlation >= 0.9 "
                 "(over the records in equilibrium)",
                 _status(ok))


def _fresh(r: _Run):
    """Cycles that are the first indentation since a compression (a compress record lies
    between the previous cycle's start and theirs), or the run's first cycle."""
    first = r.col("first_record")
    ph = np.asarray(r.ser.get("phase", []))
    comp = np.nonzero(ph == PHASES.index("compress"))[0]
    out = np.zeros(r.n, bool)
    for c in range(r.n):
        out[c] = c == 0 or bool(np.any((comp >= first[c - 1]) & (comp < first[c])))
    return out


def dissipation_cycles(run) -> tuple[str, np.ndarray] | None:
    """The cycles claim 6 fits Delta-epsilon ~ I_c^alpha on, for a loaded run (``load_run``):
    (what they are, boolean mask over the cycles), or None without enough depths. The
    figure of fig. 2d draws the same fit."""
    return _dissipation_cycles(_Run(run))


def _dissipation_cycles(r: _Run):
    # the paper's fig. 2d: loops of indentations into the erased, re-compressed sample: P1
    # cycles and the first cycle of every P2 sequence (the same protocol); without three such
    # depths all plastic P2 cycles stand in, whose loops start from the previous dent
    # (one motion: loops of a quasi-static punch dissipate less than at a rate, and a fit
    # across both would measure the difference; the P1 cycles' motion, else the first's)
    plastic = r.state("plastic") & (r.col("I_c") > 0) & (r.col("dissipated_energy") > 0)
    fresh = plastic & (r.protocol("P1") | (r.protocol("P2") & _fresh(r)))
    motion = np.array(r.text("motion"))
    for name, sel, depths in (("P1 loops", fresh, 3), ("P2", plastic & r.protocol("P2"), 2)):
        if sel.any():
            p1 = sel & r.protocol("P1")
            sel = sel & (motion == motion[p1 if p1.any() else sel][0])
        if np.unique(np.round(r.col("I_c")[sel], 9)).size >= depths:
            return name, sel
    return None


def _dissipation(r: _Run) -> Claim:
    found = _dissipation_cycles(r)
    if found is None:
        return Claim(6, "dissipation ~ I_c^alpha", "-", ALPHA_TEXT, "n/a")
    name, sel = found
    Ic, dE = r.col("I_c")[sel], r.col("dissipated_energy")[sel]
    alpha, err = power_law_exponent(Ic, dE)
    span = float(Ic.max() / Ic.min())
    # the same power law of the loop's friction and viscous parts (simulated runs): which
    # dissipation sets the exponent
    parts = [cycle_energy(r.run, c) for c in np.flatnonzero(sel)] if "energy" in r.ser else []
    split = []
    for k in ("friction", "viscous"):
        v = np.array([p[k] for p in parts])
        if v.size and np.all(np.isfinite(v) & (v > 0)):
            split.append(f"{k} part {power_law_exponent(Ic, v)[0]:.2f}")
    return Claim(6, "dissipation ~ I_c^alpha",
                 f"alpha = {alpha:.2f} +- {_f(err, '{:.2f}')} ({name}, {sel.sum()} cycles, I_c "
                 f"over a factor {span:.2g})" + (f"; {', '.join(split)}" if split else ""),
                 f"{ALPHA_TEXT} in the plastic state", _status(alpha_in_range(alpha)))


def profile_bin(run) -> float:
    """The width (m) of the surface profile's bins of a loaded run (NaN without a profile):
    a decay length D under it is not resolved."""
    x = np.asarray(run.get("x", []), float)
    return float(np.mean(np.diff(x))) if x.size > 1 else math.nan


def pristine_width(run) -> float:
    """The uncompressed sample width L0 (m) of a loaded run, from its profile bins (their
    centres span it symmetrically; NaN without a profile)."""
    x = np.asarray(run.get("x", []), float)
    return float(x[0] + x[-1]) if x.size > 1 else math.nan


def power_law_exponent(x, y):
    """Least-squares slope of log y against log x and its standard error (NaN with fewer
    than three points): the exponent of y ~ x^alpha.

    Examples
    --------
    >>> a, e = power_law_exponent([1.0, 2.0, 4.0], [3.0, 12.0, 48.0])
    >>> round(a, 12), round(e, 12)
    (2.0, 0.0)
    """
    lx, ly = np.log(np.asarray(x, float)), np.log(np.asarray(y, float))
    slope, icpt = np.polyfit(lx, ly, 1)
    n = lx.size
    if n < 3:
        return float(slope), math.nan
    res = ly - (slope * lx + icpt)
    se = math.sqrt(float(res @ res) / (n - 2) / float(np.sum((lx - lx.mean()) ** 2)))
    return float(slope), se


def _localisation(r: _Run, sample: str = "") -> Claim:
    """Claim 7 on the cycles of ``r``; ``sample`` (e.g. '28 x 8 sample, wide/') names the
    run it is measured on when that is not the run whose claims these are."""
    D, dD = r.col("D"), r.col("D_err")
    nan = np.full(r.n, math.nan)          # (files written before the free fit's error)
    Df, dDf = (r.col(k) if k in r.cyc else nan for k in ("D_free", "D_free_err"))
    out, fits = [], []
    for which in ("elastic", "plastic"):
        s = r.state(which) & np.isfinite(D)
        if not s.any():
            out.append((math.nan, math.nan, math.nan))
            fits.append((math.nan, math.nan))
            continue
        free = _free_surface(r, s)
        out.append((float(np.mean(D[s])), float(np.sqrt(np.sum(dD[s] ** 2)) / s.sum()),
                    float(np.min(free / D[s]))))
        fits.append((float(np.mean(Df[s])), float(np.sqrt(np.sum(dDf[s] ** 2)) / s.sum())))
    (De, ee, fe), (Dp, ep, fp) = out
    bin_ = profile_bin(r.run)
    # the difference must exceed its standard error: a fit that does not constrain D (a
    # profile that is not exponential) must not count as a localised dent, nor a plastic
    # decay within one profile bin as shorter than that bin
    ok = None if not np.isfinite(De + Dp) else bool(
        De - np.fmax(Dp, bin_) > math.hypot(ee, ep) and min(fe, fp) >= 5.0)

    def length(D, err):
        # a decay within one profile bin is not resolved: only its bound means anything
        return f"{_f(D * 1e3)} +- {_f(err * 1e3, '{:.2g}')} mm" + (
            f" (under the profile's {bin_ * 1e3:.3g} mm bins: a bound)" if D < bin_ else "")
    return Claim(7, "plastic dent more localised",
                 (f"on the {sample}: " if sample else "") + f"D elastic {length(De, ee)}, "
                 f"plastic {length(Dp, ep)}; with a free amplitude "
                 + " and ".join(f"{_f(d * 1e3)} +- {_f(e * 1e3, '{:.2g}')} mm ({w})"
                                for (d, e), w in zip(fits, ("elastic", "plastic")))
                 + f"; free surface >= {_f(min(fe, fp), '{:.1f}')} D"
                 + (" (too narrow a sample to tell)" if min(fe, fp) < 5.0 else ""),  # not for NaN
                 "D(plastic) < D(elastic) by more than the standard "
                 "error (a plastic D under the profile's bins counts as one bin), with >= 5 D "
                 "of free surface on each side", _status(ok))


def _free_surface(r: _Run, sel):
    return free_surface(r.col("gamma")[sel], r.col("x")[sel], r.col("half_width")[sel], r.L0)


def free_surface(gamma, x, half_width, L0):
    """Free surface (m) between an indenter's edge and the nearer plate: the plates close
    symmetrically from 0 and ``L0`` (m) to strain ``gamma``; ``x`` and ``half_width`` (m) the
    indenter's centre and half width.

    Examples
    --------
    >>> round(float(free_surface(0.5, 0.01, 0.001, 0.02)), 12)    # plates at 5 and 15 mm
    0.004
    """
    g, x, hw = (np.asarray(v, float) for v in (gamma, x, half_width))
    return np.minimum(x - hw - 0.5 * g * L0, L0 * (1 - 0.5 * g) - x - hw)


def compression_slopes(gamma, sigma, gamma_c, gamma_d):
    """Initial modulus, plateau slope and densification slope (Pa) of a loading curve."""
    g, s = np.asarray(gamma, float), np.asarray(sigma, float)
    o = np.argsort(g, kind="stable")
    g, s = g[o], s[o]
    lin = (g > 0) & (g <= gamma_c)
    E0 = float(np.sum(g[lin] * s[lin]) / np.sum(g[lin] ** 2)) if lin.sum() >= 2 else math.nan
    top = gamma_d if gamma_d is not None else g.max()
    pl = (g >= gamma_c) & (g <= top)
    E1 = float(np.polyfit(g[pl], s[pl], 1)[0]) if pl.sum() >= 3 else math.nan
    dn = g >= top
    E2 = float(np.polyfit(g[dn], s[dn], 1)[0]) if gamma_d is not None and dn.sum() >= 3 else math.nan
    return E0, E1, E2


def _compression(r: _Run) -> Claim:
    ser = r.ser
    comp = r.run["summary"].get("compression") or {}
    gc, gd = comp.get("gamma_c"), comp.get("densification_gamma")
    ph = np.asarray(ser.get("phase", []))
    sel = ph == PHASES.index("compress")
    if gc is None or sel.sum() < 6:
        return Claim(8, "compression: linear, plateau, densification", "-",
                     "plateau slope <= 1/5 of the initial one, then stiffening", "n/a")
    recs = r.run.get("attrs", {}).get("compression_records")
    if recs is not None and len(recs) == 2:
        seg = np.arange(int(recs[0]), int(recs[1]) + 1)   # the curve the summary was taken from
    else:
        # the deepest compression that starts from gamma = 0 (the erased sample)
        idx = np.nonzero(sel)[0]
        segs = np.split(idx, np.nonzero(np.diff(idx) > 1)[0] + 1)
        g = np.asarray(ser["gamma"], float)
        segs = [q for q in segs if g[max(q[0] - 1, 0)] < 0.01] or segs
        seg = max(segs, key=lambda q: g[q].max())
    E0, E1, E2 = compression_slopes(ser["gamma"][seg], ser["sigma_plate"][seg], gc, gd)
    ok = None if not np.isfinite(E0 + E1) else bool(E1 <= 0.2 * E0 and (E2 > E1 if np.isfinite(E2)
                                                                         else False))
    return Claim(8, "compression: linear, plateau, densification",
                 f"gamma_c {gc:.3f}; slopes {_f(E0)} / {_f(E1)} / {_f(E2)} Pa (ratio "
                 f"{_f(E0 / E1 if E1 else math.nan, '{:.1f}')})",
                 "plateau slope <= 1/5 of the initial one, then stiffening", _status(ok))


def return_point_memory(curves, tol: float = 0.1):
    """Return-point memory of one P2 sequence (paper section 2).

    ``curves`` are the loading branches (I_c (m), depth (m), F_ind (N)) of cycles n = 1, 2, ...
    with growing I_c. The pristine envelope Lambda_k is the loading curve the sample would have
    followed with no stored deformation: cycle 1's branch, continued by the virgin part
    (I > I_c^(m-1)) of each later cycle m. Cycle n should stay below Lambda_k for I < I_c^(n-1)
    (within ``tol`` of it, plus 2 % of its value at I_c^(n-1), for the branch's fluctuations)
    and meet it at I_c^(n-1): the join error is |F_n - Lambda_k| / Lambda_k there.

    Returns (worst join error, whether every cycle stayed below, number of cycles checked).

    Examples
    --------
    >>> I = np.linspace(0, 2e-3, 81)
    >>> virgin = lambda d: 5.0 * d ** 1.5                       # N, d in m
    >>> reload = lambda d, Ip: np.where(d < Ip, virgin(Ip) * np.clip((d - Ip / 4) / (0.75 * Ip),
    ...                                 0, None) ** 2, virgin(d))
    >>> cyc = [(Ic, I[I <= Ic], reload(I[I <= Ic], Ip)) for Ic, Ip in ((1e-3, 0), (2e-3, 1e-3))]
    >>> err, below, n = return_point_memory(cyc)
    >>> bool(err < 1e-12), below, n
    (True, True, 1)
    """
    errs, below = [], True
    env_d, env_f = np.zeros(0), np.zeros(0)
    reached = 0.0
    for Ic, d, f in curves:
        d, f = _sorted(np.asarray(d, float), np.asarray(f, float))
        if d.size < 2:
            return math.nan, False, 0
        if env_d.size >= 2 and reached > 0.0:
            Fk = float(np.interp(reached, env_d, env_f))
            Fn = float(np.interp(reached, d, f))
            errs.append(abs(Fn - Fk) / Fk if Fk > 0 else math.nan)
            inside = d < reached
            below &= bool(np.all(f[inside] <= (1.0 + tol) * np.interp(d[inside], env_d, env_f)
                                 + 0.02 * Fk))
        virgin = d > reached
        env_d, env_f = np.concatenate([env_d, d[virgin]]), np.concatenate([env_f, f[virgin]])
        reached = max(reached, float(Ic))
    if not errs:
        return math.nan, below, 0
    return float(np.nanmax(errs)), below, len(errs)


def _return_point(r: _Run) -> Claim:
    """P2 loading curves stay below the pristine envelope up to the previous I_c and meet it
    there within 10 %, in every sequence of plastic P2 cycles (same gamma, mu and motion,
    growing I_c, no other cycle or compression between). The paper indents slowly (0.1 mm/s,
    to see the elastic response): where the run has quasi-static sequences, they decide;
    the others are reported beside them."""
    p2 = np.nonzero(r.protocol("P2") & r.state("plastic"))[0]
    fresh = _fresh(r)
    g, mu, Ic, motion = r.col("gamma"), r.col("mu"), r.col("I_c"), r.text("motion")
    seqs = []
    for c in p2:
        s = seqs[-1] if seqs else None
        if s and c == s[-1] + 1 and not fresh[c] and np.isclose(g[c], g[s[-1]], atol=1e-3) \
                and mu[c] == mu[s[-1]] and motion[c] == motion[s[-1]] and Ic[c] > Ic[s[-1]]:
            s.append(c)
        else:
            seqs.append([c])
    res = {}       # motion: [worst join error, stayed below, cycles checked]
    for s in seqs:
        e, b, k = return_point_memory([(Ic[c], *r.branch(c, "load")) for c in s])
        if k:
            w = res.setdefault(motion[s[0]], [-math.inf, True, 0])
            w[:] = [max(w[0], e), w[1] and b, w[2] + k]
    if not res:
        return Claim(9, "return-point memory in P2", "-", "", "n/a")

    def said(m, w):
        name = {"quasistatic": "quasi-static", "": "P2"}.get(m, m)
        return (f"{name}: joins the pristine envelope at I_c^(n-1) within {100 * w[0]:.0f} % "
                f"(worst of {w[2]} cycles); {'stays' if w[1] else 'does not stay'} below it "
                "before")
    key = "quasistatic" if "quasistatic" in res else None
    deciding = [res[key]] if key else list(res.values())
    worst, below = max(w[0] for w in deciding), all(w[1] for w in deciding)
    order = sorted(res, key=lambda m: m != key)
    return Claim(9, "return-point memory in P2", "; ".join(said(m, res[m]) for m in order),
                 "below the envelope until I_c^(n-1), then joins it within 10 % (quasi-static "
                 "P2 where the run has it: the paper's slow indentation)",
                 _status(below and worst <= 0.1))


def evaluate(run, wide=None) -> list[Claim]:
    """Check the paper's claims (issue 3 numbering) on a loaded run; with ``wide`` (a loaded
    run on a sample wide enough to constrain D, as the demo's ``wide/``), claim 7 is measured
    on that run instead."""
    r = _Run(run)
    localisation = _localisation
    if wide is not None:
        net = wide["summary"]["config"].get("network") or {}
        sample = f"{net.get('nx')} x {net.get('ny')} sample, {Path(wide['dir']).name}/"

        def localisation(_):
            return _localisation(_Run(wide), sample)
    return [f(r) for f in (_elastic, _plastic, _frictionless, _grip, _erase, _dissipation,
                           localisation, _compression, _return_point)]


def claims_markdown(claims: list[Claim]) -> str:
    """A Markdown table of the claims."""
    rows = ["| # | claim | measured | criterion | status |", "|---|---|---|---|---|"]
    rows += [f"| {c.number} | {c.title} | {c.measured} | {c.criterion} | **{c.status}** |"
             for c in claims]
    return "\n".join(rows)
