"""Dimensionless groups of the phase diagram: q~, sigma~ and the capillary number Ca*."""

from __future__ import annotations

import math

import numpy as np

from photoporo.parameters import Parameters
from photoporo.phase.laws import PARTICLE_DIAMETER, TYPICAL_INTERFACIAL_TENSION


def q_tilde(eta_o_Pa_s, Q_m3_s, k0_m2: float, M_Pa: float, R_m: float):
    """Dimensionless flow rate.

    .. math::  \\tilde q = \\frac{\\eta_o Q}{2 \\pi k_0 M R}

    Args:
        eta_o_Pa_s: defending-oil viscosity eta_o [Pa s] (scalar or array).
        Q_m3_s: injection rate Q [m^3/s] (scalar or array).
        k0_m2: intrinsic permeability k0 [m^2].
        M_Pa: Biot modulus M [Pa].
        R_m: cell radius R [m].

    Returns:
        q~ [-], same shape as the broadcast inputs. (The paper's section "Phase Diagram".)
    """
    return np.asarray(eta_o_Pa_s, dtype=float) * np.asarray(Q_m3_s, dtype=float) / (
        2.0 * math.pi * k0_m2 * M_Pa * R_m)


def sigma_tilde(stress_Pa, K_Pa: float):
    """Dimensionless stress sigma / K [-] (sigma~'_t,max or sigma~'_c = P_inj^frac / K)."""
    return np.asarray(stress_Pa, dtype=float) / K_Pa


def capillary_number(eta_Pa_s: float, Q_m3_s: float, L_m: float, gamma_N_m: float, h_m: float,
                     d_m: float) -> float:
    """Modified capillary number of Holtzman et al. (2012).

    .. math::  \\mathrm{Ca}^* = \\frac{\\eta Q L}{\\gamma h d^2}

    Args:
        eta_Pa_s: defending-fluid viscosity eta [Pa s].
        Q_m3_s: injection rate Q [m^3/s].
        L_m: system size L [m] (the cell's inner diameter, 10.6 cm = 2 R).
        gamma_N_m: water--oil interfacial tension gamma [N/m].
        h_m: cell gap h [m].
        d_m: particle diameter d [m].

    Returns:
        Ca* [-]. The paper quotes Ca* ~ 10^6 to neglect capillarity (section "Two-Phase
        Poroelastic Continuum Model").
    """
    for name, v in (("eta", eta_Pa_s), ("Q", Q_m3_s), ("L", L_m), ("gamma", gamma_N_m),
                    ("h", h_m), ("d", d_m)):
        if not (isinstance(v, int | float | np.floating | np.integer) and math.isfinite(v)
                and v > 0):
            msg = f"{name} = {v!r} is out of range; valid range is (0, inf)."
            raise ValueError(msg)
    return float(eta_Pa_s * Q_m3_s * L_m / (gamma_N_m * h_m * d_m**2))


def capillary_number_of(params: Parameters, gamma_N_m: float = TYPICAL_INTERFACIAL_TENSION, *,
                        d_m: float = PARTICLE_DIAMETER, L_m: float | None = None) -> float:
    """Ca* of a case, with eta = eta_o, L = 2 R (unless given) and h from ``params`` [-]."""
    return capillary_number(params.eta_o, params.Q, 2.0 * params.R if L_m is None else L_m,
                            gamma_N_m, params.h, d_m)
