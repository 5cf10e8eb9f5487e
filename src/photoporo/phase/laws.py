"""The paper's fitted laws and constants, and the unit conversions of the experiments.

Coefficients of sigma~'_t,max = A q~^B (Fig. 9b), sigma~'_c = alpha C + beta (Fig. 9c) and the
printed crossover q~* = (a C + b)^n (Fig. 10), with the experiments' oils, rates and particles
(Table 1).
"""

from __future__ import annotations

import numpy as np

PAPER_POWER_A = 0.73
"""Prefactor A of the paper's sigma~'_t,max = A q~^B (Fig. 9b) [-]."""
PAPER_POWER_B = 0.17
"""Exponent B of the paper's sigma~'_t,max = A q~^B (Fig. 9b) [-]."""
PAPER_LINEAR_ALPHA = 28.23
"""Slope alpha of the paper's sigma~'_c = alpha C + beta (Fig. 9c), C as a fraction [-]."""
PAPER_LINEAR_BETA = 0.37
"""Intercept beta of the paper's sigma~'_c = alpha C + beta (Fig. 9c) [-]."""
PAPER_CROSSOVER_A = 38.67
"""The paper's printed crossover q~* = (a C + b)^n (Fig. 10): a [-]."""
PAPER_CROSSOVER_B = 0.51
"""The paper's printed crossover: b [-]."""
PAPER_CROSSOVER_N = 6.0
"""The paper's printed crossover: n [-]. (1/0.17 = 5.88; the paper rounds it to 6.0.)"""

SILICONE_OIL_DENSITY = 971.0
"""Density of the silicone oils [kg/m^3], implied by Table 1 (300 kcSt -> 291.3 Pa s)."""
EXPERIMENT_OIL_KCST = (30.0, 100.0, 300.0)
"""Kinematic viscosities of the experiments' oils [kcSt] (1 kcSt = 1e-3 m^2/s)."""
EXPERIMENT_Q_RANGE_ML_MIN = (5.0, 220.0)
"""Range of the experiments' injection rates [mL/min]."""
PARTICLE_DIAMETER = 2.0e-3
"""Particle diameter d of Table 1 [m] (measured 1.98 mm)."""
TYPICAL_INTERFACIAL_TENSION = 0.035
"""A typical water--silicone-oil interfacial tension [N/m]. Not given by the paper: an
assumption for :func:`capillary_number`; pass the measured value when known."""

REGIMES = ("fingering", "fracturing")


def kcst_to_pa_s(nu_kcst, density_kg_m3: float = SILICONE_OIL_DENSITY):
    """Dynamic viscosity [Pa s] of an oil of kinematic viscosity ``nu_kcst`` [kcSt].

    1 kcSt = 1000 cSt = 1e-3 m^2/s, so eta = 1e-3 nu_kcst rho (300 kcSt -> 291.3 Pa s).
    """
    eta = np.asarray(nu_kcst, dtype=float) * 1.0e-3 * density_kg_m3
    return eta if eta.ndim else float(eta)


EXPERIMENT_ETA_O = tuple(float(kcst_to_pa_s(v)) for v in EXPERIMENT_OIL_KCST)
"""Dynamic viscosities of the experiments' oils [Pa s]: 29.13, 97.1, 291.3."""
