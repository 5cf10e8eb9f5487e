"""The two-dimensional (r, theta) model: fingering and phase-field fracture (docs/plane_model.md).

Modules: :mod:`.grid` (the polar staggered grid), :mod:`.mechanics` (plane-strain Biot
elasticity, stress-divergence finite volumes), :mod:`.flow` (sub-problem 1: p, u, P_inj),
:mod:`.transport` (sub-problem 2: implicit upwind water transport with dispersion),
:mod:`.damage` (Wu's phase-field cohesive zone model), :mod:`.heterogeneity` (the random k0
field), :mod:`.stepper` (one split step), :mod:`.run` (a short time loop with the radial
model's rules), :mod:`.results` and :mod:`.metrics` (run.nc, pattern metrics); the figures are
:mod:`photoporo.plotting.plane_figures`.
"""
