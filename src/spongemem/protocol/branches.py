"""The independent branches of a run, in parallel processes.

A ``reset`` step starts the simulation again from the pristine network, so the operations
from one reset to the next do not depend on those before it: only the settings of earlier
``solver`` and ``friction`` steps carry over (the runner replays them) and the cycle
numbering goes on. With ``workers > 1`` each branch runs in a process of its own
(:class:`~spongemem.protocol.runner.Runner` with a ``span``), into a folder under
``RUN/branches/``, and the parent merges the branches into the run directory in order, each
as soon as it and every branch before it have finished: series, cycles, erase and packing
rows with their record numbers shifted, snapshots renumbered, solver statistics summed.
The merged run directory is the sequential one, array for array (tested); only the wall
times in ``step_costs`` differ. An interrupted or failed run keeps every branch that
finished and the finished cycles of the others.

Each branch's process runs on ``solver.threads`` numba threads, by default the cores divided
by the workers (at least one), so that the processes do not take turns on the cores. A
network of fewer than 2 x ``Simulation.NODES_PER_CHUNK`` nodes (the demo's 537) runs in one
chunk, whose numbers do not depend on the thread count; a larger one is the sequential run
with the same ``solver.threads``.
"""
from __future__ import annotations

import contextlib
import os
from pathlib import Path
import pickle
import queue as queues
import shutil
import signal
import subprocess
import sys
import threading

from spongemem.protocol import config as C
from spongemem.protocol.runner import (Runner, compression_of, make_runner, run_writer,
                                       solver_attrs)
from spongemem.protocol.steps import build_network, expand
from spongemem.results.h5 import read_attrs, read_group
from spongemem.results.snapshots import SnapshotWriter

BRANCHES = "branches"


def branch_spans(ops) -> list[tuple[int, int]]:
    """Operation ranges [lo, hi) of the branches: a new one at every reset outside a cycle
    (a reset between an indent and its withdraw stays in the branch of the indent)."""
    starts, open_cycle = [0], False
    for q, op in enumerate(ops):
        if op.kind == "reset" and q > 0 and not open_cycle:
            starts.append(q)
        open_cycle = {"indent": True, "withdraw": False}.get(op.kind, open_cycle)
    return list(zip(starts, starts[1:] + [len(ops)]))


def default_workers(cfg: C.RunConfig) -> int:
    """Processes worth using for ``cfg``: its branches, at most the cores (1 for a reduced
    model, which runs in one)."""
    if cfg.model is not None:
        return 1
    return max(1, min(len(branch_spans(expand(cfg))), os.cpu_count() or 1))


def _child(task: str) -> None:
    """One branch, in a process of its own (``python -c``, so that no caller's script runs
    again, as under multiprocessing's spawn): reads (config, span) from ``task``, runs into
    the folder beside it, prints each finished operation and leaves an exception it raised
    in ``K.error``. Ctrl-C reaches the parent only; the parent stops a branch with SIGTERM,
    which ends it like a KeyboardInterrupt (its run directory closed, its cycles kept)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _interrupt_once)
    task = Path(task)
    cfg, span = pickle.loads(task.read_bytes())

    def progress(frac, text):
        print(text, flush=True)
    try:
        Runner(cfg, task.with_suffix(""), progress, span).run()
    except KeyboardInterrupt:
        sys.exit(130)
    except BaseException as exc:          # noqa: BLE001 (handed to the parent, which raises it)
        try:
            blob = pickle.dumps(exc)
        except Exception:                 # noqa: BLE001 (an exception that does not pickle)
            blob = pickle.dumps(RuntimeError(f"{type(exc).__name__}: {exc}"))
        task.with_suffix(".error").write_bytes(blob)
        sys.exit(1)


def _interrupt_once(signum, frame):
    signal.signal(signum, signal.SIG_IGN)       # a second one must not cut the clean-up
    raise KeyboardInterrupt


class _Merger:
    """The parent's run directory, fed with finished branch folders in order."""

    def __init__(self, cfg, out):
        self.writer = run_writer(cfg, build_network(cfg), out)
        self.snaps = SnapshotWriter(self.writer.dir / "snapshots") if cfg.output.snapshots \
            else None
        self.counts = {k: 0 for k in Runner.COUNTS}
        self.worst, self.curves, self.costs = 0.0, [], {}

    def add(self, d: Path) -> None:
        h5 = d / "results.h5"
        if not h5.is_file():
            return
        w, base = self.writer, self.writer.records
        ser = read_group(h5, "series")
        if len(ser["time"]):
            w.record_many(ser)
        for group, shifted, write in (("cycles", ("first_record", "last_record"), w.cycle),
                                      ("erase", ("record", "since"), w.erase),
                                      ("packing", (), w.packing)):
            rows = read_group(h5, group)
            for i in range(len(next(iter(rows.values())))):
                row = {k: v[i] for k, v in rows.items()}
                for k in shifted:
                    row[k] = row[k] + base
                write(row)
        at = read_attrs(h5)
        for k in Runner.COUNTS:
            self.counts[k] += int(at.get(k, 0))
        self.worst = max(self.worst, float(at.get("worst_residual_over_force_scale", 0.0)))
        self.curves += [(g0, a + base, b + base, qs) for g0, a, b, qs in at.get("loading_curves", [])]
        for step, kind, *v in at.get("step_costs", []):
            c = self.costs.setdefault(step, [kind, 0.0, 0, 0, 0])
            c[1:] = [x + y for x, y in zip(c[1:], v)]
        if self.snaps is not None:
            self.snaps.adopt(d / "snapshots")

    def close(self) -> dict:
        w = self.writer
        obs, records = compression_of(w.series(), self.curves)
        w.set_compression(obs)
        w.close(solver_attrs(self.counts, self.worst, records, self.curves, self.costs))
        return w.summary()


def run_branches(cfg: C.RunConfig, out, progress=None, workers: int = 2,
                 start: tuple[int, ...] | None = None) -> dict:
    """Run ``cfg`` into the run directory ``out`` with its branches in up to ``workers``
    processes (see the module docstring); returns the summary. One branch, one worker or a
    reduced model run in this process. ``start``: the order in which the branches start
    (default: the config's; the longest first keeps the processes busy to the end); they
    are merged in the config's order whatever it is."""
    ops = expand(cfg)
    spans = branch_spans(ops)
    if workers <= 1 or len(spans) == 1 or cfg.model is not None:
        return make_runner(cfg, out, progress).run()
    progress = progress or (lambda frac, text: None)
    merger = _Merger(cfg, out)
    tmp = merger.writer.dir / BRANCHES
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    threads = cfg.solver.threads or max(1, (os.cpu_count() or 1) // workers)
    lines: queues.Queue = queues.Queue()
    waiting = list(start) if start is not None else list(range(len(spans)))
    if sorted(waiting) != list(range(len(spans))):
        raise ValueError(f"start must order the branches 0..{len(spans) - 1}, got {start}")
    running, ended, merged, done_ops = {}, {}, 0, 0
    try:
        # a kill of the parent must stop and merge the branches too
        previous = signal.signal(signal.SIGTERM, _interrupt_once)
    except ValueError:              # not the main thread: no handler, as for a plain run
        previous = None
    try:
        while merged < len(spans):
            while waiting and len(running) < workers:
                k = waiting.pop(0)
                running[k] = _start(cfg, spans[k], tmp / f"{k}.task", threads, k, lines)
            try:
                k, line = lines.get(timeout=1.0)
            except queues.Empty:
                continue
            if line is not None:
                done_ops += 1
                progress(done_ops / len(ops), line.rstrip("\n"))
                continue
            ended[k] = _outcome(running.pop(k), tmp / f"{k}.task", k, spans[k][0])
            while merged in ended:
                if ended[merged] is not None:
                    raise ended[merged]
                with _signals_held():
                    merger.add(tmp / str(merged))
                    merged += 1
    except BaseException:
        with _signals_held():
            _stop(running)
            while merged < len(spans):      # what the others finished, in order
                merger.add(tmp / str(merged))
                merged += 1
        raise
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
        summary = merger.close()
        if merged == len(spans):        # every branch folder is in the run directory now
            shutil.rmtree(tmp, ignore_errors=True)
    return summary


def _start(cfg, span, task: Path, threads: int, k: int, lines) -> subprocess.Popen:
    """Start branch ``k``; a thread hands each line it prints (a finished operation) to
    ``lines`` as (k, line), and (k, None) when it ends. Its numba thread count is ``threads``:
    more threads than cores make every parallel region wait for a descheduled thread (a test
    that takes 14 s alone took over 10 minutes beside another two-thread process)."""
    task.write_bytes(pickle.dumps((cfg, span)))
    env = {**os.environ, "NUMBA_NUM_THREADS": str(threads)}
    code = f"from spongemem.protocol.branches import _child; _child({str(task)!r})"
    with open(task.with_suffix(".log"), "w") as err:
        p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                             stderr=err, text=True, env=env)

    def read():
        for line in p.stdout:
            lines.put((k, line))
        lines.put((k, None))
    threading.Thread(target=read, daemon=True).start()
    return p


def _outcome(p: subprocess.Popen, task: Path, k: int, op: int):
    """None for a branch that finished, else the exception to raise for it."""
    rc = p.wait()
    if rc == 0:
        return None
    if rc == 130:
        return KeyboardInterrupt()
    if task.with_suffix(".error").is_file():
        return pickle.loads(task.with_suffix(".error").read_bytes())
    log = task.with_suffix(".log").read_text().strip().splitlines()
    return RuntimeError(f"branch {k} (from operation {op}) ended with exit code {rc}"
                        + (f": {log[-1]}" if log else ""))


@contextlib.contextmanager
def _signals_held():
    """Ctrl-C and SIGTERM wait until the block is done: a branch half merged when the
    KeyboardInterrupt came would be merged again from its start."""
    held = {signal.SIGINT, signal.SIGTERM}
    try:
        signal.pthread_sigmask(signal.SIG_BLOCK, held)
    except (AttributeError, ValueError):     # no POSIX signal masks here
        yield
        return
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, held)


def _stop(running: dict) -> None:
    """Stop the running branches (they close their files) and wait for them."""
    for p in running.values():
        if p.poll() is None:
            p.terminate()
    for p in running.values():
        try:
            p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


__all__ = ["branch_spans", "default_workers", "run_branches"]
