"""SYNTHETIC "measured" F-I loops from a reduced model: sensor noise plus a slow drift.

Nothing here is measured data.  The noise model mimics a force sensor read by a multimeter:
white Gaussian noise of ``noise_rel`` (default 2 %) of the force scale ``max |F|`` and a slow
linear zero drift reaching ``drift_rel`` (default 0.5 %) of the force scale at the end of the
record.  Depths are taken as exact (the stages are stepper-driven).  Seeded, reproducible.
"""
from __future__ import annotations

import numpy as np

from spongemem.errors import require


def synthetic_loops(model, depth_path, noise_rel: float = 0.02, drift_rel: float = 0.005,
                    seed: int = 0, reset: bool = True):
    """Synthetic F-I record of ``model`` along ``depth_path`` (m).

    Parameters
    ----------
    model
        Any reduced model with ``force(depth_path, reset)`` (N).
    depth_path : array_like or list of array_like
        Depth history (m); a list means separate P1 runs, each from the erased state.
    noise_rel, drift_rel : float
        Gaussian noise sigma and end-of-record drift, as fractions of ``max |F|``.
    seed : int
        Seed of ``numpy.random.default_rng``.

    Returns
    -------
    depth, force, force_true
        Arrays (m, N, N), concatenated over runs; ``force`` is the synthetic measurement.
    """
    require(noise_rel >= 0, "noise_rel", "must be >= 0")
    runs = depth_path if isinstance(depth_path, (list, tuple)) else [depth_path]
    I = [np.asarray(p, float) for p in runs]
    F_true = [model.force(p, reset=reset) for p in I]
    depth, f_true = np.concatenate(I), np.concatenate(F_true)
    scale = float(np.max(np.abs(f_true))) or 1.0
    rng = np.random.default_rng(seed)
    drift = drift_rel * scale * np.linspace(0.0, 1.0, depth.size)
    force = f_true + noise_rel * scale * rng.standard_normal(depth.size) + drift
    return depth, force, f_true
