"""Closest-point geometry of capsules (segments with a radius), as numba kernels."""
from __future__ import annotations

import math

from spongemem.engine.jit import kernel


@kernel(inline="always")
def clamp01(u):
    return 0.0 if u < 0.0 else (1.0 if u > 1.0 else u)


@kernel(inline="always")
def point_seg_param(px, py, ax, ay, bx, by):
    """Parameter in [0, 1] of the point of segment a-b closest to p."""
    dx, dy = bx - ax, by - ay
    return clamp01(((px - ax) * dx + (py - ay) * dy) / (dx * dx + dy * dy))


@kernel(inline="always")
def point_seg_within(px, py, ax, ay, bx, by, cap):
    """True if p lies within ``cap`` (m) of segment a-b, or on that distance (no division:
    the cheap rejection test of far candidates)."""
    dx, dy = bx - ax, by - ay
    qx, qy = px - ax, py - ay
    u = qx * dx + qy * dy
    if u <= 0.0:
        return qx * qx + qy * qy <= cap * cap
    L2 = dx * dx + dy * dy
    if u >= L2:
        return (px - bx) ** 2 + (py - by) ** 2 <= cap * cap
    cr = qx * dy - qy * dx
    return cr * cr <= cap * cap * L2


@kernel(inline="always")
def point_seg_offset(px, py, ax, ay, bx, by):
    """(t, dx, dy): the parameter in [0, 1] of the point of segment a-b closest to p, and the
    offset (m) of p from that point."""
    t = point_seg_param(px, py, ax, ay, bx, by)
    return t, px - ax - t * (bx - ax), py - ay - t * (by - ay)


@kernel(inline="always")
def segments_cross(x, a, b, c, d):
    """True if the open centrelines a-b and c-d properly intersect."""
    def orient(px, py, qx, qy, rx, ry):
        return (qx - px) * (ry - py) - (qy - py) * (rx - px)
    o1 = orient(x[a, 0], x[a, 1], x[b, 0], x[b, 1], x[c, 0], x[c, 1])
    o2 = orient(x[a, 0], x[a, 1], x[b, 0], x[b, 1], x[d, 0], x[d, 1])
    o3 = orient(x[c, 0], x[c, 1], x[d, 0], x[d, 1], x[a, 0], x[a, 1])
    o4 = orient(x[c, 0], x[c, 1], x[d, 0], x[d, 1], x[b, 0], x[b, 1])
    return (o1 * o2 < 0.0) and (o3 * o4 < 0.0)


@kernel(inline="always")
def point_rect(px, py, x0, y0, x1, y1):
    """Closest point of the rectangle [x0, x1] x [y0, y1] to p."""
    qx = x0 if px < x0 else (x1 if px > x1 else px)
    qy = y0 if py < y0 else (y1 if py > y1 else py)
    return qx, qy


# width (fraction of a segment) of the ends where end_flat bends t to zero slope
END_WINDOW = 0.1


@kernel(inline="always")
def end_flat(t):
    """S(t) and dS/dt on [0, 1]: S(0) = 0, S(1) = 1, zero slope at both ends, quadratic within
    END_WINDOW of them and straight between (slope 1 / (1 - END_WINDOW)), C1; |S - t| <= 0.05."""
    e = END_WINDOW
    k = 1.0 / (1.0 - e)
    if t < e:
        return 0.5 * k * t * t / e, k * t / e
    if t > 1.0 - e:
        u = 1.0 - t
        return 1.0 - 0.5 * k * u * u / e, k * u / e
    return 0.5 * k * e + k * (t - e), k
