"""Dask worker preload of the sweep's local cluster: a Ctrl-C reaches the sweep, which shuts
the cluster down (and writes its manifest), instead of each worker process, which would print
a traceback apiece. Finished points are on disk either way."""
import signal
import threading


def dask_setup(worker):  # noqa: ARG001 - the preload hook's signature
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
