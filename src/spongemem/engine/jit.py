"""The numba options shared by every engine kernel.

``error_model="numpy"``: a float division by zero gives inf or nan instead of raising, so numba
drops the zero test from every division in the inner loops. Valid input never divides by zero
(rods have positive lengths, the pass-through guard stops a run before two centrelines meet,
and the kernels test distances before dividing by them).

``fastmath``: reciprocals and reassociation of sums, but not the no-nan / no-inf assumptions,
so the kernels' nan and inf tests stay exact, and not ``contract`` (fused multiply-add): with
it, the process that compiled a kernel computed other last bits than every later process that
loaded the same kernel from the cache (a run's first execution differed from its repeats; the
positions of a 700-node network differed after 6000 steps, and a chaotic packing amplifies
that). Without it the compiling and the loading processes agree bit for bit (checked with
every kernel compiled fresh, then loaded); it costs about 10 % of the step time. One more
case of the same kind (session 20): with ``reassoc`` LLVM vectorised a plain sum in local
accumulators inside the parallel node pass as loaded from the cache, not as compiled, and
the gravity energy differed in the last bit; sums whose order could so change are kept in
memory order (``kernels._node_totals``) or taken exactly in Python (the kinetic energy), and
``tests/test_branches.py`` compares a run against its branches run in other processes. The
results are deterministic for a given machine and build; they differ from strict IEEE
evaluation by rounding only.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path
import tempfile

import numba
from numba import njit

FASTMATH = frozenset({"arcp", "nsz", "reassoc"})   # no "contract": see above


def cache_dir(src: Path = Path(__file__).parent) -> str:
    """Where the compiled kernels are cached: one folder per version of the engine's sources.

    numba checks only the file a function is defined in, so a kernel that inlines or calls
    code from another engine module (``_chunk`` runs the contact code) would keep the old
    machine code after that module changed. Keyed by a hash of every engine source, a
    change anywhere recompiles everything. Under ``$NUMBA_CACHE_DIR`` if set, else the
    user's cache folder (a temporary one if that is not writable)."""
    h = hashlib.sha1()
    for p in sorted(Path(src).glob("*.py")):
        h.update(p.name.encode())
        h.update(p.read_bytes())
    home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(home, "spongemem", "numba")
    out = os.path.join(base, h.hexdigest()[:16])
    try:
        os.makedirs(out, exist_ok=True)
        if not os.access(out, os.W_OK):
            raise OSError(out)
    except OSError:
        out = os.path.join(tempfile.gettempdir(), "spongemem-numba", h.hexdigest()[:16])
    return out


CACHE_DIR = cache_dir()


def kernel(fn=None, **options):
    """``numba.njit`` with the engine's options (cached in :data:`CACHE_DIR`, numpy error
    model, fastmath); ``options`` are passed on (``parallel=True``, ``inline="always"``)."""
    if fn is None:
        return lambda f: kernel(f, **options)
    opts = {"cache": True, "error_model": "numpy", "fastmath": set(FASTMATH), **options}
    # numba takes the cache folder when the dispatcher is made; set it for ours only
    saved = numba.config.CACHE_DIR
    numba.config.CACHE_DIR = CACHE_DIR
    try:
        return njit(**opts)(fn)
    finally:
        numba.config.CACHE_DIR = saved
