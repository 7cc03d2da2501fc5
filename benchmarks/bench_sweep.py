"""Sweep benchmark: wall time of a grid of small network points on 1 and on 2 Dask workers.

The grid is 4 mu x 2 gamma = 8 points of a 6 x 4 honeycomb (the quick demo's size): compress,
then P2 to two depths, without per-point figures. The numba cache is warmed first by one
point in this process. Each run gets a fresh LocalCluster of N single-threaded worker
processes (as ``spongemem sweep --workers N`` starts), whose start-up (with importing
spongemem and loading the numba cache on every worker) is timed apart; the
sweep itself goes through ``run_sweep`` to the cluster's address (the ``--scheduler`` path).
Also printed: the load average before each run (another job on the machine inflates the
2-worker time), the summed per-point times (busy time of the workers: equal in both runs
when the cores are free) and the perfect-packing time max(sum / N, longest point).

Run: ``python benchmarks/bench_sweep.py [--workers 1 2] [--nx 6 --ny 4] [--seeds 1]``.
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import platform
import tempfile
import time
from pathlib import Path

import machine  # (benchmarks/machine.py, beside this script)
from spongemem.protocol.config import parse_config
from spongemem.protocol.runner import build_network, run_config
from spongemem.sweep.execute import cores, run_sweep
from spongemem.sweep.grid import build_points

L = 5e-4


def base_config(nx: int, ny: int):
    return parse_config({
        "name": "bench-sweep",
        "network": {"kind": "honeycomb", "nx": nx, "ny": ny, "l": L, "r": 8e-5, "seed": 1},
        "contact": {"mu": 0.5},
        "indenters": [{"shape": "flat", "width": 3 * L}],
        "solver": {"inertial_number": 0.05, "max_iter": 10_000, "threads": 1},
        "output": {"samples_per_rod": 2, "snapshots": False},
        "steps": [{"type": "compress", "gamma": 0.5}, {"type": "p2", "I_c": [L, 2 * L]}]})


GRID = ["mu=0.1,0.3,0.5,0.8", "gamma=0.3,0.5"]


def _warm_worker():
    from spongemem.engine import Simulation
    from spongemem.network import honeycomb
    Simulation(honeycomb(3, 2, l=L, r=8e-5, segments=2), gravity=0.0, threads=1).run(2)


def timed_sweep(cfg, n_workers: int, root: Path, seeds: int = 1) -> dict:
    from dask.distributed import LocalCluster

    axes, points = build_points(cfg, GRID, seeds)
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                           dashboard_address=":0", silence_logs=logging.ERROR)
    from dask.distributed import Client
    with Client(cluster) as c:           # import spongemem and load the numba cache on every
        c.run(_warm_worker)              # worker, as a long sweep pays it once per worker
    t_start = time.perf_counter() - t0
    try:
        t1 = time.perf_counter()
        man = run_sweep(axes, points, root / f"w{n_workers}", scheduler=cluster.scheduler_address,
                        point_plots=False)
        wall = time.perf_counter() - t1
    finally:
        cluster.close()
    assert man["counts"]["done"] == len(points), man["counts"]
    busy = sum(p["elapsed_s"] for p in man["points"])
    longest = max(p["elapsed_s"] for p in man["points"])
    return {"workers": n_workers, "points": len(points), "start_s": t_start, "wall_s": wall,
            "busy_s": busy, "longest_point_s": longest,
            "ideal_s": max(busy / n_workers, longest), "load_before": load}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--nx", type=int, default=6)
    ap.add_argument("--ny", type=int, default=4)
    ap.add_argument("--seeds", type=int, default=1, help="replicates: 8 x SEEDS points")
    args = ap.parse_args()
    cfg = base_config(args.nx, args.ny)
    net = build_network(cfg)
    print(f"machine: {platform.node()}, {machine.describe()}, {cores()} cores usable")
    print(f"points: {' x '.join(GRID)} x {args.seeds} seed(s) = {8 * args.seeds} network points, honeycomb {args.nx} x {args.ny} "
          f"({net.n_nodes} nodes), compress + "
          "P2 to 2 depths, 1 numba thread per task")
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        t = time.perf_counter()
        run_config(cfg, root / "warm")          # fills the numba cache
        print(f"warm-up point in-process: {time.perf_counter() - t:.1f} s")
        res = [timed_sweep(cfg, n, root, args.seeds) for n in args.workers]
    for r in res:
        print(f"{r['workers']} worker(s): sweep {r['wall_s']:.1f} s (cluster start "
              f"{r['start_s']:.1f} s apart, with the workers' warm-up), summed point times "
              f"{r['busy_s']:.1f} s (longest {r['longest_point_s']:.1f} s; perfect packing "
              f"{r['ideal_s']:.1f} s), load average before {r['load_before']:.2f}")
    if len(res) >= 2:
        a, b = res[0], res[-1]
        print(f"speedup {b['workers']} vs {a['workers']} workers: {a['wall_s'] / b['wall_s']:.2f}x "
              f"(with cluster start: {(a['wall_s'] + a['start_s']) / (b['wall_s'] + b['start_s']):.2f}x)")
    print(json.dumps(res))


if __name__ == "__main__":
    main()
