"""Closed-form and semi-analytic reference solutions that verify the model.

- :mod:`.steady`: the drained pressurised cylinder and steady radial flow (closed forms).
- :mod:`.transient`: single-phase transient poroelastic injection (Laplace transform, Talbot).
- :mod:`.buckley_leverett`: radial Buckley-Leverett displacement (Welge construction).
- :mod:`.finite_strain`: finite-strain Lame annulus and steady injection (solve_bvp), uniaxial
  fluid-driven compression (quadrature).

Derivations are in docs/verification_exact.md. Used by tests, examples, the photoelastic
calibration and the synthetic experiment generator; the model itself never imports them.
"""

from .finite_strain import drained_annulus, fluid_driven_compression, steady_injection
from .steady import (
    CylinderSolution,
    pressurised_cylinder,
    steady_radial_displacement,
    steady_radial_injection_pressure,
    steady_radial_pressure,
)

__all__ = [
    "drained_annulus",
    "fluid_driven_compression",
    "steady_injection",
    "CylinderSolution",
    "pressurised_cylinder",
    "steady_radial_displacement",
    "steady_radial_injection_pressure",
    "steady_radial_pressure",
]
