"""Closest-point geometry of capsules (segments with a radius), as numba kernels."""
from __future__ import annotations

import math

from numba import njit


@njit(cache=True, inline="always")
def clamp01(u):
    return 0.0 if u < 0.0 else (1.0 if u > 1.0 else u)


@njit(cache=True, inline="always")
def seg_seg_params(p1x, p1y, q1x, q1y, p2x, p2y, q2x, q2y):
    """Parameters (s, t) in [0, 1]^2 of the closest points of segments p1-q1 and p2-q2."""
    d1x, d1y = q1x - p1x, q1y - p1y
    d2x, d2y = q2x - p2x, q2y - p2y
    rx, ry = p1x - p2x, p1y - p2y
    a = d1x * d1x + d1y * d1y
    e = d2x * d2x + d2y * d2y
    f = d2x * rx + d2y * ry
    c = d1x * rx + d1y * ry
    b = d1x * d2x + d1y * d2y
    den = a * e - b * b
    s = clamp01((b * f - c * e) / den) if den > 1e-12 * a * e else 0.0
    t = (b * s + f) / e
    if t < 0.0:
        t = 0.0
        s = clamp01(-c / a)
    elif t > 1.0:
        t = 1.0
        s = clamp01((b - c) / a)
    return s, t


@njit(cache=True, inline="always")
def point_seg_param(px, py, ax, ay, bx, by):
    """Parameter in [0, 1] of the point of segment a-b closest to p."""
    dx, dy = bx - ax, by - ay
    return clamp01(((px - ax) * dx + (py - ay) * dy) / (dx * dx + dy * dy))


@njit(cache=True)
def pair_params(x, a, b, c, d, ptype):
    """Closest-point parameters (s, t) of segments a-b and c-d of a contact pair.

    ``ptype`` 0 is an ordinary pair. Types 1-4 are segments of different rods sharing a junction
    node (type - 1 = 2 * (shared end of a-b) + shared end of c-d): their distance is the one of
    each far end from the other segment, so that the pair repels before it can fold through.
    """
    if ptype == 0:
        return seg_seg_params(x[a, 0], x[a, 1], x[b, 0], x[b, 1],
                              x[c, 0], x[c, 1], x[d, 0], x[d, 1])
    k = ptype - 1
    si = k // 2          # shared end of i (0 -> a, 1 -> b)
    sj = k % 2
    fi = b if si == 0 else a   # far node of i
    fj = d if sj == 0 else c   # far node of j
    s_far = 1.0 - si
    t_far = 1.0 - sj
    t1 = point_seg_param(x[fi, 0], x[fi, 1], x[c, 0], x[c, 1], x[d, 0], x[d, 1])
    s2 = point_seg_param(x[fj, 0], x[fj, 1], x[a, 0], x[a, 1], x[b, 0], x[b, 1])
    qx = x[c, 0] + t1 * (x[d, 0] - x[c, 0]) - x[fi, 0]
    qy = x[c, 1] + t1 * (x[d, 1] - x[c, 1]) - x[fi, 1]
    px = x[a, 0] + s2 * (x[b, 0] - x[a, 0]) - x[fj, 0]
    py = x[a, 1] + s2 * (x[b, 1] - x[a, 1]) - x[fj, 1]
    if qx * qx + qy * qy <= px * px + py * py:
        return s_far, t1
    return s2, t_far


@njit(cache=True, inline="always")
def segments_cross(x, a, b, c, d):
    """True if the open centrelines a-b and c-d properly intersect."""
    def orient(px, py, qx, qy, rx, ry):
        return (qx - px) * (ry - py) - (qy - py) * (rx - px)
    o1 = orient(x[a, 0], x[a, 1], x[b, 0], x[b, 1], x[c, 0], x[c, 1])
    o2 = orient(x[a, 0], x[a, 1], x[b, 0], x[b, 1], x[d, 0], x[d, 1])
    o3 = orient(x[c, 0], x[c, 1], x[d, 0], x[d, 1], x[a, 0], x[a, 1])
    o4 = orient(x[c, 0], x[c, 1], x[d, 0], x[d, 1], x[b, 0], x[b, 1])
    return (o1 * o2 < 0.0) and (o3 * o4 < 0.0)


@njit(cache=True, inline="always")
def point_rect(px, py, x0, y0, x1, y1):
    """Closest point of the rectangle [x0, x1] x [y0, y1] to p."""
    qx = x0 if px < x0 else (x1 if px > x1 else px)
    qy = y0 if py < y0 else (y1 if py > y1 else py)
    return qx, qy


@njit(cache=True)
def seg_rect(ax, ay, bx, by, x0, y0, x1, y1):
    """Closest points between segment a-b and a rectangle: (s, qx, qy, distance)."""
    best = 1e300
    bs, bqx, bqy = 0.0, 0.0, 0.0
    for k in range(2):
        s = float(k)
        px, py = ax + s * (bx - ax), ay + s * (by - ay)
        qx, qy = point_rect(px, py, x0, y0, x1, y1)
        dd = (px - qx) ** 2 + (py - qy) ** 2
        if dd < best:
            best, bs, bqx, bqy = dd, s, qx, qy
    for k in range(4):
        cx = x0 if (k == 0 or k == 3) else x1
        cy = y0 if k < 2 else y1
        s = point_seg_param(cx, cy, ax, ay, bx, by)
        px, py = ax + s * (bx - ax), ay + s * (by - ay)
        dd = (px - cx) ** 2 + (py - cy) ** 2
        if dd < best:
            best, bs, bqx, bqy = dd, s, cx, cy
    return bs, bqx, bqy, math.sqrt(best)
