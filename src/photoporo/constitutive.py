"""Constitutive laws: Corey relative permeabilities, elastic moduli, effective stress.

Effective stresses follow the paper: tension positive, sigma = sigma' - b p I (paper eq. 11).
"""

from __future__ import annotations

import numpy as np


def lame(K: float, nu: float) -> tuple[float, float]:
    """Drained Lame constants (lambda, G) [Pa] from the bulk modulus K [Pa] and Poisson ratio.

    .. math:: \\lambda = \\frac{3K\\nu}{1+\\nu},\\qquad 2G = \\frac{3K(1-2\\nu)}{1+\\nu}

    (paper eq. 12).
    """
    return 3.0 * K * nu / (1.0 + nu), 1.5 * K * (1.0 - 2.0 * nu) / (1.0 + nu)


def corey(x, a: float):
    """The Corey power law of a normalised saturation and its derivative, (k, dk/dx) [-].

    .. math:: k = \\mathrm{clip}(x, 0, 1)^a,\\qquad \\frac{dk}{dx} = a\\,x^{a-1}
              \\text{ for } 0 < x < 1, \\text{ else } 0

    The one definition of the paper's relative permeabilities (eq. 3): the numpy functions
    below and the compiled Newton solve (:mod:`photoporo.model.kernel_numba`, which compiles this
    very function) both call it. It takes an array or, compiled, a float: only ufuncs,
    comparisons and arithmetic. Whole exponents up to 5 (the paper's a_w = 2, a_o = 5) are
    powers by multiplication.

    Args:
        x: normalised saturation [-] (clamped to [0, 1]). a: exponent, >= 1 [-].
    """
    s = np.minimum(np.maximum(x, 0.0), 1.0)
    s2 = s * s
    t = (1.0 if a == 1.0 else s if a == 2.0 else s2 if a == 3.0 else s2 * s if a == 4.0
         else s2 * s2 if a == 5.0 else s ** (a - 1.0))  # s**(a - 1)
    return t * s, ((x > 0.0) & (x < 1.0)) * (a * t)


def relperm_water(S_w, S_wc: float, a_w: float):
    """Corey water relative permeability, clamped to 0 below S_wc and to 1 at S_w = 1.

    .. math:: k_{rw} = \\left(\\frac{S_w - S_{wc}}{1 - S_{wc}}\\right)^{a_w}

    Args:
        S_w: water saturation [-]. S_wc: critical water saturation [-]. a_w: exponent [-].
    """
    return corey((np.asarray(S_w, dtype=float) - S_wc) / (1.0 - S_wc), a_w)[0]


def relperm_oil(S_w, S_ro: float, a_o: float):
    """Corey oil relative permeability, clamped to 0 above S_w = 1 - S_ro.

    .. math:: k_{ro} = \\left(1 - \\frac{S_w}{1 - S_{ro}}\\right)^{a_o}
    """
    return corey(1.0 - np.asarray(S_w, dtype=float) / (1.0 - S_ro), a_o)[0]


def drelperm_water(S_w, S_wc: float, a_w: float):
    """Derivative dk_rw/dS_w [-] of :func:`relperm_water` (0 where clamped)."""
    return corey((np.asarray(S_w, dtype=float) - S_wc) / (1.0 - S_wc), a_w)[1] / (1.0 - S_wc)


def drelperm_oil(S_w, S_ro: float, a_o: float):
    """Derivative dk_ro/dS_w [-] of :func:`relperm_oil` (0 where clamped)."""
    return -corey(1.0 - np.asarray(S_w, dtype=float) / (1.0 - S_ro), a_o)[1] / (1.0 - S_ro)


def effective_stresses(eps_kk, eps_rr, eps_tt, lam: float, G: float):
    """Radial and hoop effective stresses [Pa] of plane-strain linear elasticity (eq. 12).

    .. math:: \\sigma'_{rr} = \\lambda\\epsilon_{kk} + 2G\\epsilon_{rr},\\quad
              \\sigma'_{\\theta\\theta} = \\lambda\\epsilon_{kk} + 2G\\epsilon_{\\theta\\theta}
    """
    return lam * eps_kk + 2.0 * G * eps_rr, lam * eps_kk + 2.0 * G * eps_tt


def delta_sigma_eff(sigma_rr_eff, sigma_tt_eff):
    """Signed principal effective-stress difference [Pa], the paper's convention (eq. 17).

    .. math::
        \\delta\\sigma' = \\sigma'_t - \\sigma'_r \\text{ if } |\\sigma'_t| > |\\sigma'_r|,
        \\quad \\sigma'_r - \\sigma'_t \\text{ otherwise.}

    Positive where the hoop component dominates (circumferential force chains), negative where
    the radial one does.
    """
    s_r = np.asarray(sigma_rr_eff, dtype=float)
    s_t = np.asarray(sigma_tt_eff, dtype=float)
    diff = np.abs(s_t - s_r)
    return np.where(np.abs(s_t) > np.abs(s_r), diff, -diff)


def hoop_stress_at_port(eps_kk_first, p_first, P_inj, lam: float, G: float, b: float):
    r"""Hoop effective stress at the injection port r = r0 [Pa].

    The force balance makes (lambda + 2G) eps_kk - b p uniform in r, so the port's volumetric
    strain follows from the first cell's; the traction condition sigma_rr(r0) = -P_inj gives
    sigma'_rr(r0) = -(1 - b) P_inj, hence

    .. math::
        \epsilon_{kk}(r_0) = \epsilon_{kk,1} + \frac{b (P_{inj} - p_1)}{\lambda + 2G},\qquad
        \sigma'_{\theta\theta}(r_0) = 2(\lambda + G)\,\epsilon_{kk}(r_0) + (1 - b) P_{inj}.

    Args:
        eps_kk_first: volumetric strain of the first cell [-]. p_first: its pressure [Pa].
        P_inj: injection pressure [Pa]. lam, G: Lame constants [Pa]. b: Biot coefficient [-].
    """
    eps0 = eps_kk_first + b * (P_inj - p_first) / (lam + 2.0 * G)
    return 2.0 * (lam + G) * eps0 + (1.0 - b) * P_inj
