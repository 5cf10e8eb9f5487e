"""Misfit profiles: chi^2 along each free parameter, the others following their valley.

Along parameter i the others move as the best fit of the linearised problem says they would
(x_j = x^_j + (C_ji / C_ii) delta, C the covariance of x = ln theta), and the misfit is the
model's, run at every point. In the linear(ised) problem that path is the exact profile and
Delta chi^2 = delta^2 / C_ii, the parabola drawn beside it; a flat or skewed measured curve
shows a direction the trace does not determine, or a non-linear one. (A full profile would
re-optimise the other parameters at every point: n_points x a fit; the path costs one run per
point.) When the trace gives no sigma, chi^2 is in units of the estimated sigma^2.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from photoporo.fit.least_squares import _Evaluator, _NullPool, _pool
from photoporo.fit.result import FitResult


@dataclass(frozen=True)
class MisfitProfile:
    """chi^2 along one free parameter.

    Attributes:
        name: the parameter; values: its values along the path [SI].
        delta_chi2: chi^2 - chi^2 at the best fit, from the model [-] (NaN where a run failed).
        quadratic: delta^2 / C_ii, the linearised prediction [-].
        others: values of every free parameter along the path (points x p) [SI].
    """

    name: str
    values: np.ndarray
    delta_chi2: np.ndarray
    quadratic: np.ndarray
    others: np.ndarray

    def to_dict(self) -> dict:
        def clean(a):
            return [float(v) if math.isfinite(v) else None for v in np.ravel(a)]

        return {"name": self.name, "values": clean(self.values),
                "delta_chi2": clean(self.delta_chi2), "quadratic": clean(self.quadratic)}


def misfit_profiles(result: FitResult, *, points: int = 7, span: float = 3.0,
                    max_factor: float = 3.0, workers: int | None = None,
                    progress: Callable[[int, float], None] | None = None,
                    ) -> list[MisfitProfile]:
    """Profiles of chi^2 along each free parameter of ``result`` (one run per point).

    Args:
        result: a :class:`FitResult` from :func:`photoporo.fit.fit_trace`.
        points: points per parameter (odd numbers include the best fit) [-].
        span: half-width of the path in standard errors of ln theta_i [-] ...
        max_factor: ... but at most a factor this either side of the best value [-].
        workers: processes (default: as the fit).
        progress: called with (runs, best rms [Pa]) after each run.
    """
    prob = result.problem
    if prob is None:
        msg = "result has no fit problem attached; give a FitResult from fit_trace."
        raise ValueError(msg)
    if isinstance(points, bool) or not isinstance(points, int) or points < 3:
        msg = f"points = {points!r} is out of range; valid range is integers >= 3."
        raise ValueError(msg)
    x_best = np.log(result.value / prob.theta0)
    C = result.log_cov
    p = len(prob.free)
    lim = math.log(result.bounds_factor)
    paths = []
    for i in range(p):
        sd = math.sqrt(max(C[i, i], 0.0))
        half = min(span * sd, math.log(max_factor)) if sd > 0 else math.log(max_factor)
        deltas = np.linspace(-half, half, points)
        slope = C[:, i] / C[i, i] if C[i, i] > 0 else np.eye(p)[i]
        xs = np.clip(x_best[None, :] + deltas[:, None] * slope[None, :], -lim, lim)
        paths.append((deltas, xs))
    scale = result.sigma_Pa if prob.sigma_Pa is None else 1.0
    with _pool(workers or result.workers, p * points) or _NullPool() as pool:
        ev = _Evaluator(prob, None if isinstance(pool, _NullPool) else pool, progress)
        flat = ev.run([x for _, xs in paths for x in xs])
    chi2_best = float(np.sum(prob.residuals_of(result.model_Pa, scale) ** 2))
    out = []
    for i, (deltas, xs) in enumerate(paths):
        runs = flat[i * points:(i + 1) * points]
        chi2 = np.array([np.sum(prob.residuals_of(P, scale) ** 2) if P is not None else np.nan
                         for P in runs])
        quad = deltas**2 / C[i, i] if C[i, i] > 0 else np.zeros_like(deltas)
        theta = prob.theta0[None, :] * np.exp(xs)
        out.append(MisfitProfile(name=prob.free[i], values=theta[:, i],
                                 delta_chi2=chi2 - chi2_best, quadratic=quad, others=theta))
    return out
