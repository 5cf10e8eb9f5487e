"""Dimensionless groups, fitted laws and the fingering-to-fracturing crossover.

Implements the paper's section "Phase Diagram of Fluid Invasion Patterns in Cohesive Granular
Media" (Figs. 9 and 10). Symbols:

``q~``         dimensionless flow rate eta_o Q / (2 pi k0 M R) [-]
``sigma~'_t``  dimensionless maximum hoop effective stress at the port sigma'_t,max / K [-]
``sigma~'_c``  dimensionless tensile strength P_inj^frac / K [-]
``C``          polymer content, mass of added polyurethane over mass of particles, as a
               *fraction* (0.012 for 1.2 %) -- the paper's laws use the fraction: with C in
               percent, 28.23 C + 0.37 would exceed the hoop stress of every experiment.

The fracturing criterion sigma~'_t,max(q~) >= sigma~'_c(C) with the fitted laws
sigma~'_t,max = A q~^B and sigma~'_c = alpha C + beta gives the crossover

.. math::  \\tilde q^*(C) = \\left(\\frac{\\alpha C + \\beta}{A}\\right)^{1/B}.

Numerical code only: no plotting, no files except :func:`read_pressure_trace` and
:func:`read_experiments`, which read tables.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from scipy import ndimage

from photoporo.parameters import ML_PER_MIN, Parameters


def _stats():
    """scipy.stats, imported on first use (it costs ~0.3 s at import time)."""
    from scipy import stats

    return stats

# ---- the paper's laws --------------------------------------------------------------------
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


# ---- dimensionless groups ----------------------------------------------------------------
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


# ---- fits --------------------------------------------------------------------------------
def _clean_xy(x, y, *, positive: bool, what: str) -> tuple[np.ndarray, np.ndarray]:
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if x.shape != y.shape:
        msg = f"{what}: x and y have different lengths ({x.size} and {y.size})."
        raise ValueError(msg)
    ok = np.isfinite(x) & np.isfinite(y)
    if positive:
        ok &= (x > 0) & (y > 0)
    x, y = x[ok], y[ok]
    if x.size < 3:
        msg = (f"{what}: {x.size} usable points (finite{', positive' if positive else ''}); "
               "valid range is at least 3 points.")
        raise ValueError(msg)
    if np.ptp(x) == 0:
        msg = f"{what}: all x are equal ({x[0]:g}); give at least two distinct x values."
        raise ValueError(msg)
    return x, y


@dataclass(frozen=True)
class _OLS:
    coef: np.ndarray  # [intercept, slope]
    cov: np.ndarray
    dof: int
    residual_std: float
    r_squared: float


def _ols(x: np.ndarray, y: np.ndarray) -> _OLS:
    X = np.column_stack([np.ones_like(x), x])
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    resid = y - X @ coef
    dof = x.size - 2
    s2 = float(resid @ resid) / dof if dof > 0 else math.nan
    cov = s2 * np.linalg.inv(X.T @ X)
    ss_tot = float(((y - y.mean()) ** 2).sum())
    r2 = 1.0 - float(resid @ resid) / ss_tot if ss_tot > 0 else 1.0
    return _OLS(coef=coef, cov=cov, dof=dof, residual_std=math.sqrt(s2), r_squared=r2)


class _FitRecord:
    """JSON round trip shared by the fit results: the covariance as a list, the law as text."""

    LAW = ""

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["cov"] = self.cov.tolist()
        d["law"] = self.LAW
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]):
        d = {k: v for k, v in d.items() if k != "law"}
        d["cov"] = np.asarray(d["cov"], dtype=float)
        for k in d:
            if k.endswith("_ci"):
                d[k] = tuple(d[k])
        return cls(**d)


@dataclass(frozen=True)
class PowerLawFit(_FitRecord):
    """Least-squares fit of y = A x^B in log space: log y = log A + B log x.

    Confidence intervals use Student's t with n - 2 degrees of freedom; the interval of A is
    exp of the interval of log A (so it is not symmetric about A).

    Attributes:
        A, B: prefactor and exponent [-].
        log_A: natural log of A.
        cov: 2x2 covariance of (log A, B).
        A_ci, B_ci: (low, high) confidence intervals at ``confidence``.
        A_stderr, B_stderr: standard errors (of A by the delta method: A * se(log A)).
        n, dof: number of points and degrees of freedom.
        residual_std: standard deviation of the log residuals.
        r_squared: coefficient of determination in log space.
    """

    LAW = "sigma_tilde = A * q_tilde**B"

    A: float
    B: float
    log_A: float
    cov: np.ndarray = field(repr=False)
    A_ci: tuple[float, float]
    B_ci: tuple[float, float]
    A_stderr: float
    B_stderr: float
    n: int
    dof: int
    residual_std: float
    r_squared: float
    confidence: float

    def predict(self, x):
        """A x^B."""
        return self.A * np.asarray(x, dtype=float) ** self.B

    def interval(self, x, *, confidence: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Confidence band of the fitted mean A x^B at ``x`` (t-distribution, log space)."""
        conf = self.confidence if confidence is None else confidence
        lx = np.log(np.asarray(x, dtype=float))
        J = np.stack([np.ones_like(lx), lx], axis=-1)
        se = np.sqrt(np.einsum("...i,ij,...j->...", J, self.cov, J))
        t = _stats().t.ppf(0.5 + conf / 2, self.dof)
        mid = self.log_A + self.B * lx
        return np.exp(mid - t * se), np.exp(mid + t * se)



def fit_power_law(x, y, *, confidence: float = 0.95) -> PowerLawFit:
    """Fit y = A x^B by ordinary least squares of log y on log x.

    .. math::  \\log y_i = \\log A + B \\log x_i + \\epsilon_i

    Non-finite and non-positive points are dropped. Used for Fig. 9b,
    sigma~'_t,max = A q~^B (paper: A = 0.73, B = 0.17).

    Args:
        x: abscissae, e.g. q~ [-].
        y: ordinates, e.g. sigma~'_t,max [-].
        confidence: level of the confidence intervals, in (0, 1).

    Returns:
        :class:`PowerLawFit`.
    """
    _check_confidence(confidence)
    x, y = _clean_xy(x, y, positive=True, what="fit_power_law")
    o = _ols(np.log(x), np.log(y))
    t = _stats().t.ppf(0.5 + confidence / 2, o.dof)
    se = np.sqrt(np.diag(o.cov))
    log_A, B = (float(c) for c in o.coef)
    return PowerLawFit(
        A=math.exp(log_A), B=B, log_A=log_A, cov=o.cov,
        A_ci=(math.exp(log_A - t * se[0]), math.exp(log_A + t * se[0])),
        B_ci=(B - t * se[1], B + t * se[1]),
        A_stderr=math.exp(log_A) * float(se[0]), B_stderr=float(se[1]),
        n=int(x.size), dof=o.dof, residual_std=o.residual_std, r_squared=o.r_squared,
        confidence=confidence)


@dataclass(frozen=True)
class LinearFit(_FitRecord):
    """Least-squares fit of y = alpha C + beta.

    Attributes:
        alpha, beta: slope [1/unit of C] and intercept [-].
        cov: 2x2 covariance of (alpha, beta).
        alpha_ci, beta_ci: (low, high) t-distribution confidence intervals.
        alpha_stderr, beta_stderr: standard errors.
        n, dof, residual_std, r_squared, confidence: as in :class:`PowerLawFit`.
    """

    LAW = "sigma_tilde_c = alpha * C + beta (C as a fraction)"

    alpha: float
    beta: float
    cov: np.ndarray = field(repr=False)
    alpha_ci: tuple[float, float]
    beta_ci: tuple[float, float]
    alpha_stderr: float
    beta_stderr: float
    n: int
    dof: int
    residual_std: float
    r_squared: float
    confidence: float

    def predict(self, C):
        """alpha C + beta."""
        return self.alpha * np.asarray(C, dtype=float) + self.beta



def fit_linear(C, y, *, confidence: float = 0.95) -> LinearFit:
    """Fit y = alpha C + beta by ordinary least squares (Fig. 9c).

    Args:
        C: polymer contents C [-] (fractions, 0.012 for 1.2 %).
        y: dimensionless tensile strengths sigma~'_c = P_inj^frac / K [-].
        confidence: level of the t-distribution confidence intervals.

    Returns:
        :class:`LinearFit` (paper: alpha = 28.23, beta = 0.37).
    """
    _check_confidence(confidence)
    C, y = _clean_xy(C, y, positive=False, what="fit_linear")
    o = _ols(C, y)
    t = _stats().t.ppf(0.5 + confidence / 2, o.dof)
    se = np.sqrt(np.diag(o.cov))
    beta, alpha = (float(c) for c in o.coef)
    cov = o.cov[::-1, ::-1].copy()  # order (alpha, beta)
    return LinearFit(
        alpha=alpha, beta=beta, cov=cov,
        alpha_ci=(alpha - t * se[1], alpha + t * se[1]),
        beta_ci=(beta - t * se[0], beta + t * se[0]),
        alpha_stderr=float(se[1]), beta_stderr=float(se[0]),
        n=int(C.size), dof=o.dof, residual_std=o.residual_std, r_squared=o.r_squared,
        confidence=confidence)


def _check_confidence(confidence: float) -> None:
    if not 0.0 < confidence < 1.0:
        msg = f"confidence = {confidence!r} is out of range; valid range is (0, 1)."
        raise ValueError(msg)


@dataclass(frozen=True)
class CollapseTest:
    """Does sigma~ depend on eta_o and Q only through q~ = eta_o Q / (2 pi k0 M R)?

    Fits log y = c + b_Q log Q + b_eta log eta_o and tests H0: b_Q = b_eta (Student's t).
    If the scaling is right, both exponents equal the single exponent B of the power law in q~.

    Attributes:
        b_Q, b_eta: exponents fitted when Q and when eta_o vary [-].
        b_Q_ci, b_eta_ci: their confidence intervals.
        difference: b_Q - b_eta; difference_stderr its standard error.
        p_value: two-sided p-value of H0: b_Q = b_eta.
        collapses: True when H0 is not rejected at ``1 - confidence``, or when the
            difference is below ``tolerance`` in absolute value (a practical collapse).
        n, dof, confidence, tolerance.
    """

    b_Q: float
    b_eta: float
    b_Q_ci: tuple[float, float]
    b_eta_ci: tuple[float, float]
    difference: float
    difference_stderr: float
    p_value: float
    collapses: bool
    n: int
    dof: int
    confidence: float
    tolerance: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def collapse_test(eta_o_Pa_s, Q_m3_s, y, *, confidence: float = 0.95,
                  tolerance: float = 0.0) -> CollapseTest:
    """Test whether ``y`` collapses on q~ (equal exponents in Q and in eta_o).

    .. math::  \\log y = c + b_Q \\log Q + b_\\eta \\log \\eta_o, \\quad H_0: b_Q = b_\\eta

    Args:
        eta_o_Pa_s: oil viscosities [Pa s]; at least two distinct values.
        Q_m3_s: injection rates [m^3/s]; at least two distinct values.
        y: the response, e.g. sigma~'_t,max [-] (positive).
        confidence: level of the intervals; H0 is rejected when p < 1 - confidence.
        tolerance: also call it a collapse when |b_Q - b_eta| <= tolerance (deterministic
            model output has tiny residuals, so a statistically significant but
            negligible difference may still be a practical collapse).

    Returns:
        :class:`CollapseTest`.
    """
    _check_confidence(confidence)
    eta = np.asarray(eta_o_Pa_s, dtype=float).ravel()
    Q = np.asarray(Q_m3_s, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    ok = np.isfinite(eta) & np.isfinite(Q) & np.isfinite(y) & (eta > 0) & (Q > 0) & (y > 0)
    eta, Q, y = eta[ok], Q[ok], y[ok]
    if np.unique(eta).size < 2 or np.unique(Q).size < 2 or y.size < 4:
        msg = (f"collapse_test: {y.size} usable points with {np.unique(eta).size} distinct eta_o "
               f"and {np.unique(Q).size} distinct Q; valid range is at least 4 points with "
               "two distinct values of each.")
        raise ValueError(msg)
    X = np.column_stack([np.ones_like(y), np.log(Q), np.log(eta)])
    coef, *_ = np.linalg.lstsq(X, np.log(y), rcond=None)
    resid = np.log(y) - X @ coef
    dof = y.size - 3
    s2 = float(resid @ resid) / dof if dof > 0 else math.nan
    cov = s2 * np.linalg.inv(X.T @ X)
    t = _stats().t.ppf(0.5 + confidence / 2, dof)
    se = np.sqrt(np.diag(cov))
    diff = float(coef[1] - coef[2])
    se_diff = math.sqrt(max(float(cov[1, 1] + cov[2, 2] - 2 * cov[1, 2]), 0.0))
    if se_diff > 0:
        p = float(2 * _stats().t.sf(abs(diff) / se_diff, dof))
    else:
        p = 1.0 if diff == 0 else 0.0
    collapses = bool(p >= 1 - confidence or abs(diff) <= tolerance)
    return CollapseTest(
        b_Q=float(coef[1]), b_eta=float(coef[2]),
        b_Q_ci=(float(coef[1] - t * se[1]), float(coef[1] + t * se[1])),
        b_eta_ci=(float(coef[2] - t * se[2]), float(coef[2] + t * se[2])),
        difference=diff, difference_stderr=se_diff, p_value=p, collapses=collapses,
        n=int(y.size), dof=dof, confidence=confidence, tolerance=tolerance)


# ---- crossover ---------------------------------------------------------------------------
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
    z = _stats().norm.ppf(0.5 + confidence / 2)
    mid = L / B
    se = np.sqrt(var)
    return np.exp(mid - z * se), np.exp(mid + z * se)


# ---- pressure traces and fracture onset --------------------------------------------------
def read_pressure_trace(path: str | Path, *, time_column: str = "time_s",
                        pressure_column: str = "pressure_Pa") -> pd.DataFrame:
    """Read an injection-pressure trace from a CSV file.

    Args:
        path: CSV file with a header row.
        time_column: name of the time column [s].
        pressure_column: name of the pressure column [Pa].

    Returns:
        DataFrame with columns ``time_s`` [s] and ``pressure_Pa`` [Pa], sorted by time, with
        rows holding a non-finite value dropped.
    """
    path = Path(path)
    try:
        raw = pd.read_csv(path)
    except FileNotFoundError:
        msg = f"trace = {str(path)!r} does not exist; give the path of a CSV pressure trace."
        raise ValueError(msg) from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        msg = f"trace = {str(path)!r} is not a readable CSV file: {exc}."
        raise ValueError(msg) from None
    for opt, col in (("time_column", time_column), ("pressure_column", pressure_column)):
        if col not in raw.columns:
            msg = (f"{opt} = {col!r} is not a column of {path.name}; valid columns are "
                   f"{', '.join(map(str, raw.columns))}.")
            raise ValueError(msg)
    out = pd.DataFrame({
        "time_s": pd.to_numeric(raw[time_column], errors="coerce"),
        "pressure_Pa": pd.to_numeric(raw[pressure_column], errors="coerce"),
    })
    out = out[np.isfinite(out["time_s"]) & np.isfinite(out["pressure_Pa"])]
    out = out.sort_values("time_s", kind="stable").reset_index(drop=True)
    if len(out) < 5:
        msg = (f"trace = {str(path)!r} has {len(out)} numeric rows; valid range is at least 5 "
               "rows of time and pressure.")
        raise ValueError(msg)
    return out


@dataclass(frozen=True)
class FractureOnset:
    """Fracture onset found in an injection-pressure trace.

    Attributes:
        found: whether a significant peak followed by a drop was found (False for a
            monotonic fingering trace; the other fields are then NaN).
        time_s: time of the onset peak [s].
        pressure_Pa: P_inj^frac, the smoothed pressure at the peak [Pa].
        prominence_Pa: drop from the peak to the higher of the surrounding minima [Pa].
        noise_Pa: estimated standard deviation of the sensor noise [Pa].
        threshold_Pa: prominence a peak needed to count [Pa].
        window_s: length of the smoothing window [s].
    """

    found: bool
    time_s: float
    pressure_Pa: float
    prominence_Pa: float
    noise_Pa: float
    threshold_Pa: float
    window_s: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def smooth_trace(time_s, pressure_Pa, *, window_s: float | None = None,
                 ) -> tuple[np.ndarray, np.ndarray, float, float]:
    """Resample a trace uniformly and smooth it (median filter, then Savitzky--Golay).

    Returns:
        (t [s], smoothed P [Pa], noise std [Pa], window [s]). The noise is 1.4826 x the median
        absolute deviation of the raw-minus-smoothed residual (robust to spikes).
    """
    t = np.asarray(time_s, dtype=float)
    p = np.asarray(pressure_Pa, dtype=float)
    order = np.argsort(t, kind="stable")
    t, p = t[order], p[order]
    t, idx = np.unique(t, return_index=True)
    p = p[idx]
    if t.size < 5:
        msg = f"trace has {t.size} distinct times; valid range is at least 5."
        raise ValueError(msg)
    dt = float(np.median(np.diff(t)))
    n = int(round((t[-1] - t[0]) / dt)) + 1
    tu = t[0] + dt * np.arange(n)
    pu = np.interp(tu, t, p)
    if window_s is None:
        window_s = max(5 * dt, 0.02 * (t[-1] - t[0]))
    if not (math.isfinite(window_s) and window_s > 0):
        msg = f"window_s = {window_s!r} is out of range; valid range is (0, inf) s."
        raise ValueError(msg)
    w = max(5, int(round(window_s / dt)))
    w += 1 - w % 2  # odd number of samples
    if w > n:
        w = n if n % 2 else n - 1
    med = ndimage.median_filter(pu, size=5, mode="nearest")
    from scipy import signal  # imported here: scipy.signal is slow to import

    smooth = signal.savgol_filter(med, window_length=w, polyorder=3, mode="interp")
    resid = pu - smooth
    noise = 1.4826 * float(np.median(np.abs(resid - np.median(resid))))
    return tu, smooth, noise, w * dt


def detect_fracture_onset(time_s, pressure_Pa, *, window_s: float | None = None,
                          min_prominence_Pa: float | None = None, noise_factor: float = 5.0,
                          relative_prominence: float = 0.02,
                          select: str = "first") -> FractureOnset:
    """Find the fracture-onset pressure P_inj^frac: the peak before the drop to the plateau.

    Method (robust to sensor noise and isolated spikes):

    1. resample the trace on a uniform grid (median time step) and smooth it with a 5-point
       median filter (removes spikes) and a cubic Savitzky--Golay filter of ``window_s``
       (default: the larger of 5 samples and 2 % of the record), which keeps the height of a
       peak wider than the window;
    2. estimate the noise sigma_n as 1.4826 MAD of the raw-minus-smoothed residual;
    3. find the peaks of the smoothed trace (:func:`scipy.signal.find_peaks`) whose prominence
       -- the drop to the higher of the minima on either side -- is at least
       max(``noise_factor`` sigma_n, ``relative_prominence`` x the trace's range,
       ``min_prominence_Pa``); noise wiggles on the ramp or the plateau do not qualify;
    4. take the first such peak (``select="first"``: bonds break at the first significant
       drop) or the highest one (``select="highest"``) and report the smoothed pressure there,
       refined by a parabola through the three samples around the peak.

    A trace that rises monotonically to its plateau (fingering) has no qualifying peak:
    ``found`` is False.

    Args:
        time_s: times [s].
        pressure_Pa: injection pressures P_inj [Pa].
        window_s: smoothing window [s].
        min_prominence_Pa: smallest prominence of the onset peak [Pa].
        noise_factor: prominence threshold in units of the noise sigma [-].
        relative_prominence: prominence threshold as a fraction of max(P) - min(P) [-].
        select: "first" or "highest".

    Returns:
        :class:`FractureOnset`. (The paper's section "Phase Diagram", Fig. 9c.)
    """
    if select not in ("first", "highest"):
        msg = f"select = {select!r} is not valid; choose one of first, highest."
        raise ValueError(msg)
    tu, smooth, noise, window = smooth_trace(time_s, pressure_Pa, window_s=window_s)
    span = float(np.ptp(smooth))
    threshold = max(noise_factor * noise, relative_prominence * span, min_prominence_Pa or 0.0)
    if threshold <= 0:
        threshold = np.finfo(float).tiny
    from scipy import signal

    peaks, props = signal.find_peaks(smooth, prominence=threshold)
    nan = math.nan
    if peaks.size == 0:
        return FractureOnset(found=False, time_s=nan, pressure_Pa=nan, prominence_Pa=nan,
                             noise_Pa=noise, threshold_Pa=threshold, window_s=window)
    k = 0 if select == "first" else int(np.argmax(smooth[peaks]))
    i = int(peaks[k])
    t_peak, p_peak = float(tu[i]), float(smooth[i])
    if 0 < i < smooth.size - 1:
        y0, y1, y2 = smooth[i - 1], smooth[i], smooth[i + 1]
        den = y0 - 2 * y1 + y2
        if den < 0:
            delta = 0.5 * (y0 - y2) / den
            t_peak = float(tu[i] + delta * (tu[1] - tu[0]))
            p_peak = float(y1 - 0.25 * (y0 - y2) * delta)
    return FractureOnset(found=True, time_s=t_peak, pressure_Pa=p_peak,
                         prominence_Pa=float(props["prominences"][k]), noise_Pa=noise,
                         threshold_Pa=threshold, window_s=window)


# ---- experiment tables and classification ------------------------------------------------
_ETA_COLUMNS = {"eta_o_Pa_s": 1.0, "eta_o_kcSt": None}
_Q_COLUMNS = {"Q_m3_s": 1.0, "Q_mL_min": ML_PER_MIN}
_C_COLUMNS = {"C": 1.0, "C_fraction": 1.0, "C_percent": 0.01}


def _pick(df: pd.DataFrame, options: dict[str, float | None], what: str, source: str) -> str:
    found = [c for c in options if c in df.columns]
    if len(found) != 1:
        problem = "has none" if not found else f"has several ({', '.join(found)})"
        msg = (f"{source} {problem} of the {what} columns; give exactly one of "
               f"{', '.join(options)} (columns present: {', '.join(map(str, df.columns))}).")
        raise ValueError(msg)
    return found[0]


def _numeric_column(df: pd.DataFrame, col: str, source: str, *, positive: bool) -> np.ndarray:
    v = pd.to_numeric(df[col], errors="coerce").to_numpy(dtype=float)
    bad = ~np.isfinite(v) | ((v <= 0) if positive else (v < 0))
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        rng = "(0, inf)" if positive else "[0, inf)"
        value = df[col].iloc[row]
        value = value.item() if isinstance(value, np.generic) else value
        msg = (f"{col} = {value!r} in row {row + 1} of {source} is out of range; "
               f"valid range is {rng}.")
        raise ValueError(msg)
    return v


def normalise_regime(value: Any) -> str:
    """Map an observed-regime label to ``fingering`` or ``fracturing``."""
    s = str(value).strip().lower().replace("_", " ").replace("-", " ")
    if s in ("fingering", "viscous fingering", "finger", "vf", "0", "no", "false"):
        return "fingering"
    if s in ("fracturing", "fracture", "fractures", "fracturing with leak off", "f", "1", "yes",
             "true"):
        return "fracturing"
    msg = (f"regime = {value!r} is not valid; choose one of fingering, fracturing "
           "(also: viscous fingering, fracture).")
    raise ValueError(msg)


def standardise_experiments(table: pd.DataFrame, *, source: str = "the experiments table",
                            oil_density_kg_m3: float = SILICONE_OIL_DENSITY,
                            require_regime: bool = True) -> pd.DataFrame:
    """Convert a table of experiments to SI columns.

    Accepted input columns (units in the header; exactly one of each group):

    - oil viscosity: ``eta_o_Pa_s`` [Pa s] or ``eta_o_kcSt`` [kcSt, converted with
      ``oil_density_kg_m3``];
    - injection rate: ``Q_m3_s`` [m^3/s] or ``Q_mL_min`` [mL/min];
    - polymer content: ``C`` or ``C_fraction`` [-] (0.012 for 1.2 %) or ``C_percent`` [%];
    - observed regime: ``regime`` (``fingering`` or ``fracturing``), when required.

    Other columns (e.g. ``name``) are kept.

    Returns:
        The table with columns ``eta_o_Pa_s``, ``Q_m3_s``, ``C`` [-] (and ``regime``) added
        or overwritten, marked in ``attrs`` so that standardising it again returns it as is.
    """
    df = table.copy()
    if table.attrs.get("photoporo_standardised"):
        return df
    ce = _pick(df, _ETA_COLUMNS, "oil-viscosity", source)
    cq = _pick(df, _Q_COLUMNS, "flow-rate", source)
    cc = _pick(df, _C_COLUMNS, "polymer-content", source)
    eta = _numeric_column(df, ce, source, positive=True)
    if ce == "eta_o_kcSt":
        eta = eta * 1.0e-3 * oil_density_kg_m3
    Q = _numeric_column(df, cq, source, positive=True) * _Q_COLUMNS[cq]
    C = _numeric_column(df, cc, source, positive=False) * _C_COLUMNS[cc]
    if np.any(C >= 1):
        msg = (f"{cc} = {C.max() / _C_COLUMNS[cc]:g} in {source} is out of range; valid range is "
               f"[0, 1) as a fraction (use the column C_percent for percentages).")
        raise ValueError(msg)
    df["eta_o_Pa_s"], df["Q_m3_s"], df["C"] = eta, Q, C
    if require_regime:
        if "regime" not in df.columns:
            msg = (f"{source} has no regime column; add a column regime with values fingering "
                   f"or fracturing (columns present: {', '.join(map(str, table.columns))}).")
            raise ValueError(msg)
        df["regime"] = [normalise_regime(v) for v in df["regime"]]
    df.attrs["photoporo_standardised"] = True
    return df


def read_experiments(path: str | Path, **kwargs: Any) -> pd.DataFrame:
    """Read a CSV table of experiments and convert it with :func:`standardise_experiments`."""
    path = Path(path)
    try:
        table = pd.read_csv(path)
    except FileNotFoundError:
        msg = f"experiments = {str(path)!r} does not exist; give the path of a CSV table."
        raise ValueError(msg) from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        msg = f"experiments = {str(path)!r} is not a readable CSV file: {exc}."
        raise ValueError(msg) from None
    return standardise_experiments(table, source=path.name, **kwargs)


def classify(table: pd.DataFrame, *, fit_lin=(PAPER_LINEAR_ALPHA, PAPER_LINEAR_BETA),
             fit_pow=(PAPER_POWER_A, PAPER_POWER_B), law: str = "fits",
             params: Parameters | None = None,
             gamma_N_m: float = TYPICAL_INTERFACIAL_TENSION,
             d_m: float = PARTICLE_DIAMETER) -> pd.DataFrame:
    """Predict fingering or fracturing for each experiment (Fig. 10).

    Fracturing is predicted when q~ >= q~*(C), with q~* from ``crossover(C, fit_lin,
    fit_pow)`` (``law="fits"``) or the paper's printed (38.67 C + 0.51)^6.0
    (``law="paper"``).

    Args:
        table: experiments in any form :func:`standardise_experiments` accepts.
        fit_lin, fit_pow: the two laws (fits or coefficient tuples); default the paper's.
        law: "fits" or "paper".
        params: supplies k0, M, R for q~ and h, R for Ca* (default the paper's Table 1).
        gamma_N_m: interfacial tension for Ca* [N/m].
        d_m: particle diameter for Ca* [m].

    Returns:
        The standardised table with added columns ``q_tilde`` [-], ``q_tilde_crossover`` [-],
        ``predicted`` (fingering/fracturing), ``correct`` (bool, when ``regime`` is present)
        and ``Ca_star`` [-].
    """
    if law not in ("fits", "paper"):
        msg = f"law = {law!r} is not valid; choose one of fits, paper."
        raise ValueError(msg)
    params = params or Parameters.paper()
    df = standardise_experiments(table, require_regime="regime" in table.columns)
    df["q_tilde"] = q_tilde(df["eta_o_Pa_s"], df["Q_m3_s"], params.k0, params.M, params.R)
    if law == "paper":
        df["q_tilde_crossover"] = paper_crossover(df["C"].to_numpy())
    else:
        df["q_tilde_crossover"] = crossover(df["C"].to_numpy(), fit_lin, fit_pow)
    df["predicted"] = np.where(df["q_tilde"] >= df["q_tilde_crossover"], "fracturing",
                               "fingering")
    if "regime" in df.columns:
        df["correct"] = df["predicted"] == df["regime"]
    df["Ca_star"] = [capillary_number(e, q, 2 * params.R, gamma_N_m, params.h, d_m)
                     for e, q in zip(df["eta_o_Pa_s"], df["Q_m3_s"], strict=True)]
    return df


def confusion_table(classified: pd.DataFrame) -> pd.DataFrame:
    """Counts of observed (rows) against predicted (columns) regimes, with totals.

    Rows and columns are always ``fingering`` and ``fracturing`` (then ``total``).
    """
    obs = pd.Categorical(classified["regime"], categories=REGIMES)
    pred = pd.Categorical(classified["predicted"], categories=REGIMES)
    table = pd.crosstab(obs, pred, rownames=["observed"], colnames=["predicted"], dropna=False,
                        margins=True, margins_name="total")
    return table.reindex(index=[*REGIMES, "total"], columns=[*REGIMES, "total"], fill_value=0)


def accuracy(classified: pd.DataFrame) -> float:
    """Fraction of experiments whose predicted regime is the observed one [-]."""
    return float((classified["predicted"] == classified["regime"]).mean())


# ---- tensile strength from experiments ---------------------------------------------------
def tensile_strengths(table: pd.DataFrame, *, K_Pa: float, base_dir: str | Path = ".",
                      trace_column: str = "trace", time_column: str = "time_s",
                      pressure_column: str = "pressure_Pa", **onset_options: Any,
                      ) -> pd.DataFrame:
    """Fracture-onset pressure and sigma~'_c = P_inj^frac / K for each experiment (Fig. 9c).

    Args:
        table: one row per experiment, with a column ``trace_column`` (path of its pressure
            trace CSV, relative to ``base_dir``) and a polymer-content column (``C``,
            ``C_fraction`` or ``C_percent``).
        K_Pa: drained bulk modulus K [Pa].
        base_dir: folder the trace paths are relative to.
        trace_column, time_column, pressure_column: column names.
        **onset_options: passed to :func:`detect_fracture_onset`.

    Returns:
        The table with ``C`` [-], ``onset_found``, ``onset_time_s`` [s], ``P_inj_frac_Pa`` [Pa],
        ``prominence_Pa`` [Pa], ``noise_Pa`` [Pa] and ``sigma_tilde_c`` [-].
    """
    if not (math.isfinite(K_Pa) and K_Pa > 0):
        msg = f"K = {K_Pa!r} Pa is out of range; valid range is (0, inf) Pa."
        raise ValueError(msg)
    if trace_column not in table.columns:
        msg = (f"trace_column = {trace_column!r} is not a column of the tensile table; valid "
               f"columns are {', '.join(map(str, table.columns))}.")
        raise ValueError(msg)
    df = table.copy()
    cc = _pick(df, _C_COLUMNS, "polymer-content", "the tensile table")
    df["C"] = _numeric_column(df, cc, "the tensile table", positive=False) * _C_COLUMNS[cc]
    rows = []
    for trace in df[trace_column]:
        tr = read_pressure_trace(Path(base_dir) / str(trace), time_column=time_column,
                                 pressure_column=pressure_column)
        on = detect_fracture_onset(tr["time_s"], tr["pressure_Pa"], **onset_options)
        rows.append({"onset_found": on.found, "onset_time_s": on.time_s,
                     "P_inj_frac_Pa": on.pressure_Pa, "prominence_Pa": on.prominence_Pa,
                     "noise_Pa": on.noise_Pa})
    extra = pd.DataFrame(rows, index=df.index)
    df = pd.concat([df, extra], axis=1)
    df["sigma_tilde_c"] = df["P_inj_frac_Pa"] / K_Pa
    return df


# ---- the model sweep of Fig. 9b ----------------------------------------------------------
def model_cases(*, q_points: int = 8, eta_o_Pa_s: tuple[float, ...] = EXPERIMENT_ETA_O,
                Q_range_mL_min: tuple[float, float] = EXPERIMENT_Q_RANGE_ML_MIN,
                t_end_factor: float = 2.5, outputs: int = 100) -> list[dict[str, float]]:
    """Cases of the Fig. 9b sweep: each oil viscosity x ``q_points`` log-spaced rates.

    The run length scales with the time to pressurise the injection system, which goes as 1/Q:
    t_end = ``t_end_factor`` x (100 mL/min / Q) [s] (2.5 s at Table 1's 100 mL/min, where the
    hoop stress at the port peaks at about 0.7 s), with ``outputs`` output intervals.

    Returns:
        A list of changes {eta_o [Pa s], Q [m^3/s], t_end [s], output_interval [s]} for
        :func:`photoporo.sweeps.sweep`.
    """
    if isinstance(q_points, bool) or not isinstance(q_points, int) or not 2 <= q_points <= 1000:
        msg = f"q_points = {q_points!r} is out of range; valid range is integers in [2, 1000]."
        raise ValueError(msg)
    if not (math.isfinite(t_end_factor) and t_end_factor > 0):
        msg = f"t_end_factor = {t_end_factor!r} is out of range; valid range is (0, inf)."
        raise ValueError(msg)
    lo, hi = Q_range_mL_min
    if not 0 < lo < hi:
        msg = (f"Q_range_mL_min = {Q_range_mL_min!r} is out of range; valid range is "
               "0 < low < high mL/min.")
        raise ValueError(msg)
    cases = []
    for eta in eta_o_Pa_s:
        for q_ml in np.geomspace(lo, hi, q_points):
            t_end = t_end_factor * 100.0 / float(q_ml)
            cases.append({"eta_o": float(eta), "Q": float(q_ml) * ML_PER_MIN, "t_end": t_end,
                          "output_interval": t_end / outputs})
    return cases


@dataclass(frozen=True)
class HoopStressAnalysis:
    """The Fig. 9b analysis of a sweep table.

    Attributes:
        fit: sigma~'_t,max = A q~^B over the usable cases.
        collapse: the test of whether Q and eta_o variation collapse on q~.
        fits_by_eta: fits over Q at each eta_o (eta_o [Pa s] -> fit), where >= 3 points.
        used: the cases fitted (status ok, the maximum reached before the end of the run).
        excluded: the other cases, with a column ``reason``.
    """

    fit: PowerLawFit
    collapse: CollapseTest | None
    fits_by_eta: dict[float, PowerLawFit]
    used: pd.DataFrame
    excluded: pd.DataFrame

    def to_dict(self) -> dict[str, Any]:
        return {
            "fit": self.fit.to_dict(),
            "paper": {"A": PAPER_POWER_A, "B": PAPER_POWER_B},
            "collapse": None if self.collapse is None else self.collapse.to_dict(),
            "fits_by_eta_o_Pa_s": {f"{k:g}": v.to_dict() for k, v in self.fits_by_eta.items()},
            "cases_used": int(len(self.used)),
            "cases_excluded": int(len(self.excluded)),
        }


def analyse_hoop_stress(table: pd.DataFrame, *, confidence: float = 0.95,
                        collapse_tolerance: float = 0.02) -> HoopStressAnalysis:
    """Fit sigma~'_t,max(q~) over a sweep table and test the collapse on q~ (Fig. 9b).

    A case is used when it ran (``status`` ok), has a finite positive hoop stress, and its
    maximum was reached strictly before ``t_end`` (else the run was too short to see it);
    ``max_hoop_effective_stress_time_s`` is used for that check when the table has it.

    Args:
        table: a table returned by :func:`photoporo.sweeps.sweep`.
        confidence: level of the intervals.
        collapse_tolerance: |b_Q - b_eta| below which the collapse counts as practical.
    """
    df = table.copy()
    reason = pd.Series("", index=df.index, dtype=object)
    reason[df["status"] != "ok"] = "run failed"
    sig = pd.to_numeric(df["sigma_tilde_t_max"], errors="coerce")
    reason[(reason == "") & ~(np.isfinite(sig) & (sig > 0))] = "no positive hoop stress"
    if "max_hoop_effective_stress_time_s" in df.columns:
        t_max = pd.to_numeric(df["max_hoop_effective_stress_time_s"], errors="coerce")
        at_end = t_max >= df["t_end"] * (1 - 1e-9)
        reason[(reason == "") & at_end] = "maximum at the end of the run (t_end too short)"
    used = df[reason == ""].copy()
    excluded = df[reason != ""].copy()
    excluded["reason"] = reason[reason != ""]
    fit = fit_power_law(used["q_tilde"], used["sigma_tilde_t_max"], confidence=confidence)
    fits_by_eta = {}
    for eta, g in used.groupby("eta_o"):
        if g["Q"].nunique() >= 3:
            fits_by_eta[float(eta)] = fit_power_law(g["q_tilde"], g["sigma_tilde_t_max"],
                                                    confidence=confidence)
    collapse = None
    if used["eta_o"].nunique() >= 2 and used["Q"].nunique() >= 2 and len(used) >= 4:
        collapse = collapse_test(used["eta_o"], used["Q"], used["sigma_tilde_t_max"],
                                 confidence=confidence, tolerance=collapse_tolerance)
    return HoopStressAnalysis(fit=fit, collapse=collapse, fits_by_eta=fits_by_eta, used=used,
                              excluded=excluded)
