"""From a vertex-edge graph (cell walls) to a :class:`Network` of subdivided rods."""
from __future__ import annotations

import math

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from spongemem.errors import require
from spongemem.material import Material
from spongemem.network.network import Network


def _clip(p, q, lo, hi):
    """Liang-Barsky clip of segment p-q to the box [lo, hi]; returns (t0, t1) or None."""
    t0, t1 = 0.0, 1.0
    d = q - p
    for ax in range(2):
        for sign, bound in ((-1.0, lo[ax]), (1.0, hi[ax])):
            den = sign * d[ax]
            num = sign * (bound - p[ax])  # want sign*(p + t d - bound) <= 0
            if abs(den) < 1e-300:
                if num < 0:
                    return None
                continue
            t = num / den
            if den > 0:
                t1 = min(t1, t)
            else:
                t0 = max(t0, t)
            if t0 > t1:
                return None
    return t0, t1


def clip_graph(points, edges, lo, hi, min_length):
    """Clip a graph to the box ``[lo, hi]``; edges leaving it end on the boundary.

    Pieces shorter than ``min_length`` are dropped, then only the largest connected piece is
    kept, so that nothing floats free of the sample.
    """
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    key = {}
    pts = []

    def vid(xy):
        k = (round(xy[0] / min_length * 1e6), round(xy[1] / min_length * 1e6))
        if k not in key:
            key[k] = len(pts)
            pts.append(np.array(xy, float))
        return key[k]

    out = []
    for a, b in edges:
        p, q = points[a], points[b]
        c = _clip(p, q, lo, hi)
        if c is None:
            continue
        t0, t1 = c
        p2, q2 = p + t0 * (q - p), p + t1 * (q - p)
        if np.linalg.norm(q2 - p2) < min_length:
            continue
        i, j = vid(p2), vid(q2)
        if i != j:
            out.append((min(i, j), max(i, j)))
    out = sorted(set(out))
    pts = np.array(pts)
    e = np.array(out, dtype=np.int64).reshape(-1, 2)
    n = len(pts)
    adj = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n))
    ncomp, lab = connected_components(adj, directed=False)
    used = np.zeros(n, bool)
    used[e.ravel()] = True
    counts = np.bincount(lab[used], minlength=ncomp)
    keep = np.argmax(counts)
    emask = lab[e[:, 0]] == keep
    e = e[emask]
    vkeep = np.unique(e.ravel())
    remap = -np.ones(n, np.int64)
    remap[vkeep] = np.arange(len(vkeep))
    return pts[vkeep], remap[e]


def merge_short_edges(points, edges, min_length):
    """Contract edges shorter than ``min_length`` into their midpoint (Voronoi slivers)."""
    points = points.copy()
    edges = [tuple(e) for e in edges]
    parent = list(range(len(points)))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for a, b in edges:
        ra, rb = find(a), find(b)
        if ra != rb and np.linalg.norm(points[ra] - points[rb]) < min_length:
            points[ra] = 0.5 * (points[ra] + points[rb])
            parent[rb] = ra
    new = sorted({(min(find(a), find(b)), max(find(a), find(b))) for a, b in edges
                  if find(a) != find(b)})
    e = np.array(new, np.int64).reshape(-1, 2)
    vkeep = np.unique(e.ravel())
    remap = -np.ones(len(points), np.int64)
    remap[vkeep] = np.arange(len(vkeep))
    return points[vkeep], remap[e]


def network_from_graph(points, edges, *, rod_length, segments, radius, material,
                       width, height, thickness=None, meta=None, number="points"):
    """Subdivide every graph edge into a rod and weld rods at shared vertices.

    Parameters
    ----------
    points : (V, 2) array, m
    edges : (E, 2) int array
    rod_length : float
        Reference rod length l in m; an edge of length L gets ``max(1, round(segments L / l))``
        segments.
    segments : int
        Segments per rod of length l (>= 1).
    radius : float or (E,) array
        Rod radii in m.
    material : Material
    width, height : float
        Sample size L0, H0 in m.
    thickness : float, optional
        Layer thickness b in m; default twice the mean radius.
    number : {"points", "rods"}
        Node numbering: ``"points"``, the graph's points first (node i is point i), then the
        rods' inner nodes; ``"rods"``, along the rods in edge order (each node where it is
        first met), so that nodes that lie together along the rods have nearby numbers: the
        engine splits its force passes into contiguous ranges of nodes and of rods, and threads
        then share little data (the builders use it).
    """
    require(isinstance(segments, (int, np.integer)) and segments >= 1, "segments",
            f"must be an integer >= 1, got {segments}")
    require(number in ("points", "rods"), "number", f"must be 'points' or 'rods', got {number!r}")
    radius = np.broadcast_to(np.asarray(radius, float), (len(edges),)).copy()
    V = len(points)
    nodes = [p for p in points]
    rod_nodes, rod_ptr = [], [0]
    for a, b in edges:
        p, q = points[a], points[b]
        L = float(np.linalg.norm(q - p))
        n = max(1, int(round(segments * L / rod_length)))
        chain = [int(a)]
        for s in range(1, n):
            nodes.append(p + (q - p) * s / n)
            chain.append(len(nodes) - 1)
        chain.append(int(b))
        rod_nodes.extend(chain)
        rod_ptr.append(len(rod_nodes))
    nodes = np.array(nodes, float)
    rod_nodes = np.array(rod_nodes, np.int64)
    jn = _junctions(edges, V)
    if number == "rods":
        # new index of each old node by first appearance along the rods (points on no edge
        # last, in their order)
        seen = np.full(len(nodes), -1, np.int64)
        first = np.unique(rod_nodes, return_index=True)[1]
        order = rod_nodes[np.sort(first)]
        rest = np.setdiff1d(np.arange(len(nodes)), order)
        order = np.concatenate([order, rest])
        seen[order] = np.arange(len(order))
        nodes, rod_nodes = nodes[order], seen[rod_nodes]
        jn = (seen[jn[0]],) + jn[1:]
    R = len(edges)
    b = 2.0 * float(np.mean(radius)) if thickness is None else float(thickness)
    require(b > 0, "thickness", f"must be > 0 m, got {b}")
    jnode, jptr, jrods, jends = jn
    return Network(nodes, np.array(rod_ptr, np.int64), rod_nodes,
                   radius, np.full(R, material.E), np.full(R, material.nu),
                   np.full(R, material.rho), np.full(R, material.tau), jptr, jrods, jends, jnode,
                   float(width), float(height), b, dict(meta or {}))


def _junctions(edges, V):
    """Junctions of the graph: every vertex where two or more rod ends meet, as arrays (its
    point, the start of its rod ends, their rods, which end of each)."""
    ends = [[] for _ in range(V)]
    for k, (a, b) in enumerate(edges):
        ends[a].append((k, 0))
        ends[b].append((k, 1))
    jn, jptr, jrods, jends = [], [0], [], []
    for v in range(V):
        if len(ends[v]) >= 2:
            jn.append(v)
            for k, e in ends[v]:
                jrods.append(k)
                jends.append(e)
            jptr.append(len(jrods))
    return (np.array(jn, np.int64), np.array(jptr, np.int64), np.array(jrods, np.int64),
            np.array(jends, np.int64))


def check_geometry(rod_length, radius, segments):
    """Validate the common geometric parameters of a builder."""
    require(math.isfinite(rod_length) and rod_length > 0, "rod_length",
            f"must be > 0 m, got {rod_length}")
    require(math.isfinite(radius) and 0 < radius < rod_length / 2, "radius",
            f"must be in (0, rod_length/2) = (0, {rod_length / 2:g}) m, got {radius}")
    require(isinstance(segments, (int, np.integer)) and segments >= 1, "segments",
            f"must be an integer >= 1, got {segments}")
