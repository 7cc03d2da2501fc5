"""The numba options shared by every engine kernel.

``error_model="numpy"``: a float division by zero gives inf or nan instead of raising, so numba
drops the zero test from every division in the inner loops. Valid input never divides by zero
(rods have positive lengths, the pass-through guard stops a run before two centrelines meet,
and the kernels test distances before dividing by them).

``fastmath``: fused multiply-add, reciprocals and reassociation of sums, but not the
no-nan / no-inf assumptions, so the kernels' nan and inf tests stay exact. The results are
deterministic for a given machine and build, as any compiled code is; they differ from strict
IEEE evaluation by rounding only.
"""
from __future__ import annotations

from numba import njit

FASTMATH = frozenset({"contract", "arcp", "nsz", "reassoc"})


def kernel(fn=None, **options):
    """``numba.njit`` with the engine's options (cached, numpy error model, fastmath);
    ``options`` are passed on (``parallel=True``, ``inline="always"``)."""
    opts = {"cache": True, "error_model": "numpy", "fastmath": set(FASTMATH), **options}
    return njit(**opts) if fn is None else njit(**opts)(fn)
