"""From a rig record to the observables of a run: forces, strain, depth zero, cycles.

Method (every step is deterministic and documented so a measured run can be audited):

1. **Forces.** ``F = gain (V - offset)`` per sensor (:mod:`~spongemem.data.calibration`).
   No smoothing by default: the paper's reproducible force fluctuations are signal.  With
   ``processing.smooth = w`` both forces pass a Savitzky-Golay filter of window ``w`` samples.
2. **Strain.** ``gamma = s (p - p_L0) / L0`` with ``p`` the plate-stage position, ``p_L0`` the
   position where the separation is ``L0`` (default: the first sample) and ``s = +1`` when an
   increasing position closes the gap.  ``sigma_plate = F_plate / plate_area`` (Pa, default
   area ``L0^2``, the paper's cube).
3. **Turning points** of the vertical indenter coordinate ``z`` (up; the stage position, or its
   negative when the stage axis points down): a reversal larger than ``turn_tolerance``
   (default 1 % of the range of ``z``) ends a monotone segment, so stage jitter and holds do
   not split segments.  A *cycle* runs from the start of a downward segment (a top) through its
   bottom to the next top: loading is top -> bottom, unloading bottom -> next top.
4. **Depth zero (first contact).**  Baseline: every sample before the first downward segment
   starts plus the first ``baseline_fraction`` of that segment (at least ``min_baseline``
   samples), where the indenter is still in air.  Its level ``b`` is the median and its noise
   ``s_b`` is 1.4826 x the median absolute deviation (robust against a stray spike).  Contact
   is the first sample of the first loading segment with ``F_ind > b + contact_sigma s_b``;
   ``I = z_contact - z``.  The threshold makes the zero late: depths come out too small by
   about ``contact_sigma s_b / k0`` plus one sample step (``k0`` the initial contact
   stiffness); this estimate is stored as ``analysis.zero_uncertainty`` (m).  One zero serves
   the whole record, which therefore must hold one strain (P2, or single indentations).
5. **Observables** of each cycle (one that reaches below the zero) by
   :func:`spongemem.analysis.observables.cycle_observables`; compression observables by
   :func:`~spongemem.analysis.observables.compression_observables` on the plate's loading
   samples before the first cycle, when the record has them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from spongemem.analysis.observables import compression_observables, cycle_observables
from spongemem.data.calibration import RigConfig, parse_quantity
from spongemem.data.rig import RigRecord
from spongemem.errors import InputError
from spongemem.results.rundir import PHASES


@dataclass
class Analysis:
    """A processed rig record (SI units, one entry per sample unless said otherwise)."""

    time: np.ndarray
    gamma: np.ndarray
    plate_force: np.ndarray         # N, compressive > 0
    sigma_plate: np.ndarray         # Pa
    z: np.ndarray                   # m, vertical indenter-stage coordinate, up
    depth: np.ndarray               # m, NaN before the first cycle
    force: np.ndarray               # N, F_ind
    phase: np.ndarray               # index into PHASES
    cycle: np.ndarray               # cycle index, -1 outside cycles
    cycles: list = field(default_factory=list)      # one dict per cycle
    compression: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)        # L0, contact, tolerances (JSON-able)


def turning_points(z, tol: float) -> list[tuple[int, int]]:
    """Alternating extrema of ``z``: ``(index, +1)`` for a top, ``(index, -1)`` for a bottom.

    A reversal counts once ``z`` has come back by more than ``tol`` (m) from the running
    extreme; on a plateau (a hold) the last sample is taken, i.e. where the motion resumes.
    An extreme still open at the end of the record is included.
    """
    z = np.asarray(z, float)
    out: list[tuple[int, int]] = []
    hi = lo = 0
    direction = 0
    for i in range(1, len(z)):
        if direction >= 0 and z[i] >= z[hi]:
            hi = i
        if direction <= 0 and z[i] <= z[lo]:
            lo = i
        if direction >= 0 and z[i] < z[hi] - tol:
            out.append((hi, +1))
            direction, lo = -1, i
        elif direction <= 0 and z[i] > z[lo] + tol:
            out.append((lo, -1))
            direction, hi = +1, i
    if direction == -1:
        out.append((lo, -1))
    elif direction == +1:
        out.append((hi, +1))
    return out


def _robust_level(x) -> tuple[float, float]:
    """Median and robust standard deviation (1.4826 MAD; plain std when the MAD is 0)."""
    med = float(np.median(x))
    s = 1.4826 * float(np.median(np.abs(x - med)))
    if s == 0.0:
        s = float(np.std(x))
    return med, s


def _sample_width(rec: RigRecord, cfg: RigConfig) -> float:
    g = cfg.geometry
    if g.L0 is not None:
        return g.L0
    if g.L0_parameter in rec.parameters:
        L0 = parse_quantity(rec.parameters[g.L0_parameter], "length",
                            f"parameter '{g.L0_parameter}'")
        if not L0 > 0:
            raise InputError(f"parameter '{g.L0_parameter}'", "must be > 0 m")
        return L0
    raise InputError("geometry.L0", "the sample width L0 is needed: set [geometry] L0 (m) in "
                     f"the calibration file, pass --L0, or record a '{g.L0_parameter}' parameter")


def _smooth(x, cfg: RigConfig):
    w = cfg.processing.smooth
    if not w:
        return x
    if w > len(x):
        raise InputError("processing.smooth", f"window {w} exceeds the {len(x)} samples")
    from scipy.signal import savgol_filter
    return savgol_filter(x, w, min(cfg.processing.smooth_order, w - 1))


def analyse_record(rec: RigRecord, cfg: RigConfig) -> Analysis:
    """Process a validated record (see the module docstring); writes nothing.

    Raises
    ------
    InputError
        When the record holds no usable indentation (no contact, no cycle, a changing strain).
    """
    n = len(rec.time)
    pr, geo = cfg.processing, cfg.geometry
    L0 = _sample_width(rec, cfg)
    area = geo.plate_area or L0 * L0
    F_ind = _smooth(cfg.sensors.indenter.force(rec.indenter_voltage), cfg)
    F_pl = _smooth(cfg.sensors.plate.force(rec.plate_voltage), cfg)
    s = 1.0 if geo.plate_closing == "increasing" else -1.0
    p_L0 = rec.plate[0] if geo.plate_at_L0 is None else geo.plate_at_L0
    gamma = s * (rec.plate - p_L0) / L0
    z = rec.indenter if geo.indenter_axis == "up" else -rec.indenter
    span = float(z.max() - z.min())
    if span <= 0:
        raise InputError(f"column '{rec.headers['indenter']}'", "the indenter never moves")
    tol = pr.turn_tolerance or 0.01 * span
    ext = turning_points(z, tol)
    bottoms = [q for q, (i, kind) in enumerate(ext) if kind == -1]
    if not bottoms:
        raise InputError(f"column '{rec.headers['indenter']}'",
                         "the indenter never moves down and back (no indentation cycle); check "
                         "geometry.indenter_axis")
    # ---- depth zero: first contact on the first loading segment
    b1 = ext[bottoms[0]][0]
    s0 = ext[bottoms[0] - 1][0] if bottoms[0] > 0 else 0
    nb = s0 + max(pr.min_baseline, int(pr.baseline_fraction * (b1 - s0)))
    if nb >= b1:
        raise InputError("processing.baseline_fraction", f"only {b1} samples before the first "
                         f"bottom, fewer than the {pr.min_baseline} baseline samples needed")
    base, sb = _robust_level(F_ind[:nb])
    thr = base + pr.contact_sigma * sb
    above = np.nonzero(F_ind[s0:b1 + 1] > thr)[0]
    if not above.size:
        raise InputError(f"column '{rec.headers['indenter_voltage']}'",
                         f"no contact: F_ind never exceeds the baseline + {pr.contact_sigma:g} "
                         f"sigma (= {thr:.4g} N) before the first bottom at line {rec.lines[b1]}")
    ic = s0 + int(above[0])
    if ic < nb:
        raise InputError("processing.baseline_fraction", f"contact at line {rec.lines[ic]} lies "
                         "inside the baseline window; lower baseline_fraction")
    z0 = float(z[ic])
    depth = z0 - z
    # zero bias estimate: threshold over the initial slope plus one sample step
    seg = slice(ic, min(ic + 10, b1 + 1))
    k0 = float(np.polyfit(depth[seg], F_ind[seg], 1)[0]) if seg.stop - seg.start >= 3 else math.nan
    step = abs(float(z[ic] - z[ic - 1])) if ic > 0 else 0.0
    dz = (thr - base) / k0 + step if k0 > 0 else math.nan
    # ---- cycles and phases
    phase = np.full(n, PHASES.index("idle"), np.int64)
    cyc_of = np.full(n, -1, np.int64)
    first = s0
    pre = slice(0, first + 1)
    dg = np.diff(gamma[pre], prepend=gamma[0])
    phase[pre][dg > 0] = PHASES.index("compress")
    phase[pre][dg < 0] = PHASES.index("release")
    depth[:first] = np.nan
    cycles = []
    for q in bottoms:
        b = ext[q][0]
        a = ext[q - 1][0] if q > 0 else 0
        e = ext[q + 1][0] if q + 1 < len(ext) else n - 1
        # a top is the last sample of its plateau: a plate move (release, re-compression)
        # while the indenter waits there belongs to no cycle
        moved = np.nonzero(np.abs(gamma[b:e + 1] - gamma[b]) > 0.005)[0]
        if moved.size:
            e = b + int(moved[0]) - 1
        if depth[b] <= 0:              # never reached the sample: a dry move
            continue
        ob = cycle_observables(depth[a:e + 1], F_ind[a:e + 1])
        k = len(cycles) + 1
        phase[a:b + 1] = PHASES.index("load")
        phase[b + 1:e + 1] = PHASES.index("unload")
        cyc_of[a:e + 1] = k
        cycles.append({"index": k, "first": a, "bottom": b, "last": e,
                       "gamma": float(np.median(gamma[a:e + 1])), **ob})
    if not cycles:
        raise InputError(f"column '{rec.headers['indenter']}'", "no cycle reaches below the "
                         "contact point")
    g_lo = float(gamma[cycles[0]["first"]:cycles[-1]["last"] + 1].min())
    g_hi = float(gamma[cycles[0]["first"]:cycles[-1]["last"] + 1].max())
    if g_hi - g_lo > 0.01:
        raise InputError(f"column '{rec.headers['plate']}'", f"the strain changes by "
                         f"{g_hi - g_lo:.3g} during the indentation cycles; one depth zero needs "
                         "one strain (split P1 records per compression)")
    Ic = [c["I_c"] for c in cycles]
    protocol = pr.protocol or ("P2" if len(Ic) > 1 and all(np.diff(Ic) > 0) else "indent")
    for c in cycles:
        c["protocol"] = protocol
    comp = {"gamma_c": None, "plateau_stress": None, "densification_gamma": None}
    load = np.nonzero(phase[:first + 1] == PHASES.index("compress"))[0]
    if load.size >= 6:
        sel = np.r_[max(load[0] - 1, 0), load]     # include the last point before loading
        comp = compression_observables(gamma[sel], F_pl[sel] / area)
    info = {"L0": L0, "plate_area": area, "plate_at_L0": float(p_L0),
            "turn_tolerance": tol, "smooth": pr.smooth,
            "contact": {"line": int(rec.lines[ic]), "sample": ic, "z0": z0, "baseline": base,
                        "baseline_sigma": sb, "threshold": thr, "baseline_samples": nb,
                        "k0": k0},
            "zero_uncertainty": dz}
    return Analysis(time=rec.time, gamma=gamma, plate_force=F_pl, sigma_plate=F_pl / area, z=z,
                    depth=depth, force=F_ind, phase=phase, cycle=cyc_of, cycles=cycles,
                    compression=comp, info=info)
