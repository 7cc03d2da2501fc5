"""The minimal demo: compress the default network, indent it once, withdraw, report the dent.

Until the protocol layer lands this is a short hand-written protocol on the engine's
quasi-static mode (plate / indenter increments, each followed by a FIRE relaxation).
"""
from __future__ import annotations

from dataclasses import dataclass
import math
import time

import numpy as np

from spongemem.engine import Contact, Floor, Indenter, Simulation
from spongemem.errors import require
from spongemem.network import honeycomb


@dataclass
class DemoResult:
    gamma: float
    sigma_plate: float       # Pa
    depth: np.ndarray        # m, indentation depth I (first contact = 0)
    force: np.ndarray        # N, F_ind
    I_c: float               # m
    I_d_force: float | None  # m
    I_d_surface: float       # m
    seconds: float


def surface_profile(x: np.ndarray, r: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Top-surface height (m) in the x-bins ``edges``: highest rod surface point in each bin."""
    idx = np.digitize(x[:, 0], edges) - 1
    h = np.full(len(edges) - 1, np.nan)
    ok = (idx >= 0) & (idx < len(h))
    np.fmax.at(h, idx[ok], x[ok, 1] + r[ok])
    return h


def run_demo(nx: int = 10, ny: int = 5, gamma: float = 0.5, depth_rods: float = 1.5,
             mu: float = 0.5, steps: int = 4, progress=None) -> DemoResult:
    """Compress to ``gamma``, indent a cylinder (diameter 2 l) by ``depth_rods`` rod lengths,
    withdraw, and measure F_ind(I), I_d (force) and I_d (surface). SI units throughout."""
    require(0 <= gamma < 0.9, "gamma", f"must be in [0, 0.9), got {gamma}")
    require(depth_rods > 0, "depth", f"must be > 0, got {depth_rods}")
    t0 = time.perf_counter()
    net = honeycomb(nx, ny, perturbation=0.05, seed=1)
    l = net.meta["l"]
    sim = Simulation(net, contact=Contact(mu=mu), floor=Floor(mu=mu))
    tick = progress or (lambda *a: None)
    sim.relax()
    # each plate jumps at most half a rod radius per relaxation: larger jumps drive the
    # stubs at the plates through each other before FIRE can spread the load
    r = float(net.rod_radius.mean())
    n_c = max(1, int(math.ceil(0.5 * gamma * net.width / (0.5 * r))))
    for k in range(1, n_c + 1):
        sim.set_gamma(gamma * k / n_c)
        sim.relax()
        tick("compress", k / n_c)
    sigma = 0.5 * (sim.plates[0].normal_force + sim.plates[1].normal_force) / (
        net.thickness * net.height)
    # indenter above the middle of the top surface; find first contact by lowering it
    xc = 0.5 * (sim.plates[0].x + sim.plates[1].x)
    rr = sim.model.node_r
    edges = xc + l * np.linspace(-1.0, 1.0, 9)
    ref = surface_profile(sim.x, rr, edges)
    top = float(np.nanmax(ref))
    ind = Indenter(xc, top + 0.2 * l, shape="round", diameter=2 * l, mu=mu)
    sim.add_indenter(ind)
    dz = l / steps
    while ind.F_ind <= 0.0:
        ind.position[1] -= 0.05 * l
        sim.relax()
    y0 = ind.position[1] + 0.05 * l   # bracketed first contact; refine to the zero below
    depth, force = [], []
    n_in = int(round(depth_rods * steps))
    ind.position[1] = y0
    sim.relax()
    path = [y0 - dz * k for k in range(1, n_in + 1)] + [y0 - dz * k for k in range(n_in - 1, -3, -1)]
    for k, y in enumerate(path):
        ind.position[1] = y
        sim.relax()
        depth.append(y0 - y)
        force.append(ind.F_ind)
        tick("indent", (k + 1) / len(path))
    depth, force = np.array(depth), np.array(force)
    back = np.arange(n_in, len(depth))
    zero = back[force[back] <= 0.0]
    I_d_force = float(depth[zero[0]]) if len(zero) else None
    # take the indenter away and let the sample relax, then read the dent
    ind.position[1] = top + 2 * l
    sim.relax()
    after = surface_profile(sim.x, rr, edges)
    foot = slice(2, 6)   # bins under the indenter's footprint (|x - xc| < l / 2)
    I_d_surf = float(np.nanmean(ref[foot] - after[foot]))
    return DemoResult(sim.gamma, sigma, depth, force, float(depth.max()), I_d_force, I_d_surf,
                      time.perf_counter() - t0)
