"""Network builders: regular and re-entrant honeycombs, random Voronoi open-cell foam, single
rod.

All lengths in m. Samples are cut to the rectangle [0, L0] x [0, H0] standing on the floor
(vertical = 0); rod centrelines are kept one radius inside so that rod surfaces touch the
plates at x = 0 and x = L0 and the floor at y = 0.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial import Voronoi

from spongemem.errors import require
from spongemem.material import Material
from spongemem.network.graph import (check_geometry, clip_graph, merge_short_edges,
                                     network_from_graph)
from spongemem.network.network import Network


def _dedupe(points, edges, scale):
    key, pts, out = {}, [], set()

    def vid(p):
        k = (round(p[0] / scale * 1e6), round(p[1] / scale * 1e6))
        if k not in key:
            key[k] = len(pts)
            pts.append(p)
        return key[k]

    for a, b in edges:
        i, j = vid(points[a]), vid(points[b])
        if i != j:
            out.add((min(i, j), max(i, j)))
    return np.array(pts), np.array(sorted(out), np.int64)


def _check_cells(nx, ny, orientation, perturbation) -> None:
    """The cell counts, orientation and perturbation a honeycomb builder takes."""
    require(isinstance(nx, (int, np.integer)) and nx >= 1, "nx", f"must be an integer >= 1, got {nx}")
    require(isinstance(ny, (int, np.integer)) and ny >= 1, "ny", f"must be an integer >= 1, got {ny}")
    require(orientation in ("x", "y"), "orientation", f"must be 'x' or 'y', got {orientation!r}")
    require(0 <= perturbation < 0.25, "perturbation", f"must be in [0, 0.25), got {perturbation}")


def _oriented(pts, Lu, Lv, orientation):
    """Points built with their wall family along v (vertical) and the box Lu x Lv (m), turned
    for ``orientation``: (points, L0, H0)."""
    if orientation == "x":
        return pts[:, ::-1].copy(), Lv, Lu
    return pts, Lu, Lv


def _perturb(points, amplitude, lo, hi, rng):
    """Move interior vertices by up to ``amplitude`` (m) in each direction; boundary ones stay."""
    if amplitude <= 0:
        return points
    tol = 1e-9 * (hi - lo).max()
    inner = np.all((points > lo + tol) & (points < hi - tol), axis=1)
    out = points.copy()
    out[inner] += rng.uniform(-amplitude, amplitude, size=(inner.sum(), 2))
    return out


def _finish(points, edges, *, l, r, segments, material, L0, H0, perturbation, seed, radii=None,
            meta=None, min_fragment=0.3):
    lo, hi = np.array([r, r]), np.array([L0 - r, H0 - r])
    pts, e = clip_graph(points, edges, lo, hi, min_fragment * l)
    rng = np.random.default_rng(seed)
    pts = _perturb(pts, perturbation * l, lo, hi, rng)
    rad = r if radii is None else radii(len(e), rng)
    return network_from_graph(pts, e, rod_length=l, segments=segments, radius=rad,
                              material=material, width=L0, height=H0, meta=meta, number="rods")


def honeycomb(nx: int = 20, ny: int = 10, *, l: float = 5e-4, r: float = 5e-5, segments: int = 4,
              orientation: str = "y", material: Material | None = None,
              perturbation: float = 0.0, seed: int = 0) -> Network:
    """Regular hexagonal honeycomb of ``nx`` x ``ny`` cells.

    Parameters
    ----------
    nx, ny : int
        Cells along x and along the vertical.
    l, r : float
        Rod (cell-wall) length and radius in m.
    segments : int
        Segments per rod.
    orientation : {"y", "x"}
        Which axis one rod family lies along. ``"y"``: vertical rods (cell pitch sqrt(3) l
        along x, 1.5 l vertically); ``"x"``: rods along the compression axis (Gibson-Ashby X2
        loading; pitch 1.5 l along x, sqrt(3) l vertically).
    perturbation : float
        Random displacement of interior vertices, as a fraction of l.
    seed : int
        Seed of the perturbation.

    Examples
    --------
    >>> net = honeycomb(4, 3, l=1e-3, r=5e-5, segments=2)
    >>> net.width, round(net.height, 6)
    (0.006928203230275509, 0.0045)
    """
    check_geometry(l, r, segments)
    _check_cells(nx, ny, orientation, perturbation)
    material = material or Material()
    s3 = math.sqrt(3.0)
    # build pointy-top ("y") geometry in (u, v); for "x" swap axes at the end
    nu_, nv_ = (nx, ny) if orientation == "y" else (ny, nx)
    Lu, Lv = nu_ * s3 * l, nv_ * 1.5 * l
    # box edges cut inclined rods at their midpoints (u) and vertical rods at theirs (v)
    u0, v0 = -s3 * l / 4.0, 0.0
    pts, edges = [], []
    for j in range(-1, nv_ + 2):
        for i in range(-1, nu_ + 2):
            cu = u0 + s3 * l * (i + 0.5 * (j % 2))
            cv = v0 + 1.5 * l * j
            base = len(pts)
            for k in range(6):
                a = math.radians(90 + 60 * k)
                pts.append((cu + l * math.cos(a), cv + l * math.sin(a)))
            edges += [(base + k, base + (k + 1) % 6) for k in range(6)]
    pts, edges = _dedupe(np.array(pts), edges, l)
    pts, L0, H0 = _oriented(pts, Lu, Lv, orientation)
    return _finish(pts, edges, l=l, r=r, segments=segments, material=material, L0=L0, H0=H0,
                   perturbation=perturbation, seed=seed,
                   meta={"builder": "honeycomb", "nx": nx, "ny": ny, "l": l, "r": r,
                         "orientation": orientation})


def reentrant(nx: int = 10, ny: int = 5, *, l: float = 5e-4, r: float = 5e-5,
              segments: int = 4, aspect: float = 2.0, angle_deg: float = 30.0,
              orientation: str = "y", material: Material | None = None,
              perturbation: float = 0.0, seed: int = 0) -> Network:
    """Re-entrant (auxetic, "bow-tie") hexagonal honeycomb of ``nx`` x ``ny`` cells.

    Walls of length ``h = aspect * l`` along one axis, joined by inclined walls of length l
    that point into the cells at ``angle_deg`` from the other axis (Gibson-Ashby's theta =
    -angle_deg). Loaded across its walls its Poisson ratio is cos^2(theta) / ((h/l +
    sin(theta)) sin(theta)), -1 for the defaults: compressed between the plates it contracts
    vertically, as the paper's sponge does (its SI fig. 3a), where a regular honeycomb (+1)
    grows. The defaults have the regular honeycomb's cell pitches (sqrt(3) l across the walls,
    1.5 l along them per row), so ``nx`` x ``ny`` cells fill the same rectangle.

    Parameters
    ----------
    nx, ny : int
        Cells along x and along the vertical.
    l, r : float
        Inclined-wall length and rod radius in m.
    segments : int
        Segments per length l (a wall of length h gets ``round(segments * aspect)``).
    aspect : float
        h / l; the cell stays open (its chevrons do not meet) for aspect > 2 sin(angle).
    angle_deg : float
        Re-entrant angle in degrees, in (0, 60].
    orientation : {"y", "x"}
        The axis the walls of length h lie along: ``"y"``, vertical (compression across the
        walls); ``"x"``, along the compression axis.
    perturbation, seed
        Random displacement of interior vertices (fraction of l) and its seed.

    Examples
    --------
    >>> net = reentrant(4, 3, l=1e-3, r=5e-5, segments=2)
    >>> round(net.width, 6), round(net.height, 6)
    (0.006928, 0.0045)
    """
    check_geometry(l, r, segments)
    _check_cells(nx, ny, orientation, perturbation)
    require(0 < angle_deg <= 60, "angle_deg", f"must be in (0, 60] degrees, got {angle_deg}")
    s = math.sin(math.radians(angle_deg))
    require(aspect * l - 2 * s * l > 4 * r, "aspect",
            f"must exceed 2 sin(angle) + 4 r/l = {2 * s + 4 * r / l:g} (open cells), got {aspect}")
    material = material or Material()
    h = aspect * l
    a, p, dv = 2 * l * math.cos(math.radians(angle_deg)), h - l * s, -l * s
    nu_, nv_ = (nx, ny) if orientation == "y" else (ny, nx)
    # the box cuts inclined walls at their midpoints (u) and the walls of row 0 at theirs (v)
    pts, edges = [], []
    for j in range(-1, nv_ + 2):
        for i in range(-1, nu_ + 2):
            u, v = -a / 4 + a * (i + 0.5 * (j % 2)), p * j
            base = len(pts)
            pts += [(u, v - h / 2), (u, v + h / 2), (u - a / 2, v + h / 2 + dv),
                    (u + a / 2, v + h / 2 + dv)]
            edges += [(base, base + 1), (base + 1, base + 2), (base + 1, base + 3)]
    pts, edges = _dedupe(np.array(pts), edges, l)
    pts, L0, H0 = _oriented(pts, nu_ * a, nv_ * p, orientation)
    return _finish(pts, edges, l=l, r=r, segments=segments, material=material, L0=L0, H0=H0,
                   perturbation=perturbation, seed=seed,
                   meta={"builder": "reentrant", "nx": nx, "ny": ny, "l": l, "r": r,
                         "aspect": aspect, "angle_deg": angle_deg, "orientation": orientation})


def voronoi(width: float = 1e-2, height: float = 5e-3, *, l: float = 5e-4, r: float = 5e-5,
            segments: int = 4, disorder: float = 0.5, radius_spread: float = 0.1,
            material: Material | None = None, perturbation: float = 0.0,
            seed: int = 0) -> Network:
    """Random 2D open-cell (Voronoi) network.

    Seeds are a triangular lattice of pitch sqrt(3) l (whose Voronoi diagram is the honeycomb of
    wall length l) jittered by ``disorder`` times the pitch, so ``disorder`` sets the spread of
    rod lengths (0: regular honeycomb, 0.5 and above: close to a Poisson-Voronoi foam). Walls
    shorter than l/4 are contracted into junctions.

    Parameters
    ----------
    width, height : float
        Sample size L0, H0 in m.
    l, r : float
        Mean rod length and mean radius in m.
    disorder : float
        Seed jitter in units of the seed pitch, in [0, 1].
    radius_spread : float
        Coefficient of variation of the (log-normal) rod radii, in [0, 0.5].
    seed : int
        Seed of all random choices.
    """
    check_geometry(l, r, segments)
    require(width > 4 * l, "width", f"must be > 4 rod lengths ({4 * l:g} m), got {width}")
    require(height > 4 * l, "height", f"must be > 4 rod lengths ({4 * l:g} m), got {height}")
    require(0 <= disorder <= 1, "disorder", f"must be in [0, 1], got {disorder}")
    require(0 <= radius_spread <= 0.5, "radius_spread", f"must be in [0, 0.5], got {radius_spread}")
    material = material or Material()
    rng = np.random.default_rng(seed)
    a = math.sqrt(3.0) * l
    rows = int(height / (0.5 * math.sqrt(3) * a)) + 6
    cols = int(width / a) + 6
    jj, ii = np.mgrid[-3:rows - 3, -3:cols - 3]
    seeds = np.stack([(ii + 0.5 * (jj % 2)) * a, jj * 0.5 * math.sqrt(3) * a], -1).reshape(-1, 2)
    seeds = seeds + rng.uniform(-0.5, 0.5, size=seeds.shape) * disorder * a
    vor = Voronoi(seeds)
    edges = [tuple(rv) for rv in vor.ridge_vertices if -1 not in rv]
    pts, e = merge_short_edges(vor.vertices, edges, 0.25 * l)
    sig = math.sqrt(math.log(1 + radius_spread**2))

    def radii(n, g):
        return r * np.exp(g.normal(-0.5 * sig * sig, sig, size=n)) if sig > 0 else np.full(n, r)

    net = _finish(pts, e, l=l, r=r, segments=segments, material=material, L0=width, H0=height,
                  perturbation=perturbation, seed=seed, radii=radii,
                  meta={"builder": "voronoi", "l": l, "r": r, "disorder": disorder,
                        "radius_spread": radius_spread, "seed": seed})
    require(float(net.rod_radius.max()) < 0.5 * l, "radius_spread",
            "too large: some rod radius reaches half the rod length")
    return net


def single_rod(length: float = 1e-2, *, r: float = 5e-5, segments: int = 32,
               material: Material | None = None, y: float | None = None,
               ghosts: int = 0) -> Network:
    """One straight rod along x, for analytic checks.

    ``ghosts`` extra segments of the same length are added beyond each end (used to clamp:
    fixing an end node and its ghost fixes position and slope).
    """
    require(length > 0, "length", f"must be > 0 m, got {length}")
    require(0 < r < length / 2, "r", f"must be in (0, length/2), got {r}")
    require(isinstance(segments, (int, np.integer)) and segments >= 1, "segments",
            f"must be an integer >= 1, got {segments}")
    material = material or Material()
    h = length / segments
    y = 2 * r if y is None else y
    x = np.arange(-ghosts, segments + ghosts + 1) * h
    pts = np.stack([x, np.full_like(x, y)], 1)
    n = len(pts)
    R = 1
    return Network(pts, np.array([0, n], np.int64), np.arange(n, dtype=np.int64),
                   np.array([r]), np.array([material.E]), np.array([material.nu]),
                   np.array([material.rho]), np.array([material.tau]), np.array([0], np.int64),
                   np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64),
                   float(length), float(y + r), 2 * r,
                   {"builder": "single_rod", "segments": segments, "ghosts": ghosts})
