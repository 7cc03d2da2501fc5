"""Rigid bodies with prescribed motion: plates, floor and indenters (positions in m)."""
from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np

from spongemem.errors import require


def _mu(mu, mu_k, name):
    require(math.isfinite(mu) and mu >= 0, f"{name}.mu", f"must be >= 0, got {mu}")
    mk = mu if mu_k is None else mu_k
    require(0 <= mk <= mu, f"{name}.mu_k", f"must be in [0, mu] = [0, {mu}], got {mk}")
    return float(mu), float(mk)


@dataclass
class Contact:
    """Rod-rod contact law.

    Parameters
    ----------
    mu : float
        Static friction coefficient mu_s between rods (>= 0).
    mu_k : float, optional
        Kinetic coefficient, 0 <= mu_k <= mu (default mu).
    stiffness : float
        Normal penalty k_n = stiffness * E * b (N/m) for a rod-rod pair (E the harmonic mean of
        the two rods, b the layer thickness): the compliance of two rod cross-sections pressed
        across their diameter over the layer, of order 1 / (E b) each. Against a rigid body the
        rod alone deforms, k_n = 2 * stiffness * E * b. The default 4 keeps overlaps near 2 % of r
        in a honeycomb compressed to gamma = 0.6 (5 % with 1).
    tangential : float
        k_t / k_n of the Cundall-Strack tangential spring.
    damping : float
        Damping ratio of the normal and tangential contact dashpots.
    guard : float
        The pass-through guard fires when two centrelines come closer than this fraction of
        their contact distance.
    rest_fraction : float
        Two rods' material points repel closer than the smaller of the sum of the radii and
        this fraction of their pristine distance (see
        :func:`~spongemem.engine.contact.rest_distance`), so the network starts stress-free.
        Material that overlaps in the pristine network is the fused crotch of a junction, whose
        stiffness is the junction's bending spring: contact there is a backstop against
        folding through, not a second junction stiffness. The default 0.5: the crotch folded
        to half its width.
    """

    mu: float = 0.5
    mu_k: float | None = None
    stiffness: float = 4.0
    tangential: float = 0.5
    damping: float = 0.1
    guard: float = 0.3
    rest_fraction: float = 0.5

    def __post_init__(self):
        self.mu, self.mu_k = _mu(self.mu, self.mu_k, "contact")
        require(self.stiffness > 0, "contact.stiffness", f"must be > 0, got {self.stiffness}")
        require(0 < self.tangential <= 2, "contact.tangential", f"must be in (0, 2], got {self.tangential}")
        require(0 <= self.damping <= 2, "contact.damping", f"must be in [0, 2], got {self.damping}")
        require(0 < self.guard < 1, "contact.guard", f"must be in (0, 1), got {self.guard}")
        require(0 < self.rest_fraction < 1, "contact.rest_fraction",
                f"must be in (0, 1), got {self.rest_fraction}")


@dataclass
class Body:
    """A rigid body moved along a prescribed path; ``force`` is what the sample exerts on it."""

    mu: float = 0.5
    mu_k: float | None = None
    name: str = "body"
    position: np.ndarray = field(default_factory=lambda: np.zeros(2))
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))
    force: np.ndarray = field(default_factory=lambda: np.zeros(2))

    def __post_init__(self):
        self.mu, self.mu_k = _mu(self.mu, self.mu_k, self.name)
        self.position = np.asarray(self.position, float).copy()
        self.velocity = np.asarray(self.velocity, float).copy()
        self.force = np.zeros(2)


class Plate(Body):
    """Vertical plate at x = ``position[0]`` (m) facing +x (``side='left'``) or -x (right)."""

    def __init__(self, x: float, side: str, mu: float = 0.5, mu_k: float | None = None):
        require(side in ("left", "right"), "plate.side", f"must be 'left' or 'right', got {side!r}")
        super().__init__(mu=mu, mu_k=mu_k, name=f"{side}_plate", position=np.array([x, 0.0]))
        self.side = side

    @property
    def normal(self):
        return np.array([1.0, 0.0]) if self.side == "left" else np.array([-1.0, 0.0])

    @property
    def x(self) -> float:
        return float(self.position[0])

    @property
    def normal_force(self) -> float:
        """Compressive force of the sample on the plate in N (positive when pushed outward)."""
        return float(-self.force @ self.normal)

    @property
    def tangential_force(self) -> float:
        return float(self.force[1])


class Floor(Body):
    """The floor, y = 0, facing up."""

    def __init__(self, mu: float = 0.5, mu_k: float | None = None):
        super().__init__(mu=mu, mu_k=mu_k, name="floor")
        self.normal = np.array([0.0, 1.0])

    @property
    def normal_force(self) -> float:
        return float(-self.force[1])


class Indenter(Body):
    """An indenter coming down from above.

    ``shape='round'``: a cylinder of ``diameter`` (m) whose lowest point is at ``tip``
    (x, y); ``shape='flat'``: a flat punch of ``width`` (m) whose bottom face centre is at
    ``tip``. ``force`` is the force of the sample on it; ``F_ind`` (vertical, positive when the
    sample pushes the indenter up) follows the conventions.
    """

    def __init__(self, x: float, y: float, *, shape: str = "round", diameter: float | None = None,
                 width: float | None = None, height: float | None = None, mu: float = 0.5,
                 mu_k: float | None = None, name: str = "indenter"):
        require(shape in ("round", "flat"), f"{name}.shape", f"must be 'round' or 'flat', got {shape!r}")
        size = diameter if shape == "round" else width
        key = "diameter" if shape == "round" else "width"
        require(size is not None and math.isfinite(size) and size > 0, f"{name}.{key}",
                f"must be > 0 m, got {size}")
        super().__init__(mu=mu, mu_k=mu_k, name=name, position=np.array([x, y], float))
        self.shape = shape
        self.size = float(size)
        self.height = float(height if height is not None else 10 * size)

    @property
    def tip(self) -> np.ndarray:
        """Lowest point of the indenter (m)."""
        return self.position.copy()

    @property
    def F_ind(self) -> float:
        return float(self.force[1])

    def row(self) -> np.ndarray:
        """Kernel row (type, cx, cy, size, height, dux, duy, vx, vy)."""
        if self.shape == "round":
            R = 0.5 * self.size
            return np.array([0.0, self.position[0], self.position[1] + R, R, 0.0, 0, 0,
                             *self.velocity])
        return np.array([1.0, self.position[0], self.position[1], 0.5 * self.size, self.height,
                         0, 0, *self.velocity])
