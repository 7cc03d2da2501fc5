"""Rod material and circular cross-section (SI units)."""
from __future__ import annotations

from dataclasses import dataclass
import math

from spongemem.errors import require


@dataclass(frozen=True)
class Material:
    """Isotropic hyperelastic rod material.

    Parameters
    ----------
    E : float
        Young's modulus in Pa (> 0). Polyurethane sponge struts: about 1-10 MPa.
    nu : float
        Poisson's ratio, in (-1, 0.5].
    rho : float
        Density in kg/m^3 (> 0); polyurethane about 1200.
    tau : float
        Kelvin-Voigt relaxation time in s (>= 0); 0 is purely elastic.

    Examples
    --------
    >>> m = Material(E=1e6)
    >>> round(m.G / 1e6, 4)
    0.3846
    """

    E: float = 1.0e6
    nu: float = 0.3
    rho: float = 1200.0
    tau: float = 0.0

    def __post_init__(self):
        require(math.isfinite(self.E) and self.E > 0, "E", f"must be > 0 Pa, got {self.E}")
        require(-1.0 < self.nu <= 0.5, "nu", f"must be in (-1, 0.5], got {self.nu}")
        require(math.isfinite(self.rho) and self.rho > 0, "rho", f"must be > 0 kg/m^3, got {self.rho}")
        require(math.isfinite(self.tau) and self.tau >= 0, "tau", f"must be >= 0 s, got {self.tau}")

    @property
    def G(self) -> float:
        """Shear modulus E / (2 (1 + nu)) in Pa."""
        return self.E / (2.0 * (1.0 + self.nu))


def section(r: float) -> tuple[float, float, float]:
    """Area (m^2), second moment I (m^4) and polar moment J (m^4) of a circle of radius r (m)."""
    return math.pi * r * r, math.pi * r**4 / 4.0, math.pi * r**4 / 2.0
