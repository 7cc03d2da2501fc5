"""spongemem: frictional soft-rod networks and their mechanical memory.

All public quantities are SI: m, N, Pa, J, s (see ``shared/CONVENTIONS.md``).
"""

__version__ = "0.1.0"

from spongemem.errors import InputError, PassThroughError  # noqa: E402
from spongemem.material import Material  # noqa: E402
from spongemem.network import Network, honeycomb, reentrant, voronoi, single_rod  # noqa: E402

__all__ = ["InputError", "PassThroughError", "Material", "Network", "honeycomb", "reentrant", "voronoi",
           "single_rod", "__version__"]


def __getattr__(name):
    # The engine pulls in numba; import it lazily so `spongemem --help` stays fast.
    if name in ("Simulation", "Plate", "Floor", "Indenter", "Contact"):
        from spongemem import engine
        return getattr(engine, name)
    raise AttributeError(name)
