"""The mechanics engine: state, forces, contact, bodies and solvers."""
import os

# The force passes synchronise threads twice per step. OpenMP's unbounded active spin-wait
# makes a thread that finds its core taken by another process stall every step (on a shared
# 2-core machine two threads ran 8x slower than one). Purely passive waiting puts every
# thread to sleep between the passes, and waking it on this KVM machine took as long as the
# pass itself: 2 threads ran at 0.9x one. A bounded spin of 1e5 iterations (tens of us)
# bridges the gap between passes: 1.8x on 2 free cores, but 0.5x when another process holds
# a core (then use solver.threads = 1, as sweeps do, or GOMP_SPINCOUNT=0). Set before numba
# starts its OpenMP pool; explicit user settings win.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
os.environ.setdefault("GOMP_SPINCOUNT", "100000")
from spongemem.engine.bodies import Contact, Floor, Indenter, Plate  # noqa: E402
from spongemem.engine.simulation import RelaxResult, Simulation  # noqa: E402

__all__ = ["Contact", "Floor", "Indenter", "Plate", "RelaxResult", "Simulation"]
