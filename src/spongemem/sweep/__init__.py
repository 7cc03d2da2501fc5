"""Parameter sweeps on Dask: grids of configs run as tasks, gathered into a table and the
memory phase diagram (``spongemem sweep``)."""
from spongemem.sweep.grid import Axis, Point, build_points, parse_axis

__all__ = ["Axis", "Point", "build_points", "parse_axis"]
