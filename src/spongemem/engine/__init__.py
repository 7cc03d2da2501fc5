"""The mechanics engine: state, forces, contact, bodies and solvers."""
from spongemem.engine.bodies import Contact, Floor, Indenter, Plate
from spongemem.engine.simulation import RelaxResult, Simulation

__all__ = ["Contact", "Floor", "Indenter", "Plate", "RelaxResult", "Simulation"]
