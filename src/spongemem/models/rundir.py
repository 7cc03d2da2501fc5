"""Run a reduced model through P1 or P2 cycles and write the same run directory as a
simulation, so that ``spongemem plot``, ``spongemem fit`` and the report work unchanged.

What a reduced model has no notion of (surface profiles, energies, contact counts, D) is
NaN; I_d (surface) is the model's residual depth under the indenter after each withdrawal.
"""
from __future__ import annotations

import numpy as np

from spongemem.analysis.observables import cycle_observables
from spongemem.models.paths import cycle
from spongemem.results.rundir import PHASES, RunWriter, indenter_cycle, indenter_series

INDENTER = "indenter"


def write_model_run(model, I_c_list, step: float, out, *, protocol: str = "P2",
                    gamma: float = float("nan"), mu: float = float("nan"),
                    name: str | None = None) -> dict:
    """Drive ``model`` along P2 (no erase) or P1 (erase before every cycle) to the depths
    ``I_c_list`` (m), sampled every ``step`` (m), and write the run directory ``out``.
    Time is the sample index times 1 s (a reduced model is rate-free). Returns the summary."""
    if protocol not in ("P1", "P2"):
        raise ValueError("protocol must be 'P1' or 'P2'")
    cfg = {"name": name or f"{type(model).__name__} {protocol}", "model": type(model).__name__,
           "params": {k: (float(v) if np.ndim(v) == 0 else np.asarray(v).tolist())
                      for k, v in model.params.items()},
           "indenters": [{"name": INDENTER}], "protocol": protocol,
           "I_c": [float(v) for v in I_c_list], "step": step}
    w = RunWriter(out, cfg, [INDENTER], np.array([np.nan]), attrs={"reduced_model": cfg["model"]})
    t = 0
    model.reset()
    for k, Ic in enumerate(I_c_list):
        path = np.concatenate([[0.0], cycle(float(Ic), step)])
        F = model.force(path, reset=(protocol == "P1"))
        first = w.records
        n = len(path)
        kmax = int(np.argmax(path))
        phase = np.where(np.arange(n) <= kmax, PHASES.index("load"), PHASES.index("unload"))
        w.record_many(indenter_series(t + np.arange(n, dtype=float), gamma, k, phase, path, F,
                                      -path, step=0, tangential=0.0))
        t += n
        ob = cycle_observables(path, F)
        w.cycle(indenter_cycle(index=k, protocol=protocol, indenter=INDENTER, gamma=gamma,
                               mu=mu, **ob, I_d_surface=float(model.surface_depth()),
                               first_record=first, last_record=w.records - 1))
    w.close()
    return w.summary()
