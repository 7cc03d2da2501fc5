"""Run the points of a sweep as Dask tasks, each into its own run directory, resumably.

Layout of a sweep directory ``DIR``::

    DIR/sweep.json            manifest: grid, seeds, status (and error) of every point
    DIR/table.csv             per-cycle observables of every finished point
    DIR/plots/                phase diagram and friction figures (PNG + PDF)
    DIR/points/<id>/          a normal run directory (results.h5, summary.json, plots/,
                              report.md) plus point.json (the point's parameters and config)
                              and ``done``, written atomically last

A point counts as finished when its ``done`` marker holds the hash of the point's config; a
re-run skips it. Anything else in ``points/<id>/`` (a point that was running when the sweep
was killed, a failed point, one run with another config) is removed and run again.

The same code runs on a :class:`~dask.distributed.LocalCluster` (default: one single-threaded
worker process per core) or on any cluster reached through ``scheduler`` (e.g. a SLURM
cluster of dask-jobqueue); the workers must import spongemem and see ``DIR``.
"""
from __future__ import annotations

import json
import logging
import os
import platform
import shutil
import time
import traceback
import warnings
from datetime import datetime, timezone
from pathlib import Path

from spongemem import __version__
from spongemem.errors import InputError
from spongemem.results.rundir import write_json_atomic
from spongemem.sweep.grid import Axis, Point, config_hash

DONE = "done"
POINT_FILE = "point.json"
MANIFEST = "sweep.json"


def cores() -> int:
    """CPU cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def point_dir(out, pid: str) -> Path:
    return Path(out) / "points" / pid


def is_complete(directory, chash: str) -> bool:
    """Whether ``directory`` holds a finished run of the config with hash ``chash``."""
    d = Path(directory)
    try:
        marker = json.loads((d / DONE).read_text())
    except (OSError, ValueError):
        return False
    return marker.get("config_hash") == chash and (d / "summary.json").is_file()


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def run_point(task: dict) -> dict:
    """Run one point into its run directory (on a Dask worker). Never raises for a failing
    point: returns ``{"id", "status": "done"|"failed", "error", "elapsed_s", ...}``.

    ``task``: ``id``, ``dir`` (absolute), ``params``, ``seed``, ``config`` (validated dict),
    ``hash``, ``plots`` (draw the run's figures and report).
    """
    from spongemem.protocol.config import parse_config
    from spongemem.protocol.runner import run_config

    d = Path(task["dir"])
    if d.exists():
        shutil.rmtree(d)
    d.mkdir(parents=True)
    write_json_atomic(d / POINT_FILE, {k: task[k] for k in ("id", "params", "seed", "hash",
                                                            "config")})
    t0 = time.perf_counter()
    base = {"id": task["id"], "host": platform.node(), "pid": os.getpid()}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            cfg = parse_config(task["config"])
            run_config(cfg, d)
            if task.get("plots", True):
                from spongemem.plots.figures import plot_run
                from spongemem.results.report import write_report
                from spongemem.results.rundir import load_run
                run = load_run(d)
                write_report(run, plot_run(run))
        except Exception as exc:  # noqa: BLE001 - a failing point is reported, not raised
            err = str(exc) if isinstance(exc, InputError) else f"{type(exc).__name__}: {exc}"
            tb = traceback.format_exc()
            (d / "error.txt").write_text(tb)
            return {**base, "status": "failed", "error": err, "traceback": tb,
                    "elapsed_s": time.perf_counter() - t0}
    msgs = sorted({f"{w.category.__name__}: {w.message}" for w in caught})
    elapsed = time.perf_counter() - t0
    write_json_atomic(d / DONE, {"config_hash": task["hash"], "elapsed_s": elapsed,
                                 "finished": _now(), "version": __version__, "warnings": msgs,
                                 **base})
    return {**base, "status": "done", "error": None, "elapsed_s": elapsed, "warnings": msgs}


class _Manifest:
    """``sweep.json``, rewritten atomically (at most once a second while points finish)."""

    def __init__(self, out: Path, axes: list[Axis], points: list[Point], info: dict):
        self.path = out / MANIFEST
        self.info = info
        self.axes = axes
        self.seeds = sorted({p.seed for p in points})
        self.points = {p.id: {"id": p.id, "params": p.params, "seed": p.seed,
                              "dir": f"points/{p.id}", "config_hash": p.hash,
                              "status": "pending", "reused": False, "error": None,
                              "elapsed_s": None} for p in points}
        self._last = 0.0

    def set(self, pid: str, **kw) -> None:
        self.points[pid].update(kw)

    def data(self) -> dict:
        st = [p["status"] for p in self.points.values()]
        return {"version": __version__, **self.info,
                "grid": [{"name": a.name, "option": a.spec, "values": a.values,
                          "sets": [_path(t) for t in a.paths] if a.kind != "mu" else
                          ["contact.mu", "contact.mu_k (same ratio, if set)"]}
                         for a in self.axes],
                "seeds": self.seeds,
                "counts": {s: st.count(s) for s in ("done", "failed", "pending")},
                "points": list(self.points.values())}

    def write(self, force: bool = True) -> None:
        now = time.monotonic()
        if force or now - self._last > 1.0:
            write_json_atomic(self.path, self.data())
            self._last = now


def _path(tokens) -> str:
    from spongemem.sweep.grid import _fmt_path
    return _fmt_path(tokens)


def check_cluster(scheduler: str | None, workers: int | None) -> None:
    """Raise :class:`InputError` for ``--workers`` with ``--scheduler`` or below 1."""
    if scheduler and workers:
        raise InputError("--workers", "sets the size of the local cluster; not with --scheduler")
    if workers is not None and workers < 1:
        raise InputError("--workers", f"must be >= 1, got {workers}")


def connect(scheduler: str | None, workers: int | None):
    """A Dask client: to ``scheduler`` if given, else to a new LocalCluster of ``workers``
    (default: all cores) single-threaded worker processes. Returns ``(client, cluster)``."""
    from dask.distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler, timeout="10s"), None
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError("--scheduler", f"cannot connect to {scheduler} ({exc})") from None
    n = workers or cores()
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=":0", silence_logs=logging.ERROR,
                           preload=["spongemem.sweep._worker"])
    return Client(cluster), cluster


def run_sweep(axes: list[Axis], points: list[Point], out, *, info: dict | None = None,
              scheduler: str | None = None, workers: int | None = None,
              point_plots: bool = True, progress=None) -> dict:
    """Run every unfinished point of the sweep on Dask; returns the manifest (also written
    to ``out/sweep.json``).

    Parameters
    ----------
    axes, points : from :func:`~spongemem.sweep.grid.build_points`.
    out : sweep directory (created).
    info : extra manifest entries (e.g. the config path and hash).
    scheduler : address of a running Dask scheduler; default a LocalCluster.
    workers : LocalCluster worker processes (default: all cores); not with ``scheduler``.
    point_plots : draw each point's figures and report.
    progress : optional callable(done, failed, total, reused) after every finished point.

    A ``KeyboardInterrupt`` cancels the running points (they are redone next time), writes
    the manifest and propagates.
    """
    check_cluster(scheduler, workers)
    out = Path(out).resolve()
    man = _Manifest(out, axes, points, {"started": _now(), "finished": None, **(info or {})})
    todo = []
    for p in points:
        if is_complete(point_dir(out, p.id), p.hash):
            man.set(p.id, status="done", reused=True)
        else:
            todo.append(p)
    reused = len(points) - len(todo)
    report = progress or (lambda *a: None)
    state = {"done": reused, "failed": 0}
    report(state["done"], 0, len(points), reused)
    client = cluster = None
    futures = {}
    if todo:     # connect before anything is written: a bad --scheduler leaves no directory
        client, cluster = connect(scheduler, workers)
        man.info["cluster"] = {"scheduler": scheduler or "LocalCluster",
                               "workers": len(client.scheduler_info()["workers"])}
    (out / "points").mkdir(parents=True, exist_ok=True)
    try:
        man.write()
        if todo:
            from dask.distributed import as_completed
            tasks = [{"id": p.id, "dir": str(point_dir(out, p.id)), "params": p.params,
                      "seed": p.seed, "config": p.config, "hash": p.hash,
                      "plots": point_plots} for p in todo]
            futs = client.map(run_point, tasks, key=[f"spongemem-point-{p.id}-{p.hash}"
                                                     for p in todo], pure=False)
            futures = dict(zip(futs, todo))
            for fut in as_completed(futs):
                p = futures[fut]
                try:
                    res = fut.result()
                except (KeyboardInterrupt, SystemExit):
                    raise
                except BaseException as exc:  # noqa: BLE001 - the worker died (KilledWorker),
                    # the task was cancelled, the scheduler went away: the point failed
                    res = {"status": "failed", "error": f"{type(exc).__name__}: {exc}",
                           "elapsed_s": None}
                man.set(p.id, status=res["status"], error=res["error"],
                        elapsed_s=res["elapsed_s"], host=res.get("host"))
                state["done" if res["status"] == "done" else "failed"] += 1
                fut.release()
                report(state["done"], state["failed"], len(points), reused)
                man.write(force=False)
    except KeyboardInterrupt:
        for f in futures:
            f.cancel()
        raise
    finally:
        man.info["finished"] = _now()
        man.write()
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    return man.data()


def sweep_info(config_path, cfg) -> dict:
    """Manifest entries about the base config."""
    data = cfg.model_dump(mode="json")
    return {"config_path": str(config_path), "config_hash": config_hash(data), "config": data,
            "reduced_model": cfg.model.kind if cfg.model is not None else None}
