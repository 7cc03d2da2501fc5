"""The independent branches of a run, in parallel processes.

A ``reset`` step starts the simulation again from the pristine network, so the operations
from one reset to the next do not depend on those before it: only the settings of earlier
``solver`` and ``friction`` steps carry over (the runner replays them) and the cycle
numbering goes on. With ``workers > 1`` the branches run in up to ``workers`` worker
processes, each taking the next branch when it has finished one (so that the imports and
the kernels' cache loads are paid once per worker: five branches in five processes spent
about 1.8 s each starting), each branch a
:class:`~spongemem.protocol.runner.Runner` with a ``span``, into a folder under
``RUN/branches/``, and the parent merges the branches into the run directory in order, each
as soon as it and every branch before it have finished: series, cycles, erase and packing
rows with their record numbers shifted, snapshots renumbered, solver statistics summed.
The merged run directory is the sequential one, array for array (tested); only the wall
times in ``step_costs`` differ. An interrupted or failed run keeps every branch that
finished and the finished cycles of the others.

Each worker runs on ``solver.threads`` numba threads, by default the cores divided
by the workers (at least one), so that the processes do not take turns on the cores. A
network of fewer than 2 x ``Simulation.NODES_PER_CHUNK`` nodes (the demo's 537) runs in one
chunk, whose numbers do not depend on the thread count; a larger one is the sequential run
with the same ``solver.threads``.
"""
from __future__ import annotations

import contextlib
import itertools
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
    """Operation ranges [lo, hi) of the branches: a new one at every reset (a reset cannot
    fall inside a cycle: :func:`~spongemem.protocol.steps.check_ops`)."""
    starts = [0] + [q for q, op in enumerate(ops) if op.kind == "reset" and q > 0]
    return list(zip(starts, starts[1:] + [len(ops)]))


def default_workers(*cfgs: C.RunConfig) -> int:
    """Processes worth using for the configs ``cfgs`` run in one pool (:func:`run_many`):
    their branches, at most the cores (1 for a reduced model, which runs in one)."""
    if any(cfg.model is not None for cfg in cfgs):
        return 1
    branches = sum(len(branch_spans(expand(cfg))) for cfg in cfgs)
    return max(1, min(branches, os.cpu_count() or 1))


END = "\x00end "      # a worker's line after each task: END + exit status (0, 1, 130)
_WORKER_IDS = itertools.count(1)


def _worker() -> None:
    """Branch worker, a process of its own (``python -c``, so that no caller's script runs
    again, as under multiprocessing's spawn): reads task files from stdin, one per line, and
    for each runs the branch (config, span) it holds into the folder beside it, printing each
    finished operation, then ``END`` and its status: 0 done, 1 failed (the exception in
    ``K.error``), 130 interrupted (then it exits). One worker runs branch after branch, so
    the imports and the kernels' cache loads are paid once per worker, not per branch.
    Ctrl-C reaches the parent only; the parent stops a branch with SIGTERM, which ends it
    like a KeyboardInterrupt (its run directory closed, its cycles kept)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for line in sys.stdin:
        signal.signal(signal.SIGTERM, _interrupt_once)
        code = _run_task(Path(line.strip()))
        print(f"{END}{code}", flush=True)
        if code == 130:
            sys.exit(130)


def _run_task(task: Path) -> int:
    cfg, span = pickle.loads(task.read_bytes())

    def progress(frac, text):
        print(text, flush=True)
    try:
        Runner(cfg, task.with_suffix(""), progress, span).run()
    except KeyboardInterrupt:
        return 130
    except BaseException as exc:          # noqa: BLE001 (handed to the parent, which raises it)
        try:
            blob = pickle.dumps(exc)
        except Exception:                 # noqa: BLE001 (an exception that does not pickle)
            blob = pickle.dumps(RuntimeError(f"{type(exc).__name__}: {exc}"))
        task.with_suffix(".error").write_bytes(blob)
        return 1
    return 0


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
    if workers <= 1 or len(branch_spans(ops)) == 1 or cfg.model is not None:
        return make_runner(cfg, out, progress).run()
    order = None if start is None else [(0, k) for k in start]
    return run_many([(cfg, out)], progress, workers, order)[0]


def run_many(runs, progress=None, workers: int = 2,
             start: list[tuple[int, int]] | None = None) -> list[dict]:
    """Run several network configs, ``runs`` = [(config, run directory), ...], their branches
    sharing one pool of ``workers`` processes; returns their summaries. ``start``: the order
    of (run, branch) in which the branches start (default: run by run, each in its config's
    order); each run's branches are merged in its config's order. ``progress`` gets the
    fraction of all the runs' operations done."""
    progress = progress or (lambda frac, text: None)
    ops = [expand(cfg) for cfg, _ in runs]
    spans = [branch_spans(o) for o in ops]
    n_ops = sum(len(o) for o in ops)
    everything = [(j, k) for j, s in enumerate(spans) for k in range(len(s))]
    waiting = list(start) if start is not None else list(everything)
    if sorted(waiting) != everything:
        raise ValueError(f"start must order the branches {everything}, got {start}")
    if any(cfg.model is not None for cfg, _ in runs):
        raise ValueError("run_many runs network configs, not reduced models")
    # the mergers first: a run directory is made before any run's folders go inside it
    mergers = [_Merger(cfg, out) for cfg, out in runs]
    tmps = []
    for m in mergers:
        tmp = m.writer.dir / BRANCHES
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir()
        tmps.append(tmp)
    threads = {j: cfg.solver.threads or max(1, (os.cpu_count() or 1) // workers)
               for j, (cfg, _) in enumerate(runs)}
    lines: queues.Queue = queues.Queue()
    # procs: worker id -> process; running: worker id -> its (run, branch) (ids are not
    # reused, so a late line of a worker that ended cannot be taken for its successor's);
    # meta: worker id -> (its numba threads, its stderr log)
    procs, meta, running, ended, done_ops = {}, {}, {}, {}, 0
    merged = [0] * len(runs)
    try:
        # a kill of the parent must stop and merge the branches too
        previous = signal.signal(signal.SIGTERM, _interrupt_once)
    except ValueError:              # not the main thread: no handler, as for a plain run
        previous = None
    try:
        while merged != [len(s) for s in spans]:
            while waiting and len(running) < workers:
                j, k = waiting.pop(0)
                idle = [w for w in procs if w not in running and meta[w][0] == threads[j]]
                w = idle[0] if idle else _spawn(procs, tmps[j], threads[j], lines)
                meta.setdefault(w, (threads[j], tmps[j] / f"w{w}.log"))
                running[w] = (j, k)
                task = tmps[j] / f"{k}.task"
                task.write_bytes(pickle.dumps((runs[j][0], spans[j][k])))
                procs[w].stdin.write(f"{task}\n")
                procs[w].stdin.flush()
            try:
                w, line = lines.get(timeout=1.0)
            except queues.Empty:
                continue
            if line is not None and not line.startswith(END):
                done_ops += 1
                progress(done_ops / n_ops, line.rstrip("\n"))
                continue
            if w not in running:            # a worker without a branch ended
                continue
            j, k = running.pop(w)
            code = int(line[len(END):]) if line is not None else None
            if code != 0:                   # a failed or stopped worker is not reused
                p = procs.pop(w)
                _close({w: p})
                code = p.returncode if code is None else code
            ended[j, k] = _outcome(code, tmps[j] / f"{k}.task", meta[w][1], k, spans[j][k][0])
            while (j, merged[j]) in ended:
                if ended[j, merged[j]] is not None:
                    raise ended[j, merged[j]]
                with _signals_held():
                    mergers[j].add(tmps[j] / str(merged[j]))
                    merged[j] += 1
    except BaseException:
        with _signals_held():
            _stop(procs, running)
            for j, s in enumerate(spans):   # what the others finished, in order
                while merged[j] < len(s):
                    mergers[j].add(tmps[j] / str(merged[j]))
                    merged[j] += 1
        raise
    finally:
        _close(procs)
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
        summaries = [m.close() for m in mergers]
        for j, s in enumerate(spans):
            if merged[j] == len(s):     # every branch folder is in the run directory now
                shutil.rmtree(tmps[j], ignore_errors=True)
    return summaries


def _spawn(procs: dict, tmp: Path, threads: int, lines) -> int:
    """Start a worker (:func:`_worker`) into ``procs`` under a new id, returned; a thread
    hands each line it prints to ``lines`` as (id, line), and (id, None) when it ends
    (stderr goes to ``tmp/w{id}.log``). Its numba thread count is
    ``threads``: more threads than cores make every parallel region wait for a descheduled
    thread (a test that takes 14 s alone took over 10 minutes beside another two-thread
    process)."""
    w = next(_WORKER_IDS)
    env = {**os.environ, "NUMBA_NUM_THREADS": str(threads)}
    code = "from spongemem.protocol.branches import _worker; _worker()"
    with open(tmp / f"w{w}.log", "w") as err:
        p = procs[w] = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE,
                                        stdout=subprocess.PIPE, stderr=err, text=True, env=env)

    def read():
        for line in p.stdout:
            lines.put((w, line))
        lines.put((w, None))
    threading.Thread(target=read, daemon=True).start()
    return w


def _outcome(code: int, task: Path, log: Path, k: int, op: int):
    """None for a branch that finished (status ``code``), else the exception to raise."""
    if code == 0:
        return None
    if code == 130:
        return KeyboardInterrupt()
    if task.with_suffix(".error").is_file():
        return pickle.loads(task.with_suffix(".error").read_bytes())
    lines = log.read_text().strip().splitlines() if log.is_file() else []
    return RuntimeError(f"branch {k} (from operation {op}) ended with exit code {code}"
                        + (f": {lines[-1]}" if lines else ""))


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


def _stop(procs: dict, running: dict) -> None:
    """Stop the workers running a branch (they close its files) and wait for them."""
    busy = [procs[w] for w in running if w in procs]
    for p in busy:
        if p.poll() is None:
            p.terminate()
    _reap(busy)


def _close(procs: dict) -> None:
    """End the workers: no more tasks (an idle one exits when its stdin closes)."""
    for p in procs.values():
        with contextlib.suppress(OSError, ValueError):
            p.stdin.close()
    _reap(procs.values())


def _reap(ps) -> None:
    """Wait for the processes ``ps`` to end, killing any that take over 30 s."""
    for p in ps:
        try:
            p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


__all__ = ["branch_spans", "default_workers", "run_branches", "run_many"]
