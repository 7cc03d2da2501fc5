"""The demo's own packings: cost of one explicit step where the demo spends its time.

The engine benchmark (``bench_engine.py``) times honeycombs of r/l = 0.1 whose compressed
state leaves the contact kernel 0.03-0.08 Verlet rows per node to evaluate. The demo's
struts are thicker (r/l = 0.16) and its plastic state is packed (rod area fraction
0.7-0.9), so most of its steps are spent in contacts. This benchmark builds the demo's
network and its wide sample (claim 7) as the demo does, compresses each to the plastic
gamma = 0.6 at the demo's rate (the runner, relaxed at the end), and times explicit steps
from there on one thread: the best of ``REPEATS`` runs of ``STEPS`` steps, each from the
same saved state. Each line prints the nodes, us per step, node-steps/s and the rows per
node the contact kernel evaluates (``bench_engine.rows_evaluated``).
Run: ``NUMBA_NUM_THREADS=1 python benchmarks/bench_demo.py`` (about 1 minute; the wide
sample's compression is most of it).
"""
from __future__ import annotations

import tempfile

import machine  # (benchmarks/machine.py, beside this script)
from bench_engine import _load, _save, rows_evaluated, timed_run
from spongemem.demo import PLASTIC, demo_dict, wide_dict
from spongemem.protocol import parse_config
from spongemem.protocol.runner import make_runner

STEPS, REPEATS = 2000, 5


def compressed(d: dict, work):
    """The simulation of config dict ``d`` after the demo's rate compression to PLASTIC."""
    d["output"]["snapshots"] = False
    d["solver"]["threads"] = 1
    d["steps"] = [{"type": "compress", "gamma": PLASTIC}]
    runner = make_runner(parse_config(d), work)
    runner.run()
    return runner.sim


def step_cost(sim, fn) -> float:
    """Best seconds per step over REPEATS runs of STEPS steps, each from the state saved in
    ``fn`` (positions, plates and contact histories: ``bench_engine._save``)."""
    return sim.model.n_nodes / max(timed_run(_load(sim, fn), STEPS) for _ in range(REPEATS))


def main():
    print(machine.describe())
    print(f"one thread, best of {REPEATS} x {STEPS} steps from the state after the demo's "
          f"rate compression to gamma = {PLASTIC}")
    for name, d in (("demo 10 x 5", demo_dict()), ("wide 28 x 8", wide_dict(gammas=()))):
        with tempfile.TemporaryDirectory() as tmp:
            sim = compressed(d, tmp)
            _save(sim, f"{tmp}/state.npz")
            dt = step_cost(sim, f"{tmp}/state.npz")
            n = sim.model.n_nodes
            print(f"{name}: {n} nodes, {dt * 1e6:.1f} us/step, {n / dt / 1e6:.2f} M "
                  f"node-steps/s, {rows_evaluated(sim):.3f} rows/node evaluated", flush=True)


if __name__ == "__main__":
    main()
