"""The mechanics engine: state, forces, contact, bodies and solvers."""
import os

# The force passes synchronise threads twice per step. OpenMP's default active spin-wait makes
# a thread that finds its core taken by another process stall every step (on a shared
# 2-core machine two threads ran 8x slower than one); passive waiting costs microseconds per
# step. Set before numba starts its OpenMP pool; an explicit user setting wins.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
from spongemem.engine.bodies import Contact, Floor, Indenter, Plate  # noqa: E402
from spongemem.engine.simulation import RelaxResult, Simulation  # noqa: E402

__all__ = ["Contact", "Floor", "Indenter", "Plate", "RelaxResult", "Simulation"]
