"""Least-squares fits with Student-t intervals (power law, linear law) and the collapse test.

The power law sigma~'_t,max = A q~^B (Fig. 9b), the linear law sigma~'_c = alpha C + beta
(Fig. 9c), and the test of whether a response depends on eta_o and Q only through q~.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np


def _t_quantile(q: float, dof: float) -> float:
    """The ``q`` quantile of Student's t with ``dof`` degrees of freedom (nan if dof < 1).

    From ``scipy.special.stdtrit``, the function ``scipy.stats.t.ppf`` itself evaluates:
    scipy.special imports in ~0.2 s of CPU, scipy.stats in ~0.8 s (most of a phase diagram's
    parent-side cost). tests/phase/test_fits_special.py pins both against scipy.stats.
    """
    from scipy.special import stdtrit

    return float(stdtrit(dof, q))


def _t_two_sided_p(t: float, dof: float) -> float:
    """Two-sided p-value of a Student-t statistic ``t``: 2 P(T > |t|) (``scipy.special.stdtr``)."""
    from scipy.special import stdtr

    return float(2.0 * stdtr(dof, -abs(t)))


def _normal_quantile(q: float) -> float:
    """The ``q`` quantile of the standard normal distribution (``scipy.special.ndtri``)."""
    from scipy.special import ndtri

    return float(ndtri(q))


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
        t = _t_quantile(0.5 + conf / 2, self.dof)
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
    t = _t_quantile(0.5 + confidence / 2, o.dof)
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
    t = _t_quantile(0.5 + confidence / 2, o.dof)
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
    t = _t_quantile(0.5 + confidence / 2, dof)
    se = np.sqrt(np.diag(cov))
    diff = float(coef[1] - coef[2])
    se_diff = math.sqrt(max(float(cov[1, 1] + cov[2, 2] - 2 * cov[1, 2]), 0.0))
    if se_diff > 0:
        p = _t_two_sided_p(diff / se_diff, dof)
    else:
        p = 1.0 if diff == 0 else 0.0
    collapses = bool(p >= 1 - confidence or abs(diff) <= tolerance)
    return CollapseTest(
        b_Q=float(coef[1]), b_eta=float(coef[2]),
        b_Q_ci=(float(coef[1] - t * se[1]), float(coef[1] + t * se[1])),
        b_eta_ci=(float(coef[2] - t * se[2]), float(coef[2] + t * se[2])),
        difference=diff, difference_stderr=se_diff, p_value=p, collapses=collapses,
        n=int(y.size), dof=dof, confidence=confidence, tolerance=tolerance)
