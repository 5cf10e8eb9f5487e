"""Closed forms: the drained pressurised cylinder (Lame) and steady single-phase radial flow.

All functions take SI units and numpy arrays of radius ``r`` [m]. The cylinder is the classical
linear elastostatic vessel with a fixed outer wall (paper Appendix; Anand & Govindjee 2020); the
steady flow is Darcy flow in an annulus with p(R) = 0. Derivations: docs/verification_exact.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..constitutive import delta_sigma_eff, lame


@dataclass(frozen=True)
class CylinderSolution:
    """Fields of the drained pressurised cylinder at the radii asked for (SI units)."""

    r: np.ndarray  # [m]
    u_r: np.ndarray  # [m]
    eps_rr: np.ndarray  # [-]
    eps_tt: np.ndarray  # [-]
    sigma_rr_eff: np.ndarray  # [Pa]
    sigma_tt_eff: np.ndarray  # [Pa]

    @property
    def eps_kk(self) -> np.ndarray:
        return self.eps_rr + self.eps_tt

    @property
    def delta_sigma_eff(self) -> np.ndarray:
        return delta_sigma_eff(self.sigma_rr_eff, self.sigma_tt_eff)


def pressurised_cylinder(
    r: np.ndarray, *, P: float, r0: float, R: float, K: float, nu: float
) -> CylinderSolution:
    """Drained, plane-strain thick cylinder with inner pressure ``P`` and a fixed outer wall.

    The appendix's calibration case: the skeleton alone carries the load (p = 0 in the pack),
    sigma'_rr(r0) = -P and u_r(R) = 0. With u_r = A r + B / r,

    .. math::
        A = -\\frac{P}{2(\\lambda + G) + 2 G R^2 / r_0^2},\\qquad B = -A R^2,

        \\sigma'_{rr} = 2(\\lambda+G) A - 2 G B / r^2,\\qquad
        \\sigma'_{\\theta\\theta} = 2(\\lambda+G) A + 2 G B / r^2.

    Args:
        r: radii [m], r0 <= r <= R.
        P: inner (injection) pressure [Pa], positive in compression of the inner wall.
        r0: inner radius [m].
        R: outer radius [m].
        K: drained bulk modulus [Pa].
        nu: drained Poisson ratio [-].

    Returns:
        The displacement [m], strains [-] and effective stresses [Pa], tension positive.
    """
    lam, G = lame(K, nu)
    r = np.asarray(r, dtype=float)
    A = -P / (2.0 * (lam + G) + 2.0 * G * R**2 / r0**2)
    B = -A * R**2
    eps_rr = A - B / r**2
    eps_tt = A + B / r**2
    return CylinderSolution(
        r=r,
        u_r=A * r + B / r,
        eps_rr=eps_rr,
        eps_tt=eps_tt,
        sigma_rr_eff=2.0 * (lam + G) * A - 2.0 * G * B / r**2,
        sigma_tt_eff=2.0 * (lam + G) * A + 2.0 * G * B / r**2,
    )


def steady_radial_pressure(r: np.ndarray, *, P: float, r0: float, R: float) -> np.ndarray:
    """Steady single-phase radial pressure p = P ln(R/r) / ln(R/r0) [Pa]."""
    r = np.asarray(r, dtype=float)
    return P * np.log(R / r) / math.log(R / r0)


def steady_radial_injection_pressure(*, Q: float, mobility: float, h: float, r0: float,
                                     R: float) -> float:
    """Injection pressure of steady radial flow P = Q ln(R/r0) / (2 pi h k/eta) [Pa].

    Args:
        Q: flow rate [m^3/s]; mobility: k/eta [m^2/(Pa s)]; h: cell gap [m]; r0, R: radii [m].
    """
    return Q * math.log(R / r0) / (2.0 * math.pi * h * mobility)


def steady_radial_displacement(
    r: np.ndarray, *, P: float, r0: float, R: float, K: float, nu: float, b: float
) -> np.ndarray:
    """Radial displacement [m] driven by the steady pressure P ln(R/r)/ln(R/r0).

    The force balance in radial plane strain makes (lambda + 2G) eps_kk - b p = C uniform in r;
    with eps_kk = (1/r) d(r u)/dr, u(R) = 0 and the total traction sigma_rr(r0) = -P (the fluid
    pressure at the port) the displacement is

    .. math::
        r u(r) = -\\int_r^R \\frac{C + b p(s)}{\\lambda + 2G} s\\,ds,
        \\qquad C = 2 G u(r_0)/r_0 - P.
    """
    lam, G = lame(K, nu)
    H = lam + 2.0 * G
    r = np.asarray(r, dtype=float)
    L = math.log(R / r0)

    def J(x):  # integral_x^R s ln(R/s) ds
        return (R**2 / 4.0) - (x**2 / 2.0 * np.log(R / x) + x**2 / 4.0)

    def I2(x):  # integral_x^R s ds
        return (R**2 - x**2) / 2.0

    # r0 u0 = -(C I2(r0) + b P/L J(r0)) / H and C = 2 G u0 / r0 - P  ->  solve for u0
    a = I2(r0) / H
    c = b * P / L * J(r0) / H
    # r0 u0 = -a (2 G u0 / r0 - P) - c
    u0 = (a * P - c) / (r0 + 2.0 * G * a / r0)
    C = 2.0 * G * u0 / r0 - P
    return -(C * I2(r) + b * P / L * J(r)) / (H * r)
