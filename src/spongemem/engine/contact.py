"""Contact kernels: the contact law, rod-rod (node against rod) contact and contact with rigid
bodies (planes, indenters). All arrays in SI units; forces are added into a buffer ``fb``.
"""
from __future__ import annotations

import math

import numpy as np

from spongemem.engine.cone import pair_weight
from spongemem.engine.geometry import (end_flat, point_rect, point_seg_offset, point_seg_param,
                                       point_seg_within)
from spongemem.engine.jit import kernel
from spongemem.engine.neighbors import NB_D2, NB_DC, NB_GAP, NB_GN, NB_GT, NB_KN

# layout of the per-chunk statistics row
E_STRETCH, E_BEND, E_CN, E_CT, E_GRAV, D_FRIC, D_VISC, MAX_OVL, N_CONT, N_STICK, N_SLIDE, \
    GUARD_I, GUARD_J, MIN_DRATIO, BODY0 = range(15)

# contact parameter vector
CP_KN, CP_KT, CP_ZETA, CP_MUS, CP_MUK, CP_GUARD, CP_REST = range(7)
# width of the ramp of a node's depth in another node's normal cone, in sums of the radii
CONE_RAMP = 0.25

_ONE = np.uint64(1)
# reach factor of the indenter's cheap rejection tests (1 + 1e-9: exact, see _indenters)
_REACH = 1.0 + 1e-9


@kernel(inline="always")
def _smin(a, b, w):
    """C1 minimum of a and b, blended over |a - b| < w: (value, d/da, d/db)."""
    h = w - abs(a - b)
    if h <= 0.0:
        return (a, 1.0, 0.0) if a < b else (b, 0.0, 1.0)
    s = h / (2.0 * w)
    if a < b:
        return a - h * h / (4.0 * w), 1.0 - s, s
    return b - h * h / (4.0 * w), s, 1.0 - s


@kernel(inline="always")
def rest_distance(x0, n, c, d, t, cap, rest):
    """Contact distance (m) of node n against the point at parameter t of segment c-d, and its
    derivative in t: the smaller of ``cap`` (the sum of the radii) and ``rest`` times the two
    material points' pristine distance d0, in a C1 blend over 10 % of ``cap``.

    Rods that overlap in the pristine network (d0 < cap, the fused material of a junction,
    whose stiffness is the junction's bending spring) thus repel only once folded to
    ``rest`` of their pristine distance, a backstop against passing through each other, and
    the network starts stress-free. A function of the two material points only: continuous
    along a rod and the same seen from either rod, so the contact energy has no jumps where a
    contact moves between segments or is handed between nodes.

    The material point of parameter t is taken at S(t) (:func:`end_flat`), which equals t up
    to 5 % of the segment and has zero slope at both ends: a contact whose closest point
    reaches a segment's end then meets the end node's contact with zero slope of the contact
    distance, so the energy is C1 where the contact passes between a segment and its node
    (with t itself a node in the crook beside a junction felt a force jump of 2.9 mN, 40 %
    of its contact force, where its closest point reached the corner, and frictionless
    relaxations chattered there, session 14)."""
    s, ds = end_flat(t)
    bx, by = x0[d, 0] - x0[c, 0], x0[d, 1] - x0[c, 1]
    ax, ay = x0[n, 0] - x0[c, 0] - s * bx, x0[n, 1] - x0[c, 1] - s * by
    d0 = math.sqrt(ax * ax + ay * ay)
    w = 0.1 * cap
    if rest * d0 >= cap + w:
        return cap, 0.0
    if d0 == 0.0:
        return 0.0, 0.0
    dc, _, sb = _smin(cap, rest * d0, w)
    return dc, -sb * rest * (ax * bx + ay * by) / d0 * ds


@kernel(inline="always")
def contact_law(delta, vn, vt, dut, kn, kt, gn, gt, mus, muk, xi, st, dt):
    """Penalty normal force with damping and a Cundall-Strack tangential spring capped at mu Fn.

    ``vn``, ``vt`` are the relative normal / tangential velocities (m/s), ``dut`` the relative
    tangential displacement since the last evaluation (m).
    Returns (Fn, Ft, xi, state, e_normal, e_tangential, d_friction, d_viscous). ``state`` is 1
    when sticking and 2 when sliding; below the cap the tangential force is exactly -kt xi once
    the contact is at rest (true stick, no creep).
    """
    fn = kn * delta - gn * vn
    if fn < 0.0:
        fn = 0.0
    # energy taken out by the normal dashpot: the part of fn that is not the spring's
    dvisc = (kn * delta - fn) * vn * dt
    xi = xi + dut
    cap = (muk if st == 2 else mus) * fn
    fel = kt * xi
    dfric = 0.0
    if abs(fel) > cap:
        xnew = cap / kt if xi > 0.0 else -cap / kt
        dfric = cap * abs(xi - xnew)
        xi = xnew
        ft = -kt * xi
        st = 2
    else:
        ft = -fel - gt * vt
        if ft > cap:
            ft = cap
        elif ft < -cap:
            ft = -cap
        dvisc -= (ft + fel) * vt * dt
        st = 1
    return fn, ft, xi, st, 0.5 * kn * delta * delta, 0.5 * kt * xi * xi, dfric, dvisc


@kernel(inline="always")
def _add_at(fb, a, b, s, fx, fy):
    fb[a, 0] += (1.0 - s) * fx
    fb[a, 1] += (1.0 - s) * fy
    fb[b, 0] += s * fx
    fb[b, 1] += s * fy


@kernel(inline="always")
def _node_seg(x, xp, v, n, c, d, t, e, i_n, j_s, kn, kt, gn, gt, mus, muk, dc, dcdt, gfrac,
              hist_xi, hist_st, fb, st, dt, rmin):
    """One node-segment contact (node n of segment i_n against segment c-d = j_s, closest at
    parameter t), list entry e with stiffnesses kn, kt (N/m), dashpots gn, gt (N s/m) and
    contact distance dc (m) that changes along the segment as dcdt (m per unit t)."""
    qx, qy = x[c, 0] + t * (x[d, 0] - x[c, 0]), x[c, 1] + t * (x[d, 1] - x[c, 1])
    nx, ny = x[n, 0] - qx, x[n, 1] - qy
    dist = math.sqrt(nx * nx + ny * ny)
    if dist >= dc:
        if hist_st[e] != 0:
            hist_xi[e] = 0.0
            hist_st[e] = 0
        return
    if dist < gfrac * dc and st[GUARD_I] < 0.0:
        st[GUARD_I] = i_n
        st[GUARD_J] = j_s
    ratio = dist / dc
    if ratio < st[MIN_DRATIO]:
        st[MIN_DRATIO] = ratio
    nx /= dist
    ny /= dist
    tx, ty = -ny, nx
    vrx = v[n, 0] - (1 - t) * v[c, 0] - t * v[d, 0]
    vry = v[n, 1] - (1 - t) * v[c, 1] - t * v[d, 1]
    dux = x[n, 0] - xp[n, 0] - (1 - t) * (x[c, 0] - xp[c, 0]) - t * (x[d, 0] - xp[d, 0])
    duy = x[n, 1] - xp[n, 1] - (1 - t) * (x[c, 1] - xp[c, 1]) - t * (x[d, 1] - xp[d, 1])
    delta = dc - dist
    fn, ft, xi, s2, en, et, dfr, dvi = contact_law(
        delta, vrx * nx + vry * ny, vrx * tx + vry * ty, dux * tx + duy * ty, kn, kt, gn, gt,
        mus, muk, hist_xi[e], hist_st[e], dt)
    hist_xi[e] = xi
    hist_st[e] = s2
    fx = fn * nx + ft * tx
    fy = fn * ny + ft * ty
    fb[n, 0] += fx
    fb[n, 1] += fy
    _add_at(fb, c, d, t, -fx, -fy)
    if dcdt != 0.0 and 0.0 < t < 1.0:
        # the distance follows the contact point: -fn dc'(t) grad t (sums to zero, no torque)
        ex, ey = x[d, 0] - x[c, 0], x[d, 1] - x[c, 1]
        wx, wy = x[n, 0] - x[c, 0], x[n, 1] - x[c, 1]
        g = -fn * dcdt / (ex * ex + ey * ey)
        fb[n, 0] += g * ex
        fb[n, 1] += g * ey
        gdx, gdy = g * (wx - 2.0 * t * ex), g * (wy - 2.0 * t * ey)
        fb[d, 0] += gdx
        fb[d, 1] += gdy
        fb[c, 0] -= g * ex + gdx
        fb[c, 1] -= g * ey + gdy
    st[E_CN] += en
    st[E_CT] += et
    st[D_FRIC] += dfr
    st[D_VISC] += dvi
    st[N_CONT] += 1.0
    if s2 == 2:
        st[N_SLIDE] += 1.0
    else:
        st[N_STICK] += 1.0
    ovl = delta / rmin
    if ovl > st[MAX_OVL]:
        st[MAX_OVL] = ovl


@kernel(inline="always")
def _node_delta(x, x0, n, c, cap, rest):
    """Overlap (m) of node n with node c at contact distance ``cap`` (the sum of the radii),
    cut by the rest rule where ``rest`` > 0 (0 where no entry of the pair can be cut); 0
    where they do not touch."""
    dx, dy = x[n, 0] - x[c, 0], x[n, 1] - x[c, 1]
    dd = dx * dx + dy * dy
    if dd >= cap * cap:
        return 0.0
    dist = math.sqrt(dd)
    dc = rest_distance(x0, n, c, c, 0.0, cap, rest)[0] if rest > 0.0 else cap
    return max(dc - dist, 0.0)


@kernel(inline="always")
def _node_overlap_out(x, n, d, delta, kn, frac, fb, st):
    """Take ``frac`` of the elastic energy of node n's overlap ``delta`` (m, from
    :func:`_node_delta`) with node d out, with its force (inclusion-exclusion of capsules
    that share the node d). Elastic normal part only: the contacts that are counted carry
    the friction and damping.

    Used where n has an interior closest point on both segments at a joint (the crook of a
    bend, ``frac`` = 1), and at a junction where p of the rods meeting at d are in n's row
    (``frac`` = 1 - 1/p from each): the energy then stays continuous, and C1, where n's
    closest point on one of the segments moves onto d, and a node above a junction touches
    it once, not once per rod. (Called, not inlined, it made the whole contact loop
    1.2-1.6x slower; inlined it costs seconds of compile time.)"""
    dx, dy = x[n, 0] - x[d, 0], x[n, 1] - x[d, 1]
    dist = math.sqrt(dx * dx + dy * dy)
    if delta <= 0.0 or dist == 0.0:
        return
    fx, fy = frac * kn * delta * dx / dist, frac * kn * delta * dy / dist
    fb[n, 0] -= fx
    fb[n, 1] -= fy
    fb[d, 0] += fx
    fb[d, 1] += fy
    st[E_CN] -= 0.5 * frac * kn * delta * delta


@kernel(inline="always")
def _rod_end(seg_next, j, end):
    """True if segment j ends its rod at its node ``end`` (0: start, 1: end)."""
    if end == 1:
        return seg_next[j] < 0
    return j == 0 or seg_next[j - 1] != j


@kernel(inline="always")
def _star_in_row(seg, nb_j, lo, hi, c):
    """How many segments of the row nb_j[lo:hi] meet at node c."""
    p = 0
    for u in range(lo, hi):
        if seg[nb_j[u], 0] == c or seg[nb_j[u], 1] == c:
            p += 1
    return p


@kernel(inline="always")
def _piece_near(x, xn, yn, seg, nb_j, nb_p, hist_st, lo, hi):
    """False if node n at (xn, yn) touches none of the records lo..hi and none holds
    tangential history: then they add nothing (no record is active, no joint or node of them
    is within reach). Most candidates are beyond reach; this test has no division."""
    for q in range(np.uint64(lo), np.uint64(hi)):    # (unsigned: no wraparound tests)
        j = np.uint64(nb_j[q])
        c, d = np.uint64(seg[j, 0]), np.uint64(seg[j, 1])
        if hist_st[q] != 0 or point_seg_within(xn, yn, x[c, 0], x[c, 1], x[d, 0], x[d, 1],
                                               abs(nb_p[q, NB_DC])):
            return True
    return False


@kernel()
def node_rod_contacts(x, xp, v, seg, seg_r, seg_rod, seg_next, deg, owner, nb_ptr, nb_j, nb_p,
                      nb_row, dmax, x0, hist_xi, hist_st, cp, fb, lo, hi, st, dt):
    """Rod-rod contacts of nodes lo..hi.

    In 2D two capsule chains that do not cross are closest at a node of one of them, so contact
    is node-against-rod: each node n meets each nearby piece of another rod (a run of
    consecutive segments in n's sorted Verlet row) at every segment whose closest point to n is
    interior, and at every convex corner of the piece once (its end caps included): a node
    sliding round a corner keeps its contact, and a node in the crook of a bend touches both
    sides (taking only the closest segment of the piece flips the normal between the two there,
    and FIRE chatters). Where n has interior closest points on both segments at a joint the
    joint's overlap is taken out once, so that the energy stays continuous there.

    n's contact energy with the rods near it is that of the union of their capsules: the sum
    over the segments less, at every node shared by k of them, k - 1 times the node's own
    overlap. Inside a rod that is the corner rule above; at a junction met by p rods in n's
    row, each rod whose closest point to n is the junction node shares that touch (weight 1/p,
    friction included) and each other one gives back 1 - 1/p of the node's overlap (a tip on
    a junction of three rods felt 4 x the force of one contact).

    Every node counts its own touches (the symmetric two-pass rule), and each node's contact
    energy is continuous in the positions, so the sum is. A touch of two nodes, where each
    lies in the other's normal cone, would so count twice: it is weighted by how deep each
    lies in the other's cone (:func:`~spongemem.engine.cone.pair_weight`), with the force of the weight's gradient.
    (A rule that handed a node-node touch to one of the two nodes jumped by the other's
    overlap energy where a node's closest point left a segment for the other node while that
    node still touched the first rod between nodes: the joint tests of
    ``tests/test_energy.py``, and FIRE chatter in frictionless packings beside junctions.)
    The tangential spring moves with the contact round a corner. Contact distances follow
    the material points (:func:`rest_distance`).
    """
    ktr, mus, muk, gfrac, rest = cp[CP_KT], cp[CP_MUS], cp[CP_MUK], cp[CP_GUARD], cp[CP_REST]
    for un in range(np.uint64(lo), np.uint64(hi)):     # (unsigned: no wraparound tests)
        e = nb_ptr[un]
        e1 = nb_ptr[un + _ONE]
        if e == e1:
            continue
        # Most rows: n and the ends of its candidates have each been at most their largest
        # displacements since the build away (n's own, dmax), so a row that cleared contact
        # by more than their sum then, with no tangential history, has not touched since
        # (and holds none now: the bound only grows), and adds nothing
        gm = nb_row[un, NB_GAP] - dmax
        if gm > 0.0 and gm * gm > nb_row[un, NB_D2]:
            continue
        n = np.int64(un)
        xn, yn = x[n, 0], x[n, 1]
        if not _piece_near(x, xn, yn, seg, nb_j, nb_p, hist_st, e, e1):
            continue
        i = owner[n]
        # n's rod neighbours, which bound its normal cone (a junction has none)
        nk1, nk2 = -1, -1
        if deg[n] == 1.0:
            nk1 = seg[i, 0] if seg[i, 1] == n else seg[i, 1]
        elif deg[n] == 2.0:     # inside a rod (owner: the segment n starts, if any)
            if seg[i, 0] == n and i > 0 and seg_next[i - 1] == i:
                nk1, nk2 = seg[i - 1, 0], seg[i, 1]
            elif seg[i, 1] == n and seg_next[i] >= 0:
                nk1, nk2 = seg[i, 0], seg[seg_next[i], 1]
        while e < e1:
            r0 = seg_rod[nb_j[e]]
            f = e + 1
            while f < e1 and nb_j[f] == nb_j[f - 1] + 1 and seg_rod[nb_j[f]] == r0:
                f += 1
            if not _piece_near(x, xn, yn, seg, nb_j, nb_p, hist_st, e, f):
                e = f
                continue
            # one contact per segment whose closest point is interior, one per convex corner
            # (counted from the segment before it), a piece's end caps once: continuous in
            # the positions, and a node in the crook of a bend touches both sides
            t_next = point_seg_param(xn, yn, x[seg[nb_j[e], 0], 0], x[seg[nb_j[e], 0], 1],
                                     x[seg[nb_j[e], 1], 0], x[seg[nb_j[e], 1], 1])
            for q in range(e, f):
                j = nb_j[q]
                c, d = seg[j, 0], seg[j, 1]
                t = t_next
                if q + 1 < f:
                    c2, d2 = seg[nb_j[q + 1], 0], seg[nb_j[q + 1], 1]
                    t_next = point_seg_param(xn, yn, x[c2, 0], x[c2, 1], x[d2, 0], x[d2, 1])
                if q + 1 < f and t < 1.0 and t_next > 0.0:
                    dj = _node_delta(x, x0, n, d,
                                     min(abs(nb_p[q, NB_DC]), abs(nb_p[q + 1, NB_DC])),
                                     rest if nb_p[q, NB_DC] < 0.0 or nb_p[q + 1, NB_DC] < 0.0
                                     else 0.0)
                    _node_overlap_out(x, n, d, dj, nb_p[q, NB_KN], 1.0, fb, st)
                if t <= 0.0 and q > e:
                    active = False          # the corner at c belongs to the segment before
                elif t >= 1.0 and q + 1 < f:
                    active = t_next <= 0.0  # convex corner at d: counted here
                else:
                    active = True
                cap = abs(nb_p[q, NB_DC])
                dcq, dcdt, d2 = cap, 0.0, 0.0
                if active:
                    dx = xn - x[c, 0] - t * (x[d, 0] - x[c, 0])
                    dy = yn - x[c, 1] - t * (x[d, 1] - x[c, 1])
                    d2 = dx * dx + dy * dy
                    active = d2 < cap * cap
                    if active and nb_p[q, NB_DC] < 0.0:
                        dcq, dcdt = rest_distance(x0, n, c, d, t, cap, rest)
                        active = d2 < dcq * dcq
                if not active:
                    if hist_st[q] != 0 and not (q + 1 < f and hist_st[q + 1] == 0
                                                and t >= 1.0 and t_next > 0.0):
                        hist_xi[q] = 0.0
                        hist_st[q] = 0
                    elif hist_st[q] != 0:   # the contact rounds the corner onto segment q + 1
                        hist_xi[q + 1] = hist_xi[q]
                        hist_st[q + 1] = hist_st[q]
                        hist_xi[q] = 0.0
                        hist_st[q] = 0
                    continue
                if hist_st[q] == 0 and t >= 1.0 and q + 1 < f and hist_st[q + 1] != 0:
                    hist_xi[q] = hist_xi[q + 1]         # back round the corner from q + 1
                    hist_st[q] = hist_st[q + 1]
                    hist_xi[q + 1] = 0.0
                    hist_st[q + 1] = 0
                kn = nb_p[q, NB_KN]
                dd = dcq - math.sqrt(d2)            # the record's overlap (m)
                w = 1.0
                if t >= 1.0 and (q + 1 < f or deg[d] == 1.0):    # n touches the node d
                    w = pair_weight(x, n, d, c, seg[nb_j[q + 1], 1] if q + 1 < f else -1,
                                     nk1, nk2, CONE_RAMP * cap, 0.5 * kn * dd * dd, fb)
                elif t <= 0.0 and deg[c] == 1.0:                  # n touches the free end c
                    w = pair_weight(x, n, c, d, -1, nk1, nk2, CONE_RAMP * cap,
                                     0.5 * kn * dd * dd, fb)
                elif t <= 0.0 and q == e and _rod_end(seg_next, j, 0):   # the junction c
                    w = 1.0 / _star_in_row(seg, nb_j, nb_ptr[n], e1, c)
                elif t >= 1.0 and _rod_end(seg_next, j, 1):               # the junction d
                    w = 1.0 / _star_in_row(seg, nb_j, nb_ptr[n], e1, d)
                if w <= 0.0:        # the touch is the other node's
                    if hist_st[q] != 0:
                        hist_xi[q] = 0.0
                        hist_st[q] = 0
                    continue
                # A junction c at an end of the piece, met by p rods in n's row: its node counts
                # once, not once per rod (the union of the capsules: the sum over the segments
                # less p - 1 times the node). Each rod whose touch is c itself weighs 1/p
                # (above); each whose closest point is elsewhere gives back 1 - 1/p of c's
                # overlap energy U_c (elastic), and its friction and tangential spring weigh
                # the same share less, wf = 1 - (1 - 1/p) U_c / U: 1/p where its closest point
                # reaches c, as for the rods touching at c, so friction stays continuous. (Only
                # the touching segments can give back: where n touches c it touches them.)
                wf = 1.0
                for end in range(2):
                    if (q != e or t <= 0.0) if end == 0 else (q + 1 != f or t >= 1.0):
                        continue
                    cj = seg[j, end]
                    if deg[cj] < 2.0 or not _rod_end(seg_next, j, end):
                        continue
                    rq = rest if nb_p[q, NB_DC] < 0.0 else 0.0
                    dj = _node_delta(x, x0, n, cj, cap, rq)
                    if dj > 0.0:
                        frac = 1.0 - 1.0 / _star_in_row(seg, nb_j, nb_ptr[n], e1, cj)
                        wf -= frac * dj * dj / (dd * dd)
                        _node_overlap_out(x, n, cj, dj, kn, frac, fb, st)
                wf = max(wf, 0.0)
                _node_seg(x, xp, v, n, c, d, t, q, i, j, w * kn, wf * w * ktr * kn,
                          w * nb_p[q, NB_GN], wf * w * nb_p[q, NB_GT], wf * mus, wf * muk, dcq,
                          dcdt, gfrac, hist_xi, hist_st, fb, st, dt, min(seg_r[i], seg_r[j]))
            e = f


@kernel(inline="always")
def _body_contact(x, xp, v, n, c, t, nx, ny, dist, delta, body, bvx, bvy, bdx, bdy, kn, kt, gn,
                  gt, mus, muk, hist, hst, hi_, hj_, fb, st, rr, dt):
    """Contact of the rod point (1 - t) x[n] + t x[c] with a rigid body; n = c for a node.
    (nx, ny) is the unit normal from the body to the rod, (bvx, bvy) the body velocity and
    (bdx, bdy) its displacement since the last evaluation."""
    nx /= dist
    ny /= dist
    tx, ty = -ny, nx
    vrx = (1 - t) * v[n, 0] + t * v[c, 0] - bvx
    vry = (1 - t) * v[n, 1] + t * v[c, 1] - bvy
    dux = (1 - t) * (x[n, 0] - xp[n, 0]) + t * (x[c, 0] - xp[c, 0]) - bdx
    duy = (1 - t) * (x[n, 1] - xp[n, 1]) + t * (x[c, 1] - xp[c, 1]) - bdy
    fn, ft, xi, s2, en, et, dfr, dvi = contact_law(
        delta, vrx * nx + vry * ny, vrx * tx + vry * ty, dux * tx + duy * ty, kn, kt, gn, gt,
        mus, muk, hist[hi_, hj_], hst[hi_, hj_], dt)
    hist[hi_, hj_] = xi
    hst[hi_, hj_] = s2
    fx, fy = fn * nx + ft * tx, fn * ny + ft * ty
    _add_at(fb, n, c, t, fx, fy)
    st[body] -= fx
    st[body + 1] -= fy
    st[E_CN] += en
    st[E_CT] += et
    st[D_FRIC] += dfr
    st[D_VISC] += dvi
    ovl = delta / rr
    if ovl > st[MAX_OVL]:
        st[MAX_OVL] = ovl


@kernel()
def _planes(x, xp, v, node_r, node_E, m, pl, pl_mu, hist, hst, cp, fb, lo, hi, st, dt):
    """Node-plane contacts: a capsule chain touches a half-plane first at its nodes.

    pl[p] = (px, py, nx, ny, dux, duy, vx, vy): a point on the plane, its unit normal into the
    sample, its displacement since the last evaluation and its velocity."""
    kfac, ktr, zeta = cp[CP_KN], cp[CP_KT], cp[CP_ZETA]
    for p in range(pl.shape[0]):     # plane outside: its constants stay in registers
        px, py, nx, ny = pl[p, 0], pl[p, 1], pl[p, 2], pl[p, 3]
        for n in range(np.uint64(lo), np.uint64(hi)):   # (unsigned: no wraparound tests)
            delta = node_r[n] - (x[n, 0] - px) * nx - (x[n, 1] - py) * ny
            if delta <= 0.0:
                if hst[n, p] != 0:      # the history is 0 wherever the state is
                    hist[n, p] = 0.0
                    hst[n, p] = 0
                continue
            kn = 2.0 * kfac * node_E[n]   # rigid wall: only the rod deforms
            kt = ktr * kn
            gn = 2.0 * zeta * math.sqrt(kn * m[n])
            gt = 2.0 * zeta * math.sqrt(kt * m[n])
            _body_contact(x, xp, v, n, n, 0.0, nx, ny, 1.0, delta, BODY0 + 2 * p, pl[p, 6],
                          pl[p, 7], pl[p, 4], pl[p, 5], kn, kt, gn, gt, pl_mu[p, 0], pl_mu[p, 1],
                          hist, hst, n, p, fb, st, node_r[n], dt)


@kernel(inline="always")
def indenter_probe(ind, k, slot, r):
    """Where indenter k meets a segment of radius r (m): ``(px, py, reach)``, a point and the
    distance from it within which the segment's centreline touches. A cylinder (type 0) has
    one slot, its centre with its radius + r; a flat punch (type 1) two, its lower left and
    right corners with r. ``indenter_slots`` gives the count."""
    cx, cy, size = ind[k, 1], ind[k, 2], ind[k, 3]
    if ind[k, 0] == 0.0:
        return cx, cy, size + r
    return (cx - size if slot == 0 else cx + size), cy, r


@kernel(inline="always")
def indenter_slots(ind, k):
    return 1 if ind[k, 0] == 0.0 else 2


@kernel(inline="always")
def punch_offset(px, py, ind, k):
    """Offset (m) of the point p from the nearest point of flat punch k (0 inside it)."""
    cx, cy, size = ind[k, 1], ind[k, 2], ind[k, 3]
    qx, qy = point_rect(px, py, cx - size, cy, cx + size, cy + ind[k, 4])
    return px - qx, py - qy


@kernel()
def _indenters(x, xp, v, seg, seg_r, seg_E, seg_m, deg, node_r, node_E, m, ind, ind_mu,
               hist, hst, histn, hstn, cp, fb, slo, shi, nlo, nhi, st, body0, dt):
    """Rod-indenter contacts. ind[k] = (type, cx, cy, size, height, dux, duy, vx, vy), with
    (dux, duy) the body's displacement since the last evaluation. Type 0 is a cylinder of radius
    ``size`` centred at (cx, cy), met by each segment at its closest point. Type 1 is a flat
    punch of half-width ``size`` whose bottom face centre is (cx, cy), rising ``height``: its
    faces meet the nodes, its two lower corners the segment interiors (both continuous)."""
    kfac, ktr, zeta = cp[CP_KN], cp[CP_KT], cp[CP_ZETA]
    K = ind.shape[0]
    for k in range(K):
        cy = ind[k, 2]
        bdx, bdy, bvx, bvy = ind[k, 5], ind[k, 6], ind[k, 7], ind[k, 8]
        mus, muk = ind_mu[k, 0], ind_mu[k, 1]
        body = body0 + 2 * k
        for i in range(np.uint64(slo), np.uint64(shi)):   # (unsigned: no wraparound tests)
            a, b = np.uint64(seg[i, 0]), np.uint64(seg[i, 1])
            ax, ay, bx, by = x[a, 0], x[a, 1], x[b, 0], x[b, 1]
            for slot in range(indenter_slots(ind, k)):
                px, py, rad = indenter_probe(ind, k, slot, seg_r[i])
                # a probe beyond reach of the segment's bounding box does not touch it (the
                # margin is far above the rounding of the exact test below, so that the
                # forces do not change): no division or root for most segments
                reach = rad * _REACH
                if (px < min(ax, bx) - reach or px > max(ax, bx) + reach
                        or py < min(ay, by) - reach or py > max(ay, by) + reach):
                    hist[i, k, slot] = 0.0
                    hst[i, k, slot] = 0
                    continue
                t, dx, dy = point_seg_offset(px, py, ax, ay, bx, by)
                nx, ny = -dx, -dy          # from the probe to the segment
                qy = py + ny
                dist = math.sqrt(nx * nx + ny * ny)
                delta = rad - dist
                if ind[k, 0] == 0.0:   # split a contact at a shared node among its segments
                    w = 1.0 / deg[a] if t <= 0.0 else (1.0 / deg[b] if t >= 1.0 else 1.0)
                else:                  # corner on a segment interior; nodes meet the faces
                    w = 0.0 if (t <= 0.0 or t >= 1.0 or qy < cy) else 1.0
                if delta <= 0.0 or w == 0.0 or dist <= 0.0:
                    hist[i, k, slot] = 0.0
                    hst[i, k, slot] = 0
                    continue
                kn = 2.0 * w * kfac * seg_E[i]
                kt = ktr * kn
                gn = 2.0 * zeta * math.sqrt(kn * seg_m[i])
                gt = 2.0 * zeta * math.sqrt(kt * seg_m[i])
                _body_contact(x, xp, v, a, b, t, nx, ny, dist, delta, body, bvx, bvy, bdx, bdy,
                              kn, kt, gn, gt, mus, muk, hist[:, k, :], hst[:, k, :], i, slot, fb,
                              st, seg_r[i], dt)
        if ind[k, 0] != 1.0:
            continue
        for n in range(np.uint64(nlo), np.uint64(nhi)):
            nx, ny = punch_offset(x[n, 0], x[n, 1], ind, k)
            d2 = nx * nx + ny * ny
            if d2 > (node_r[n] * _REACH) ** 2:     # beyond reach (no root; see above)
                histn[n, k] = 0.0
                hstn[n, k] = 0
                continue
            dist = math.sqrt(d2)
            delta = node_r[n] - dist
            if delta <= 0.0 or dist <= 0.0:
                histn[n, k] = 0.0
                hstn[n, k] = 0
                continue
            kn = 2.0 * kfac * node_E[n]
            kt = ktr * kn
            gn = 2.0 * zeta * math.sqrt(kn * m[n])
            gt = 2.0 * zeta * math.sqrt(kt * m[n])
            _body_contact(x, xp, v, n, n, 0.0, nx, ny, dist, delta, body, bvx, bvy, bdx, bdy, kn,
                          kt, gn, gt, mus, muk, histn, hstn, n, k, fb, st, node_r[n], dt)
