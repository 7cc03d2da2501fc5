"""Engine benchmark: node-steps per second and quasi-static relaxation cost.

Prints, for honeycombs of about 1 k, 10 k and 50 k nodes, unloaded and compressed to
gamma = 0.6 (contact-dense), the explicit node-steps/s on one and two threads; then the force
evaluations FIRE needs to relax a compression increment against plain damped Verlet stepping
to the same tolerance. Run: ``python benchmarks/bench_engine.py [--quick]``.
"""
from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

import spongemem as sm
from spongemem.engine import Contact, Simulation

SIZES = {1_000: (12, 12), 10_000: (40, 36), 50_000: (90, 80)}


def _sim(cells, threads, mu=0.5):
    return Simulation(sm.honeycomb(*cells, perturbation=0.05, seed=1),
                      contact=Contact(mu=mu), threads=threads, mass_scale=100.0, damping=20.0)


def _compress(sim, gamma):
    """Dynamic compression at a strain rate giving a small inertial number, then settle."""
    L0 = sim.network.width
    rate = 2.0          # 1/s
    T = gamma / rate
    for p, s in zip(sim.plates, (1, -1)):
        p.velocity[:] = (s * 0.5 * rate * L0, 0.0)
    sim.run(int(T / sim.dt))
    for p in sim.plates:
        p.velocity[:] = 0.0
    return sim


def node_steps(cells, threads, gamma, steps):
    sim = _sim(cells, threads)
    if gamma > 0:
        _compress(sim, gamma)
    sim.run(20)
    t = time.perf_counter()
    sim.run(steps)
    dt = time.perf_counter() - t
    return sim.model.n_nodes, sim.model.n_nodes * steps / dt, sim.contact_summary()["contacts"], sim


def relax_cost(cells):
    """Force evaluations of FIRE vs damped Verlet for one gamma increment of 0.002 at 0.3 (a
    jump small enough for explicit stepping to survive)."""
    base = _sim(cells, 1, mu=0.0)
    for k in range(1, 16):
        base.set_gamma(0.02 * k)
        base.relax()
    results = {}
    state = (base.x.copy(), base.plates[0].position.copy(), base.plates[1].position.copy())

    def fresh():
        s = _sim(cells, 1, mu=0.0)
        s.x[:] = state[0]
        s.xp[:] = state[0]
        s.plates[0].position[:] = state[1]
        s.plates[1].position[:] = state[2]
        s.neighbors.build(s.x)
        s._evaluate(0.0)
        s.set_gamma(0.302)
        return s

    s = fresh()
    res = s.relax()
    results["FIRE"] = res.force_evaluations
    tol = res.tolerance
    # plain damped stepping: mass-proportional damping, best of a few rates
    import spongemem.engine.integrate as ig
    for eta_dt in (0.002, 0.005, 0.01, 0.02, 0.05):
        s = fresh()
        s.damping = eta_dt / s.dt
        ev = 0
        while ig.residual(s.f, s.free) > tol and ev < 3_000_000:
            s.run(500)
            ev += 500
        results[f"damped eta*dt={eta_dt}"] = ev
    return results


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="only the 1 k and 10 k networks")
    args = ap.parse_args()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"python {platform.python_version()}, numpy {np.__version__}")
    sizes = [1_000, 10_000] if args.quick else list(SIZES)
    for n in sizes:
        for gamma in (0.0, 0.6):
            for threads in (1, 2):
                steps = max(200, int(2e7 / n))
                N, rate, cont, _ = node_steps(SIZES[n], threads, gamma, steps)
                print(f"N = {N:6d} nodes  gamma = {gamma:.1f}  threads = {threads}  "
                      f"contacts = {cont:6d}  {rate / 1e6:7.2f} M node-steps/s")
    res = relax_cost(SIZES[1_000])
    fire = res.pop("FIRE")
    best = min(res.values())
    print(f"relaxation of one increment (1 k nodes): FIRE {fire} force evaluations")
    for k, v in res.items():
        print(f"  {k}: {v} force evaluations")
    print(f"  FIRE advantage over the best damped run: {best / fire:.1f}x")


if __name__ == "__main__":
    main()
