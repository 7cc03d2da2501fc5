"""Top surface of a rod network: height profile h(x) and an indenter's first-contact height.

Rods are capsules of radius r around their centreline segments; the top surface at x is the
highest capsule point above x. All lengths in m.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def _profile(x, seg, r, centres, out):
    nb = centres.shape[0]
    if nb == 0:
        return
    x0 = centres[0]
    dx = centres[1] - centres[0] if nb > 1 else 1.0
    for s in range(seg.shape[0]):
        a, b = seg[s, 0], seg[s, 1]
        ax, ay, bx, by = x[a, 0], x[a, 1], x[b, 0], x[b, 1]
        rr = r[s]
        lo = min(ax, bx) - rr
        hi = max(ax, bx) + rr
        k0 = max(0, int(math.ceil((lo - x0) / dx)))
        k1 = min(nb - 1, int(math.floor((hi - x0) / dx)))
        ex, ey = bx - ax, by - ay
        L2 = ex * ex + ey * ey
        for k in range(k0, k1 + 1):
            xc = centres[k]
            top = -1e300
            for px, py in ((ax, ay), (bx, by)):
                d = abs(xc - px)
                if d <= rr:
                    top = max(top, py + math.sqrt(rr * rr - d * d))
            if L2 > 0.0:
                # the flank of the capsule: offset of the centreline by r along its normal
                L = math.sqrt(L2)
                nx, ny = -ey / L, ex / L
                if ny < 0.0:
                    nx, ny = -nx, -ny
                qx0, qx1 = ax + rr * nx, bx + rr * nx
                if min(qx0, qx1) <= xc <= max(qx0, qx1) and abs(qx1 - qx0) > 0.0:
                    t = (xc - qx0) / (qx1 - qx0)
                    top = max(top, ay + rr * ny + t * ey)
            if top > out[k]:
                out[k] = top


def surface_profile(x: np.ndarray, seg: np.ndarray, r: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """Height (m) of the top surface above each x in ``centres`` (m, evenly spaced): the highest
    point of any rod capsule there; NaN where no rod is.

    Examples
    --------
    >>> x = np.array([[0.0, 1.0], [2.0, 1.0]]); seg = np.array([[0, 1]])
    >>> surface_profile(x, seg, np.array([0.1]), np.array([-1.0, 0.525, 2.05])).round(4).tolist()
    [nan, 1.1, 1.0866]
    """
    out = np.full(len(centres), -np.inf)
    _profile(np.ascontiguousarray(x, float), np.ascontiguousarray(seg, np.int64),
             np.ascontiguousarray(r, float), np.ascontiguousarray(centres, float), out)
    out[~np.isfinite(out)] = np.nan
    return out


@njit(cache=True)
def _touch(x, seg, r, xc, shape, size, samples):
    best = -1e300
    for s in range(seg.shape[0]):
        a, b = seg[s, 0], seg[s, 1]
        rr = r[s]
        for q in range(samples + 1):
            t = q / samples
            px = x[a, 0] + t * (x[b, 0] - x[a, 0])
            py = x[a, 1] + t * (x[b, 1] - x[a, 1])
            d = abs(px - xc)
            if shape == 0:   # cylinder of radius size: centre height when touching, minus R
                rho = size + rr
                if d < rho:
                    best = max(best, py + math.sqrt(rho * rho - d * d) - size)
            else:            # flat punch of half-width size
                if d <= size:
                    best = max(best, py + rr)
                elif d < size + rr:
                    e = d - size
                    best = max(best, py + math.sqrt(rr * rr - e * e))
        if shape == 1:
            # the highest centreline point under the face may be where the segment crosses
            # the punch's edge, between samples: evaluate those crossings exactly
            ax, ay, bx, by = x[a, 0], x[a, 1], x[b, 0], x[b, 1]
            for edge in (xc - size, xc + size):
                if (ax - edge) * (bx - edge) < 0.0:
                    t = (edge - ax) / (bx - ax)
                    best = max(best, ay + t * (by - ay) + rr)
    return best


def first_contact_height(x: np.ndarray, seg: np.ndarray, r: np.ndarray, xc: float, shape: str,
                         size: float, samples: int = 64) -> float:
    """Height (m) of an indenter's lowest point when it first touches the rods coming down
    vertically at ``xc``: ``shape`` 'round' (``size`` = diameter) or 'flat' (``size`` = width).
    Each segment is sampled at ``samples`` + 1 points, plus its exact crossings of a flat
    punch's edges (the remaining error is second order, ~ (h / samples)^2 / R).
    Returns -inf when the indenter misses every rod."""
    y = float(_touch(np.ascontiguousarray(x, float), np.ascontiguousarray(seg, np.int64),
                        np.ascontiguousarray(r, float), float(xc), 0 if shape == "round" else 1,
                        0.5 * float(size), int(samples)))
    return y if y > -1e299 else -math.inf


def footprint_half_width(shape: str, size: float, depth: float) -> float:
    """Half-width (m) of the indenter's footprint at ``depth`` I (m): the chord of a cylinder
    of diameter ``size`` cut at I (the full radius once I >= R), or half the punch width."""
    if shape == "flat":
        return 0.5 * size
    R = 0.5 * size
    d = min(max(depth, 0.0), R)
    return math.sqrt(max(R * R - (R - d) ** 2, 0.0))


def floor_gap(x: np.ndarray, node_r: np.ndarray, band: float) -> float:
    """The largest gap (m) between the floor (y = 0) and the sample's underside: over bands
    of width ``band`` (m) across the sample, the lowest rod surface in each, their maximum.
    Zero for a sample that rests on the floor along its whole width; choose ``band`` wider
    than a cell, so that every band of a sample on the floor holds one of its bottom nodes (a
    compressed sample lifts by arching, or floats between frictional plates).

    Examples
    --------
    >>> x = np.array([[0.0, 1e-4], [1e-3, 5e-4], [2e-3, 1e-4]])    # m: the middle one lifted
    >>> round(floor_gap(x, np.full(3, 1e-4), band=1e-3) * 1e3, 9)
    0.4
    """
    lo = x[:, 1] - node_r
    k = np.floor((x[:, 0] - x[:, 0].min()) / band).astype(int)
    under = np.full(k.max() + 1, np.inf)
    np.minimum.at(under, k, lo)
    return float(max(np.max(under[np.isfinite(under)]), 0.0))


def surface_sag(x: np.ndarray, h: np.ndarray) -> float:
    """How the top surface h(x) (m) bows between the plates: the mean height (m) of the
    outer thirds of its span (where h is finite) minus that of the middle third; > 0 for a
    depression in the middle (the paper's slight U, SI fig. 3a), < 0 for a dome. NaN with
    fewer than six points.

    Examples
    --------
    >>> x = np.linspace(0.0, 3e-3, 31)                      # m
    >>> round(surface_sag(x, 5e-3 + 100.0 * (x - 1.5e-3) ** 2) * 1e3, 2)   # a U: mm
    0.11
    >>> surface_sag(x, 5e-3 - 100.0 * (x - 1.5e-3) ** 2) < 0                # a dome
    True
    """
    ok = np.isfinite(h)
    if ok.sum() < 6:
        return math.nan
    xs, hs = np.asarray(x, float)[ok], np.asarray(h, float)[ok]
    third = (xs.max() - xs.min()) / 3.0
    mid = (xs >= xs.min() + third) & (xs <= xs.max() - third)
    return float(np.mean(hs[~mid]) - np.mean(hs[mid]))
