"""The outcome of a fit (:class:`FitResult`) and fit.json, its file form.

A pair of free parameters with |rho| > 0.95 is not determined separately; what the trace does
determine is the stiff direction of their 2x2 covariance in ln(theta): the eigenvector v of the
smallest eigenvalue lambda_min, i.e. the combination theta_i * theta_j^(v_j / v_i), known to a
relative standard error sqrt(lambda_min) / |v_i| (:func:`constrained_combination`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from photoporo.parameters import Parameters

if TYPE_CHECKING:  # pragma: no cover
    from photoporo.fit.problem import FitProblem


@dataclass
class FitResult:
    """The outcome of :func:`fit_trace` (SI units throughout).

    Attributes:
        free: the fitted :class:`Parameters` fields.
        value, initial, stderr: best values, starting values and standard errors [SI].
        log_cov: covariance of ln(theta) [-]; correlation: its correlation matrix [-].
        chi2: sum of squared weighted residuals at the best fit [-]; dof = n - p.
        rms_Pa: root-mean-square residual P_model - P [Pa].
        sigma_source: "trace" (the sensor sigma column) or "residuals" (one sigma estimated
            as rms * sqrt(n / dof), then chi2 = dof by construction); sigma_Pa that estimate.
        n_model_runs: model runs made; converged: least_squares stopped on a tolerance;
            model_cpu_s: their CPU time, in whichever process ran them [s].
        time_s, pressure_Pa: the samples fitted; model_Pa, initial_model_Pa: the model there
            at the best and at the starting parameters [Pa].
        params: the case at the best fit.
        warnings: one line each (units, strong correlations).
    """

    free: tuple[str, ...]
    value: np.ndarray
    initial: np.ndarray
    stderr: np.ndarray
    log_cov: np.ndarray
    correlation: np.ndarray
    chi2: float
    dof: int
    rms_Pa: float
    sigma_source: str
    sigma_Pa: float
    n_model_runs: int
    converged: bool
    message: str
    time_s: np.ndarray
    pressure_Pa: np.ndarray
    model_Pa: np.ndarray
    initial_model_Pa: np.ndarray
    params: Parameters
    warnings: list[str] = field(default_factory=list)
    problem: FitProblem | None = field(default=None, repr=False)
    bounds_factor: float = 1.0e3
    workers: int = 1
    model_cpu_s: float = 0.0

    def interval(self, confidence: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) intervals of theta [SI]: exp(ln theta -+ t_{dof} se(ln theta))."""
        from scipy import stats

        t = float(stats.t.ppf(0.5 + confidence / 2, max(self.dof, 1)))
        se = np.sqrt(np.diag(self.log_cov))
        return self.value * np.exp(-t * se), self.value * np.exp(t * se)

    def to_dict(self) -> dict[str, Any]:
        """The content of fit.json (see docs/fitting.md)."""
        return result_to_dict(self)


def constrained_combination(log_cov: np.ndarray, i: int, j: int) -> tuple[float, float]:
    """(exponent e, relative standard error) of the best-determined theta_i * theta_j^e."""
    sub = np.asarray(log_cov, dtype=float)[np.ix_([i, j], [i, j])]
    w, v = np.linalg.eigh(sub)
    vi, vj = v[0, 0], v[1, 0]
    return float(vj / vi), float(math.sqrt(max(w[0], 0.0)) / abs(vi))


def result_to_dict(result: FitResult) -> dict[str, Any]:
    """fit.json: the schema of docs/fitting.md (SI units; no NaN: null where undefined)."""

    def num(v: float) -> float | None:
        v = float(v)
        return v if math.isfinite(v) else None

    lo, hi = result.interval(0.95)
    params = {name: {"value": num(result.value[k]), "stderr": num(result.stderr[k]),
                     "initial": num(result.initial[k])} for k, name in enumerate(result.free)}
    combos = {}
    for i in range(len(result.free)):
        for j in range(i + 1, len(result.free)):
            e, rel = constrained_combination(result.log_cov, i, j)
            combos[f"{result.free[i]},{result.free[j]}"] = {"exponent": num(e),
                                                           "relative_stderr": num(rel)}
    return {
        "parameters": params,
        "free": list(result.free),
        "correlation": [[num(c) for c in row] for row in result.correlation],
        "chi2": num(result.chi2),
        "dof": int(result.dof),
        "rms_Pa": num(result.rms_Pa),
        "n_model_runs": int(result.n_model_runs),
        "model_cpu_s": num(result.model_cpu_s),
        "converged": bool(result.converged),
        "message": str(result.message),
        "sigma_source": result.sigma_source,
        "sigma_Pa": num(result.sigma_Pa),
        "intervals_95": {name: [num(lo[k]), num(hi[k])] for k, name in enumerate(result.free)},
        "pair_combinations": combos,
        "t_range_s": [num(result.time_s[0]), num(result.time_s[-1])],
        "n_samples": int(result.time_s.size),
        "warnings": list(result.warnings),
    }
