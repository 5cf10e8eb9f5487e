"""Closed-form and semi-analytic reference solutions that verify the model.

- :mod:`.steady`: the drained pressurised cylinder and steady radial flow (closed forms).
- :mod:`.transient`: single-phase transient poroelastic injection (Laplace transform, Talbot).
- :mod:`.buckley_leverett`: radial Buckley-Leverett displacement (Welge construction).
- :mod:`.finite_strain`: finite-strain Lame annulus and steady injection (solve_bvp), uniaxial
  fluid-driven compression (quadrature).
- :mod:`.michell`: the clamped plane-strain annulus with inner traction p0 + p_n cos(n theta)
  (Lame plus one Michell mode), the reference of the two-dimensional mechanics.
- :mod:`.radial_stability`: the growth rate of an angular mode of a sharp radial displacement
  front in a bounded annulus (Paterson 1981 in the unbounded limit), the reference of fingering.
- :mod:`.phase_field_1d`: homogeneous uniaxial tension of a phase-field bar (Wu's PF-CZM with
  linear softening, AT1, AT2), the reference of the damage law's peak stress.

Derivations are in docs/verification_exact.md. Used by tests, examples, the photoelastic
calibration and the synthetic experiment generator; the model itself never imports them.
"""

from .finite_strain import drained_annulus, fluid_driven_compression, steady_injection
from .michell import lame_annulus, lame_onset_pressure, michell_annulus, michell_mode
from .phase_field_1d import homogeneous_response, peak_stress
from .radial_stability import amplitude_ratio, front_radius, front_speed, growth_rate
from .steady import (
    CylinderSolution,
    pressurised_cylinder,
    steady_radial_displacement,
    steady_radial_injection_pressure,
    steady_radial_pressure,
)

__all__ = [
    "amplitude_ratio",
    "front_radius",
    "front_speed",
    "growth_rate",
    "homogeneous_response",
    "peak_stress",
    "lame_annulus",
    "lame_onset_pressure",
    "michell_annulus",
    "michell_mode",
    "drained_annulus",
    "fluid_driven_compression",
    "steady_injection",
    "CylinderSolution",
    "pressurised_cylinder",
    "steady_radial_displacement",
    "steady_radial_injection_pressure",
    "steady_radial_pressure",
]
