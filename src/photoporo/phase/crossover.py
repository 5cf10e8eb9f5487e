"""The fingering-to-fracturing crossover q~*(C) of Fig. 10, and its confidence band.

Equating sigma~'_t,max = A q~^B and sigma~'_c = alpha C + beta gives

.. math::  \\tilde q^*(C) = \\left(\\frac{\\alpha C + \\beta}{A}\\right)^{1/B}.
"""

from __future__ import annotations

import numpy as np

from photoporo.phase.fits import LinearFit, PowerLawFit, _check_confidence, _normal_quantile
from photoporo.phase.laws import (
    PAPER_CROSSOVER_A,
    PAPER_CROSSOVER_B,
    PAPER_CROSSOVER_N,
    PAPER_LINEAR_ALPHA,
    PAPER_LINEAR_BETA,
    PAPER_POWER_A,
    PAPER_POWER_B,
)


def _lin_coeffs(fit_lin) -> tuple[float, float]:
    if isinstance(fit_lin, tuple | list):
        return float(fit_lin[0]), float(fit_lin[1])
    return float(fit_lin.alpha), float(fit_lin.beta)


def _pow_coeffs(fit_pow) -> tuple[float, float]:
    if isinstance(fit_pow, tuple | list):
        return float(fit_pow[0]), float(fit_pow[1])
    return float(fit_pow.A), float(fit_pow.B)


def crossover(C, fit_lin=(PAPER_LINEAR_ALPHA, PAPER_LINEAR_BETA),
              fit_pow=(PAPER_POWER_A, PAPER_POWER_B)):
    """Crossover flow rate from fingering to fracturing.

    .. math::  \\tilde q^*(C) = \\left(\\frac{\\alpha C + \\beta}{A}\\right)^{1/B}

    Obtained by equating sigma~'_t,max = A q~^B (Fig. 9b) and sigma~'_c = alpha C + beta
    (Fig. 9c). Fracturing is predicted for q~ >= q~*(C) (Fig. 10).

    Args:
        C: polymer content [-] (fraction), scalar or array.
        fit_lin: a :class:`LinearFit` or a tuple (alpha, beta); default the paper's.
        fit_pow: a :class:`PowerLawFit` or a tuple (A, B); default the paper's.

    Returns:
        q~* [-]; NaN where alpha C + beta <= 0.
    """
    alpha, beta = _lin_coeffs(fit_lin)
    A, B = _pow_coeffs(fit_pow)
    s = alpha * np.asarray(C, dtype=float) + beta
    with np.errstate(invalid="ignore"):
        out = np.where(s > 0, (np.where(s > 0, s, 1.0) / A) ** (1.0 / B), np.nan)
    return out if out.ndim else float(out)


def crossover_coefficients(fit_lin=(PAPER_LINEAR_ALPHA, PAPER_LINEAR_BETA),
                           fit_pow=(PAPER_POWER_A, PAPER_POWER_B)) -> tuple[float, float, float]:
    """The crossover in the paper's printed form q~* = (a C + b)^n: returns (a, b, n).

    a = alpha / A, b = beta / A, n = 1 / B (paper: 38.67, 0.51, 6.0 -- where 1/0.17 = 5.88).
    """
    alpha, beta = _lin_coeffs(fit_lin)
    A, B = _pow_coeffs(fit_pow)
    return alpha / A, beta / A, 1.0 / B


def paper_crossover(C):
    """The paper's printed crossover q~* = (38.67 C + 0.51)^6.0 (Fig. 10) [-]."""
    return (PAPER_CROSSOVER_A * np.asarray(C, dtype=float) + PAPER_CROSSOVER_B) ** PAPER_CROSSOVER_N


def crossover_interval(C, fit_lin: LinearFit, fit_pow: PowerLawFit, *,
                       confidence: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
    """Confidence band of q~*(C) by the delta method in log space (fits independent).

    log q~* = (log(alpha C + beta) - log A) / B; its variance is J_lin Sigma_lin J_lin^T +
    J_pow Sigma_pow J_pow^T; the band is exp(log q~* -+ z se) with z the normal quantile.

    Returns:
        (low, high) arrays [-].
    """
    _check_confidence(confidence)
    C = np.asarray(C, dtype=float)
    s = fit_lin.alpha * C + fit_lin.beta
    L = np.log(s) - fit_pow.log_A
    B = fit_pow.B
    J_lin = np.stack([C / (B * s), 1.0 / (B * s)], axis=-1)  # d/d(alpha, beta)
    J_pow = np.stack([np.full_like(C, -1.0 / B), -L / B**2], axis=-1)  # d/d(log A, B)
    var = (np.einsum("...i,ij,...j->...", J_lin, fit_lin.cov, J_lin)
           + np.einsum("...i,ij,...j->...", J_pow, fit_pow.cov, J_pow))
    z = _normal_quantile(0.5 + confidence / 2)
    mid = L / B
    se = np.sqrt(var)
    return np.exp(mid - z * se), np.exp(mid + z * se)
