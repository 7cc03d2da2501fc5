"""Engine benchmark: node-steps per second and quasi-static relaxation cost.

Prints, for honeycombs of about 1 k, 10 k and 50 k nodes (r/l = 0.1, 4 segments per rod),
unloaded and compressed to gamma = 0.6, the explicit node-steps/s on one and two threads; then
the force evaluations and seconds each relaxation method needs for one compression increment
(frictionless and frictional, 1 k and 10 k nodes), against damped Verlet stepping tuned over
its damping and time step, to the same tolerance.

The compressed state is made by compressing with the plates at one speed for every size and
relaxing (the 1 k and 10 k states come to rest; the 50 k one does not, see ``_compress``: each
line prints the rebuilds and the largest node speed), and is cached under ``/tmp`` per
version of the engine sources (``--no-cache`` rebuilds it; the 50 k-node state takes about
15 minutes).
The 50 k packing compressed in one piece is not at rest; for the cost per step against N at
the same contact density, the benchmark also times 5 copies of the settled 10 k packing side
by side (``tiled``: each copy's contact history carried over, the copies pressing on each
other at the seams, relaxed again; 49 k nodes).
Then (not with ``--quick``) the 10 k packing and its tiling timed in turn on one thread, five
rounds, for their cost per node-step measured seconds apart. Each line prints the Verlet rows
per node that the contact kernel still evaluates at the end of its run (the state's contact
work). Timings of the explicit steps are the best of REPEATS runs of about 0.5 s each, every
one from the cached state (on this shared VM a two-thread run can lose part of a core to
other work; the best is the machine's speed); the reference loop's the best of three, each
relaxation's one run.
Run: ``python benchmarks/bench_engine.py [--quick | --tiled] [--no-cache]``.
"""
from __future__ import annotations

import argparse
import dataclasses
import functools
import math
import os
import time
import zlib

import numba
import numpy as np

import machine  # (benchmarks/machine.py, beside this script)
import spongemem as sm
import spongemem.engine.integrate as ig
from spongemem.engine import Contact, Floor, Plate, Simulation
from spongemem.engine.model import stable_dt
from spongemem.engine.neighbors import NB_D2, NB_GAP

SIZES = {1_000: (10, 9), 10_000: (32, 28), 50_000: (72, 63)}
REPEATS = 7


def _sim(cells, threads, mu=0.5, net=None):
    net = net if net is not None else sm.honeycomb(*cells, perturbation=0.05, seed=1)
    return Simulation(net, contact=Contact(mu=mu), floor=Floor(mu=mu),
                      plates=(Plate(0.0, "left", mu=mu), Plate(net.width, "right", mu=mu)),
                      threads=threads, mass_scale=100.0, damping=20.0)


PLATE_SPEED = 0.028     # m/s, each plate: the same inertial number for every size


def _compress(sim, gamma):
    """Dynamic compression with both plates at ``PLATE_SPEED`` (every size is then compressed at
    the same inertial number, so the packings, and the contacts per node, compare), then a
    relaxation to equilibrium (dynamic relaxation; for the 50 k-node network preconditioned
    and capped at 30 k evaluations). The 50 k packing is not at rest after it: its shear bands
    still collapse near the floor and the sample still rises (100 k more iterations of dynamic
    relaxation did not end that, session 15), so its timed steps move nodes through the skin;
    the benchmark prints each state's rebuilds and largest node speed."""
    L0 = sim.network.width
    for p, s in zip(sim.plates, (1, -1)):
        p.velocity[:] = (s * PLATE_SPEED, 0.0)
    sim.run(int(round(0.5 * gamma * L0 / PLATE_SPEED / sim.dt)))
    for p in sim.plates:
        p.velocity[:] = 0.0
    sim.set_gamma(gamma)             # remove the last fraction of a step
    if sim.model.n_nodes > 20_000:
        # rounds until the budget is spent: a round that stalls and chatters ends early
        # (relaxation.fire_watched), and the state would be left less settled than intended
        spent, res = 0, None
        while spent < 30_000 and not (res and res.converged):
            res = sim.relax(method="precon", max_iter=30_000 - spent)
            spent += res.force_evaluations
        return res
    return sim.relax(method="dr", max_iter=200_000)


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


def _state_file(cells, gamma, mu):
    """The cached settled state, one per version of the engine's sources and of the network
    (a state settled under another contact law is not at rest under this one: it moves,
    rebuilds its neighbour list and slows the timing)."""
    from spongemem.engine.jit import CACHE_DIR
    net = sm.honeycomb(*cells, perturbation=0.05, seed=1)
    tag = zlib.crc32(net.nodes.tobytes() + net.rod_nodes.tobytes())
    return (f"/tmp/spongemem_bench_{os.path.basename(CACHE_DIR)}_{tag:08x}_{cells[0]}x"
            f"{cells[1]}_g{gamma}_mu{mu}.npz")


def compressed(cells, gamma, threads, cache=True, mu=0.5):
    """A simulation in the settled state at ``gamma``, built once and cached."""
    fn = _state_file(cells, gamma, mu)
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


TILES = 5      # copies of the 10 k packing side by side: a 50 k-node packing at rest


def _stacked(a, step, k):
    """``k`` copies of the array ``a``, the i-th shifted by ``i * step``."""
    return np.concatenate([a + np.multiply(i, step) for i in range(k)])


def _stacked_ptr(p, step, k):
    """``k`` copies of the CSR pointer ``p`` one after the other (each indexing ``step`` more
    entries)."""
    return np.concatenate([p[:1], _stacked(p[1:], step, k)])


def _tile(net, k):
    """``k`` copies of ``net`` side by side, not joined (pristine copies L0 apart)."""
    N, R = net.n_nodes, net.n_rods
    per_rod = {f: np.tile(getattr(net, f), k) for f in ("rod_radius", "rod_E", "rod_nu",
                                                         "rod_rho", "rod_tau")}
    return dataclasses.replace(
        net, nodes=_stacked(net.nodes, [net.width, 0.0], k),
        rod_ptr=_stacked_ptr(net.rod_ptr, len(net.rod_nodes), k),
        rod_nodes=_stacked(net.rod_nodes, N, k),
        junction_ptr=_stacked_ptr(net.junction_ptr, len(net.junction_rods), k),
        junction_rods=_stacked(net.junction_rods, R, k), junction_ends=np.tile(net.junction_ends, k),
        junction_node=_stacked(net.junction_node, N, k), width=k * net.width, **per_rod)


def tiled(cells, copies, gamma, threads, cache=True, mu=0.5):
    """``copies`` of the settled state of ``cells`` at ``gamma`` side by side between the
    plates (each copy's rod-rod contact history and its plate contacts at the outer plates
    kept; at the seams the copies press on each other instead of on a plate), relaxed and
    cached: a contact-dense packing of ``copies`` x the nodes at the same contacts per node,
    at rest, for the cost per step against N."""
    fn = _state_file(cells, gamma, mu).replace(".npz", f"_x{copies}.npz")
    base = compressed(cells, gamma, 1, cache, mu)
    net = _tile(base.network, copies)
    if cache and os.path.exists(fn):
        return _load(_sim(cells, threads, mu, net), fn)
    sim = _sim(cells, 1, mu, net)
    N, S = base.model.n_nodes, len(base.model.seg)
    assert np.array_equal(sim.model.seg[S:2 * S], base.model.seg + N)   # copy-major segments
    p0, p1 = base.plates[0].position[0], base.plates[1].position[0]
    sim.x[:] = _stacked(base.x, [p1 - p0, 0.0], copies)
    sim.xp[:] = sim.x
    sim.plates[0].position[:] = base.plates[0].position
    sim.plates[1].position[:] = (p0 + copies * (p1 - p0), base.plates[1].position[1])
    b, nl = base.neighbors, sim.neighbors
    nl.ptr, nl.j = _stacked_ptr(b.ptr, len(b.j), copies), _stacked(b.j, S, copies)
    nl.xi, nl.st = np.tile(b.xi, copies), np.tile(b.st, copies)
    nl.build(sim.x)
    for q, k in ((0, 0), (1, copies - 1)):      # the outer plates' contacts
        sim.hist_pl[k * N:(k + 1) * N, q] = base.hist_pl[:, q]
        sim.hst_pl[k * N:(k + 1) * N, q] = base.hst_pl[:, q]
    sim._evaluate(0.0)
    spent, res = 0, None
    while spent < 30_000 and not (res and res.converged):
        res = sim.relax(method="precon", max_iter=30_000 - spent)
        spent += res.force_evaluations
    print(f"  (built {copies} copies of the gamma = {gamma} state of {cells}: relaxed "
          f"{res.converged}, {spent} evaluations)")
    _save(sim, fn)
    return _load(_sim(cells, threads, mu, net), fn)


def node_steps(cells, threads, gamma, steps, cache=True, copies=1):
    """Best node-steps/s over REPEATS runs of ``steps`` explicit steps, each from the cached
    state (so that a packing that is not at rest times the same steps every time), with the
    contacts, the rebuilds per run, the chunks and the largest node speed after a run."""
    def state(cache):
        return compressed(cells, gamma, threads, cache) if copies == 1 else \
            tiled(cells, copies, gamma, threads, cache)

    best, builds = 0.0, 0
    for k in range(REPEATS):
        sim = state(cache or k > 0)     # built at most once
        b0 = sim.neighbors.builds
        best = max(best, timed_run(sim, steps))
        builds = max(builds, sim.neighbors.builds - b0)
    # a packing that is not at rest moves through the skin and rebuilds: its speed says so
    vmax = float(np.sqrt(np.max(np.sum(sim.v ** 2, axis=1))))
    return (sim.model.n_nodes, best, sim.contact_summary()["contacts"], builds, sim.chunks, vmax,
            rows_evaluated(sim))


def timed_run(sim, steps: int) -> float:
    """Node-steps/s of ``steps`` explicit steps of ``sim``, after 20 untimed ones (the list
    and contact histories of stepping)."""
    sim.run(20)
    t = time.perf_counter()
    sim.run(steps)
    return sim.model.n_nodes * steps / (time.perf_counter() - t)


def rows_evaluated(sim) -> float:
    """Verlet rows per node that the contact kernel no longer skips at the end of a run: the
    rows whose clearance at the list build is not above the displacements since
    (:func:`spongemem.engine.contact.node_rod_contacts`); the work of a state, whatever the
    machine."""
    nl = sim.neighbors
    row = nl.row
    dmax = math.sqrt(float(row[:, NB_D2].max()))
    gm = row[:, NB_GAP] - dmax
    skip = (gm > 0.0) & (gm * gm > row[:, NB_D2])
    return float(np.count_nonzero((np.diff(nl.ptr) > 0) & ~skip)) / sim.model.n_nodes


def interleaved(rounds=5):
    """One thread: the contact-dense 10 k packing and its tiling timed in turn, ``rounds``
    times, each run from the cached state, and the cost per node-step of the tiling against
    the 10 k packing's per round: runs seconds apart (this VM's speed drifts by more than
    their difference over the minutes between the benchmark's lines)."""
    cases = (("10 k", lambda: compressed(SIZES[10_000], 0.6, 1), 1000),
             (f"tiled x{TILES}", lambda: tiled(SIZES[10_000], TILES, 0.6, 1), 200))
    rates = {name: [] for name, _, _ in cases}
    rows = {}
    for _ in range(rounds):
        for name, make, steps in cases:
            sim = make()
            rates[name].append(timed_run(sim, steps))
            rows[name] = (sim.model.n_nodes, rows_evaluated(sim))
    base = np.array(rates["10 k"])
    print(f"one thread, interleaved ({rounds} rounds, each run from the cached state):")
    for name, r in rates.items():
        ratio = base / np.array(r)
        print(f"  {name:9s} N = {rows[name][0]:6d}  rows evaluated {rows[name][1]:.3f}/node  "
              f"{', '.join(f'{v / 1e6:.2f}' for v in r)} M node-steps/s  cost per node-step "
              f"{np.median(ratio):.3f}x the 10 k packing's (median; rounds {ratio.min():.3f}-"
              f"{ratio.max():.3f})")


def relax_cost(cells, gamma, mu, dgamma, cache=True, damped_scan=False,
               methods=("precon", "dr", "fire")):
    """Force evaluations and seconds to relax one plate increment ``dgamma`` from the settled
    state at ``gamma``, per relaxation method; with ``damped_scan`` also damped Verlet
    stepping, tuned over its time step and damping (to the same tolerance)."""
    fn = _state_file(cells, gamma, mu)
    compressed(cells, gamma, 1, cache, mu=mu)

    def fresh():
        s = _load(_sim(cells, 1, mu), fn)
        s.set_gamma(gamma + dgamma)
        return s

    out = {}
    for method in methods:
        s = fresh()
        t = time.perf_counter()
        res = s.relax(method=method, max_iter=200_000)
        out[method] = (res.force_evaluations, time.perf_counter() - t, res.converged)
    tol = res.tolerance
    if damped_scan:
        # plain damped stepping, given up after 50x the preconditioned relaxation's
        # evaluations (then the ratio printed is a lower bound)
        cap = max(20_000, 50 * out[methods[0]][0])
        for safety in (0.5, 1.0):
            for eta_dt in (0.02, 0.05, 0.1, 0.2):
                s = fresh()
                s.dt = stable_dt(s.model, s.m, s.cp[0], s.cp[2], safety)
                s.damping = eta_dt / s.dt
                s._evaluate(0.0)
                ev = 1
                t = time.perf_counter()
                while ig.residual(s.f, s.free) > tol and ev < cap:
                    s.run(20)
                    ev += 20
                out[f"damped Verlet dt = {safety} x stable, eta dt = {eta_dt}"] = (
                    ev, time.perf_counter() - t, ev < cap)
    return out


@numba.njit(parallel=True)
def _sines(a):
    s = 0.0
    for i in numba.prange(a.shape[0]):
        s += math.sin(a[i])
    return s


@functools.cache
def _reference_data():
    return np.random.default_rng(0).random(10_000_000)


def parallel_reference():
    """Speed-up of an embarrassingly parallel loop on two threads (best of three)."""
    a = _reference_data()      # made once, on first use: not on import
    _sines(a)
    best = {}
    for th in (1, 2):
        numba.set_num_threads(th)
        best[th] = min(_timed(_sines, a) for _ in range(3))
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    return best[1] / best[2]


def _timed(fn, *args):
    t = time.perf_counter()
    fn(*args)
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="only the 1 k and 10 k networks")
    ap.add_argument("--no-cache", action="store_true", help="rebuild the compressed states")
    ap.add_argument("--tiled", action="store_true", help="only the contact-dense 10 k network "
                    "and its 50 k tiling (no 50 k compression, no relaxations)")
    args = ap.parse_args()
    cache = not args.no_cache
    print(f"machine: {machine.describe()}, numpy {np.__version__}, numba "
          f"{numba.__version__}, load average {os.getloadavg()[0]:.2f} (other processes "
          "share the cores: compare numbers from one run)")
    print(f"parallel reference: a trivial prange loop runs {parallel_reference():.2f}x faster "
          "on two threads than on one on this machine (it streams 80 MB from memory: a "
          "comparison, not a bound for the kernels' speed-up)")
    # (size, strains, copies): the 50 k packing compressed as one is not at rest (see
    # _compress); TILES copies of the 10 k one side by side are, at its contacts per node
    rows = [(n, (0.0, 0.6), 1) for n in ([1_000, 10_000] if args.quick else list(SIZES))]
    if args.tiled:
        rows = [(10_000, (0.6,), 1)]
    if not args.quick:
        rows.append((10_000, (0.6,), TILES))
    for n, strains, copies in rows:
        if copies > 1:
            print(f"{copies} copies of the 10 k packing side by side:")
        for gamma in strains:
            for threads in (1, 2):
                if threads > numba.config.NUMBA_NUM_THREADS:
                    continue
                steps = max(200, int(1e7 / (n * copies)))
                N, rate, cont, builds, chunks, vmax, rows = node_steps(SIZES[n], threads, gamma,
                                                                       steps, cache, copies)
                # the VM's second core is not always there: the reference loop, timed right
                # after, says how much two threads could gain at that moment
                extra = "" if threads == 1 else (f"  {rate / one:.2f}x one thread (reference "
                                                 f"loop now {parallel_reference():.2f}x)")
                one = rate
                print(f"N = {N:6d} nodes  gamma = {gamma:.1f}  threads = {threads} ({chunks} chunk"
                      f"{'s' if chunks > 1 else ''})  "
                      f"contacts = {cont:6d} ({cont / N:.3f}/node)  rows evaluated "
                      f"{rows:.3f}/node  {steps} steps  "
                      f"rebuilds = {builds}  v_max {vmax:.1e} m/s  {rate / 1e6:7.2f} M "
                      f"node-steps/s{extra}")
    if not args.quick:
        interleaved()
    if args.tiled:
        return
    print("quasi-static relaxation of one plate increment (force evaluations, seconds, "
          "converged to rtol = 1e-4):")
    # each against damped Verlet stepping tuned over its time step and damping (the issue's
    # plain damped stepping) as well as against dynamic relaxation and FIRE
    problems = [(1_000, 0.3, 0.0, 0.002, True), (1_000, 0.3, 0.0, 0.01, True),
                (1_000, 0.6, 0.5, 0.002, True), (1_000, 0.6, 0.5, -0.005, True),
                (10_000, 0.6, 0.5, 0.002, True)]
    for n, gamma, mu, dg, scan in problems:
        # FIRE on the physical masses needs tens of thousands of evaluations at 16 k nodes
        out = relax_cost(SIZES[n], gamma, mu, dg, cache, damped_scan=scan,
                         methods=("precon", "dr") if n > 1_000 else ("precon", "dr", "fire"))
        print(f"  {SIZES[n]} cells, gamma {gamma} -> {gamma + dg:.3f}, mu = {mu}:")
        for name, (ev, sec, ok) in out.items():
            print(f"    {name:42s} {ev:8d} evaluations {sec:8.2f} s{'' if ok else ' NOT CONVERGED'}")
        base = min(v[0] for k, v in out.items() if k != "precon")
        print(f"    precon needs {base / out['precon'][0]:.1f}x fewer evaluations than the best "
              f"other method, in {out['precon'][1]:.2f} s against "
              f"{min(v[1] for k, v in out.items() if k != 'precon'):.2f} s")
        damped = {k: v for k, v in out.items() if k.startswith("damped")}
        if damped:
            best = min(v[0] for v in damped.values())
            bound = "" if any(v[2] for v in damped.values()) else ">= "
            print(f"    precon needs {bound}{best / out['precon'][0]:.1f}x fewer evaluations "
                  "than the best damped Verlet stepping")


if __name__ == "__main__":
    main()
