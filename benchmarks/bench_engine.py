"""Engine benchmark: node-steps per second and quasi-static relaxation cost.

Prints, for honeycombs of about 1.6 k, 16 k and 70 k nodes (``SIZES`` keys are nominal),
unloaded and compressed to gamma = 0.6, the explicit node-steps/s on one and two threads; then
the force evaluations the relaxation needs for one compression increment, against damped
Verlet stepping tuned over its damping and time step, to the same tolerance.

The compressed state is made by compressing at a small inertial number and relaxing to
equilibrium (so it is settled: no residual motion inflates the neighbour rebuilds), and is
cached under ``/tmp`` (``--no-cache`` rebuilds it). Timings are the best of three repeats.
Run: ``python benchmarks/bench_engine.py [--quick] [--no-cache]``.
"""
from __future__ import annotations

import argparse
import os
import platform
import time

import numba
import numpy as np

import spongemem as sm
import spongemem.engine.integrate as ig
from spongemem.engine import Contact, Floor, Plate, Simulation
from spongemem.engine.model import stable_dt

SIZES = {1_000: (12, 12), 10_000: (40, 36), 50_000: (90, 80)}


def _sim(cells, threads, mu=0.5):
    net = sm.honeycomb(*cells, perturbation=0.05, seed=1)
    return Simulation(net, contact=Contact(mu=mu), floor=Floor(mu=mu),
                      plates=(Plate(0.0, "left", mu=mu), Plate(net.width, "right", mu=mu)),
                      threads=threads, mass_scale=100.0, damping=20.0)


def _compress(sim, gamma):
    """Dynamic compression at a strain rate giving a small inertial number, then relaxation."""
    L0 = sim.network.width
    rate = 2.0          # 1/s
    for p, s in zip(sim.plates, (1, -1)):
        p.velocity[:] = (s * 0.5 * rate * L0, 0.0)
    sim.run(int(round(gamma / rate / sim.dt)))
    for p in sim.plates:
        p.velocity[:] = 0.0
    sim.set_gamma(gamma)             # remove the last fraction of a step
    return sim.relax(method="dr")


def _save(sim, fn):
    nl = sim.neighbors
    np.savez(fn, x=sim.x, p0=sim.plates[0].position, p1=sim.plates[1].position, ptr=nl.ptr,
             j=nl.j, xi=nl.xi, st=nl.st, hist_pl=sim.hist_pl, hst_pl=sim.hst_pl)


def _load(sim, fn):
    d = np.load(fn)
    sim.x[:] = d["x"]
    sim.xp[:] = d["x"]
    sim.v[:] = 0.0
    sim.plates[0].position[:] = d["p0"]
    sim.plates[1].position[:] = d["p1"]
    nl = sim.neighbors
    nl.ptr, nl.j, nl.xi, nl.st = d["ptr"], d["j"], d["xi"], d["st"]
    nl.build(sim.x)                  # carries the saved contact history over
    sim.hist_pl[:] = d["hist_pl"]
    sim.hst_pl[:] = d["hst_pl"]
    sim._evaluate(0.0)
    return sim


def compressed(cells, gamma, threads, cache=True, mu=0.5):
    """A simulation in the settled state at ``gamma``, built once and cached."""
    fn = f"/tmp/spongemem_bench_{cells[0]}x{cells[1]}_g{gamma}_mu{mu}.npz"
    sim = _sim(cells, threads, mu)
    if gamma == 0:
        return sim
    if cache and os.path.exists(fn):
        return _load(sim, fn)
    res = _compress(sim, gamma)
    print(f"  (built the gamma = {gamma} state of {cells}: gamma = {sim.gamma:.4f}, relaxed "
          f"{res.converged}, {res.force_evaluations} evaluations)")
    _save(sim, fn)
    return _load(_sim(cells, threads, mu), fn)


def node_steps(cells, threads, gamma, steps, cache=True):
    sim = compressed(cells, gamma, threads, cache)
    sim.run(20)
    best = 0.0
    b0 = sim.neighbors.builds
    for _ in range(3):
        t = time.perf_counter()
        sim.run(steps)
        best = max(best, sim.model.n_nodes * steps / (time.perf_counter() - t))
    return sim.model.n_nodes, best, sim.contact_summary()["contacts"], sim.neighbors.builds - b0


def relax_cost(cells, cache=True):
    """Force evaluations for one increment of 0.002 at gamma = 0.3, everything frictionless
    (so that the equilibrium is unique and both solvers must find the same one)."""
    base = compressed(cells, 0.3, 1, cache, mu=0.0)
    fn = f"/tmp/spongemem_bench_{cells[0]}x{cells[1]}_g0.3_mu0.0.npz"
    r = float(base.network.rod_radius.mean())

    def fresh():
        s = _load(_sim(cells, 1, 0.0), fn)
        s.set_gamma(0.302)
        return s

    out = {}
    for method in ("dr", "fire"):
        s = fresh()
        res = s.relax(method=method)
        out[method] = (res.force_evaluations, s.x.copy())
    tol = res.tolerance
    damped = {}
    for safety in (0.5, 1.0):
        for eta_dt in (0.02, 0.05, 0.1, 0.2):
            s = fresh()
            s.dt = stable_dt(s.model, s.m, s.cp[0], s.cp[2], safety)
            s.damping = eta_dt / s.dt
            s._evaluate(0.0)
            ev = 1
            while ig.residual(s.f, s.free) > tol and ev < 2_000_000:
                s.run(20)
                ev += 20
            damped[(safety, eta_dt)] = (ev, s.x.copy())
    return out, damped, r


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="only the 1 k and 10 k networks")
    ap.add_argument("--no-cache", action="store_true", help="rebuild the compressed states")
    args = ap.parse_args()
    cache = not args.no_cache
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"python {platform.python_version()}, numpy {np.__version__}, numba "
          f"{numba.__version__}, load average {os.getloadavg()[0]:.2f} (other processes "
          "share the cores: compare numbers from one run)")
    sizes = [1_000, 10_000] if args.quick else list(SIZES)
    for n in sizes:
        for gamma in (0.0, 0.6):
            for threads in (1, 2):
                if threads > numba.config.NUMBA_NUM_THREADS:
                    continue
                steps = max(200, int(1e7 / n))
                N, rate, cont, builds = node_steps(SIZES[n], threads, gamma, steps, cache)
                print(f"N = {N:6d} nodes  gamma = {gamma:.1f}  threads = {threads}  "
                      f"contacts = {cont:6d} ({cont / N:.3f}/node)  {steps} steps  "
                      f"rebuilds = {builds}  {rate / 1e6:7.2f} M node-steps/s")
    out, damped, r = relax_cost(SIZES[1_000], cache)
    fire, x_fire = out["dr"]
    print(f"relaxation of one increment (1.6 k nodes, frictionless): FIRE on relaxation masses "
          f"{fire} force evaluations, FIRE on physical masses {out['fire'][0]}")
    for (safety, eta_dt), (ev, _) in damped.items():
        print(f"  damped Verlet, dt = {safety} x stable, eta*dt = {eta_dt}: {ev} evaluations")
    key = min(damped, key=lambda k: damped[k][0])
    best, x_best = damped[key]
    dev = float(np.max(np.linalg.norm(x_fire - x_best, axis=1)))
    print(f"  FIRE advantage over the best damped run {key}: {best / fire:.2f}x; largest "
          f"position difference of the two equilibria {dev / r:.2e} r")


if __name__ == "__main__":
    main()
