"""Normal cones of rod nodes, and the weight of a touch of two nodes.

The normal cone of a node is where a point's closest point on the node's segments is the node
itself: beyond a free end, or on the convex side of a bend between the normals of its two
segments (a junction has none here). Where two nodes of different rods touch and each lies in
the other's cone, both count the touch (see
:func:`~spongemem.engine.contact.node_rod_contacts`); :func:`pair_weight` shares it out so
that it counts once, continuously in the positions. Lengths in m, energies in J.
"""
from __future__ import annotations

import math

from spongemem.engine.jit import kernel


@kernel(inline="always")
def _ramp(u):
    """C1 smooth step, 0 for u <= 0 and 1 for u >= 1, and its derivative."""
    if u <= 0.0:
        return 0.0, 0.0
    if u >= 1.0:
        return 1.0, 0.0
    return u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u)


@kernel(inline="always")
def _beyond(x, p, q, k, h):
    """How deep node p lies beyond node q seen from q's rod neighbour k: the ramp of
    s / h with s = -(p - q).(k - q) / |k - q| (m), and the gradients of the ramp in p and k
    (that in q is minus their sum)."""
    ex, ey = x[k, 0] - x[q, 0], x[k, 1] - x[q, 1]
    L = math.sqrt(ex * ex + ey * ey)
    ex /= L
    ey /= L
    ux, uy = x[p, 0] - x[q, 0], x[p, 1] - x[q, 1]
    s = -(ux * ex + uy * ey)
    S, dS = _ramp(s / h)
    g = dS / h
    # ds/dp = -e; ds/dk = -(u - (u.e) e) / L
    return S, -g * ex, -g * ey, -g * (ux + s * ex) / L, -g * (uy + s * ey) / L


@kernel(inline="always")
def _cone_depth(x, p, q, k1, k2, h):
    """Depth in [0, 1] of node p in the normal cone of node q, whose rod neighbours are k1 and
    k2 (-1 for a free end): the product of the ramps of p's distance beyond q seen from each
    (0 where p's closest point on one of q's segments is interior), with its gradients in p,
    k1 and k2 (that in q is minus their sum)."""
    S1, p1x, p1y, k1x, k1y = _beyond(x, p, q, k1, h)
    if k2 < 0:
        return S1, p1x, p1y, k1x, k1y, 0.0, 0.0
    S2, p2x, p2y, k2x, k2y = _beyond(x, p, q, k2, h)
    return (S1 * S2, S2 * p1x + S1 * p2x, S2 * p1y + S1 * p2y, S2 * k1x, S2 * k1y,
            S1 * k2x, S1 * k2y)


@kernel(inline="always")
def _add_cone_force(fb, p, q, k1, k2, coef, gpx, gpy, g1x, g1y, g2x, g2y):
    """Add coef times the gradient of a cone depth (see :func:`_cone_depth`) to fb."""
    fb[p, 0] += coef * gpx
    fb[p, 1] += coef * gpy
    fb[k1, 0] += coef * g1x
    fb[k1, 1] += coef * g1y
    fb[q, 0] -= coef * (gpx + g1x + g2x)
    fb[q, 1] -= coef * (gpy + g1y + g2y)
    if k2 >= 0:
        fb[k2, 0] += coef * g2x
        fb[k2, 1] += coef * g2y


@kernel(inline="always")
def pair_weight(x, n, m, k1, k2, nk1, nk2, h, U, fb):
    """Weight of node n's touch of node m (n's closest point on m's rod is m itself), where m
    has rod neighbours k1, k2 and n has nk1, nk2 (nk1 = -1: n is a junction, no cone).

    Both nodes count their own touches, so where each lies in the other's normal cone the
    one touch of two nodes would be counted twice. With a the depth of n in m's cone and b
    that of m in n's cone, n's touch weighs w = 1 - a (1 - b/2): 1/2 each where both are
    deep, 0 for the touch of the node that lies deep in the other's cone while the other's
    closest point on its rod is interior (that contact is the one to keep), and 1 at the edge
    of m's cone, where n's touch becomes an interior contact of m's segments. The energy
    w U stays continuous; the force of the weight's gradient, -U grad w (U the touch's
    unweighted elastic energy, J), is added to fb here. Called for touching nodes only."""
    a, apx, apy, a1x, a1y, a2x, a2y = _cone_depth(x, n, m, k1, k2, h)
    if a == 0.0:
        return 1.0
    b = 0.0
    if nk1 >= 0:
        b, bpx, bpy, b1x, b1y, b2x, b2y = _cone_depth(x, m, n, nk1, nk2, h)
        if b > 0.0 and U > 0.0:
            _add_cone_force(fb, m, n, nk1, nk2, -0.5 * a * U, bpx, bpy, b1x, b1y, b2x, b2y)
    if U > 0.0:
        _add_cone_force(fb, n, m, k1, k2, (1.0 - 0.5 * b) * U, apx, apy, a1x, a1y, a2x, a2y)
    return 1.0 - a * (1.0 - 0.5 * b)
