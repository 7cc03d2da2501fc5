"""Network geometry and builders (positions in m)."""
from spongemem.network.network import Network
from spongemem.network.builders import honeycomb, reentrant, voronoi, single_rod
from spongemem.network.graph import network_from_graph as from_graph

__all__ = ["Network", "honeycomb", "reentrant", "voronoi", "single_rod", "from_graph"]
