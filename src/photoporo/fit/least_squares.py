"""Weighted nonlinear least squares of the model's P_inj(t) to a trace (scipy least_squares).

The free parameters are fitted as x = ln(theta / theta_0) with bounds (a factor ``bounds_factor``
either side of the start, by default), by :func:`scipy.optimize.least_squares` (trust-region
reflective). The Jacobian is by forward differences in x (step ``diff_step``), its columns run
in parallel processes when ``workers > 1``. At the solution the covariance of x is
(J^T W J)^-1, times s^2 = chi^2 / dof when the trace gives no sensor sigma (then one common
sigma is estimated from the residuals); standard errors of theta are theta * se(x) and the
intervals exp(x +- t se(x)) (Student t with dof = n - p).
"""

from __future__ import annotations

import math
import multiprocessing
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np
import pandas as pd

from photoporo.fit.problem import FitProblem, _run_point, trace_warnings
from photoporo.fit.result import FitResult
from photoporo.parameters import Numerics, Parameters


class _Evaluator:
    """Model runs at points x, cached, serial or in a process pool; counts and reports."""

    def __init__(self, problem: FitProblem, pool, progress: Callable[[int, float], None] | None):
        self.problem, self.pool, self.progress = problem, pool, progress
        self.cache: dict[bytes, np.ndarray | None] = {}
        self.runs = 0
        self.cpu = 0.0  # CPU time of the model runs, wherever they ran [s]
        self.best = math.inf

    def run(self, xs: list[np.ndarray]) -> list[np.ndarray | None]:
        todo = [x for x in xs if x.tobytes() not in self.cache]
        tasks = [self.problem.task(x) for x in todo]
        if self.pool is not None and len(tasks) > 1:
            results = list(self.pool.map(_run_point, tasks))
        else:
            results = [_run_point(t) for t in tasks]
        for x, (P, cpu) in zip(todo, results, strict=True):
            self.cache[x.tobytes()] = P
            self.runs += 1
            self.cpu += cpu
            if P is not None:
                self.best = min(self.best, float(np.sqrt(np.mean((P - self.problem.pressure_Pa)
                                                                 ** 2))))
            if self.progress is not None:
                self.progress(self.runs, self.best)
        return [self.cache[x.tobytes()] for x in xs]


def _pool(workers: int, n_free: int):
    if workers <= 1 or n_free <= 1:
        return None
    # forkserver, not fork: the caller may run threads (a progress bar's monitor, BLAS), and a
    # fork copies their locks; the server imports the model once for all workers
    methods = multiprocessing.get_all_start_methods()
    ctx = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
    if "forkserver" in methods:
        ctx.set_forkserver_preload(["photoporo.fit.problem", "photoporo.model"])
    return ProcessPoolExecutor(max_workers=min(workers, n_free), mp_context=ctx)


def _check_positive_int(name: str, value: Any, lo: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < lo:
        msg = f"{name} = {value!r} is out of range; valid range is integers >= {lo}."
        raise ValueError(msg)
    return value


def fit_trace(trace: pd.DataFrame, params: Parameters | None = None,
              numerics: Numerics | None = None, free=("M", "k0", "c_sys"),
              t_range: tuple[float, float] | None = None, *, bounds_factor: float = 1.0e3,
              diff_step: float = 1.0e-2, workers: int = 1, max_iterations: int = 30,
              xtol: float = 1.0e-4,
              progress: Callable[[int, float], None] | None = None) -> FitResult:
    """Fit the free parameters of the model to an injection-pressure trace.

    Args:
        trace: a DataFrame from :func:`photoporo.phase.read_pressure_trace` (``time_s`` [s],
            ``pressure_Pa`` [Pa], optional ``sigma_Pa`` [Pa]).
        params: the case (default the paper's Table 1); every parameter but ``free`` is fixed.
        numerics: numerical settings (t_end and the output times are set from the trace).
        free: the parameters to fit (names or aliases, see
            :data:`photoporo.fit.problem.FREE_ALIASES`), a sequence or a comma list.
        t_range: (start, end) of the samples fitted [s]; default every sample with t > 0.
        bounds_factor: each parameter stays within a factor of this of its start [-].
        diff_step: forward-difference step in ln(theta) [-] (1e-2: well above the noise of
            the model's adaptive step control, small next to its curvature; docs/fitting.md).
        workers: processes for the Jacobian's columns (1: serial).
        max_iterations: most evaluations of the residuals by least_squares.
        xtol: stop when the step in ln(theta) is below this (relative) [-].
        progress: called with (model runs so far, best rms [Pa]) after every run.

    Returns:
        :class:`FitResult`.
    """
    from scipy import optimize

    params = params or Parameters.paper()
    prob = FitProblem.from_trace(trace, params, numerics, free, t_range=t_range)
    _check_positive_int("workers", workers, 1)
    _check_positive_int("max_iterations", max_iterations, 1)
    if not (math.isfinite(bounds_factor) and bounds_factor > 1):
        msg = f"bounds_factor = {bounds_factor!r} is out of range; valid range is (1, inf)."
        raise ValueError(msg)
    if not (math.isfinite(diff_step) and 0 < diff_step < 0.5):
        msg = f"diff_step = {diff_step!r} is out of range; valid range is (0, 0.5)."
        raise ValueError(msg)
    p = len(prob.free)
    n = prob.time_s.size
    if n <= p:
        msg = f"the trace has {n} samples for {p} free parameters; valid range is more samples."
        raise ValueError(msg)
    lb, ub = np.full(p, -math.log(bounds_factor)), np.full(p, math.log(bounds_factor))
    x0 = np.zeros(p)
    with _pool(workers, p) or _NullPool() as pool:
        ev = _Evaluator(prob, None if isinstance(pool, _NullPool) else pool, progress)
        P0 = ev.run([x0])[0]
        if P0 is None:
            start = ", ".join(f"{k} = {v:g}" for k, v in zip(prob.free, prob.theta0, strict=True))
            msg = f"the model fails at the starting parameters ({start}); give a case that runs."

            raise ValueError(msg)
        warns = trace_warnings(trace, params, model_peak_Pa=float(np.max(P0)))

        def fun(x):
            return prob.residuals_of(ev.run([np.asarray(x, dtype=float)])[0])

        def jac(x, f0=None):
            x = np.asarray(x, dtype=float)
            steps = np.where(x + diff_step <= ub, diff_step, -diff_step)
            pts = [x.copy() for _ in range(p)]
            for i in range(p):
                pts[i][i] += steps[i]
            r0 = fun(x) if f0 is None else f0
            cols = ev.run([x, *pts])[1:]
            J = np.zeros((n, p))
            for i, P in enumerate(cols):
                if P is not None:
                    J[:, i] = (prob.residuals_of(P) - r0) / steps[i]
            return J

        res = optimize.least_squares(fun, x0, jac=jac, bounds=(lb, ub), method="trf",
                                     x_scale=1.0, xtol=xtol, ftol=1e-8, gtol=1e-10,
                                     max_nfev=max_iterations)
        J = jac(res.x, res.fun)
        P_best = ev.run([res.x])[0]
    out = _result(prob, res, J, P_best, P0, ev.runs, warns)
    out.bounds_factor, out.workers, out.model_cpu_s = bounds_factor, workers, ev.cpu
    return out


class _NullPool:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def _result(prob: FitProblem, res, J: np.ndarray, P_best, P0, runs: int,
            warns: list[str]) -> FitResult:
    from photoporo.fit.report import correlation_warnings

    n, p = J.shape
    dof = n - p
    resid_Pa = P_best - prob.pressure_Pa
    rms = float(np.sqrt(np.mean(resid_Pa**2)))
    JtJ = J.T @ J
    try:
        cov = np.linalg.inv(JtJ)
    except np.linalg.LinAlgError:
        cov = np.linalg.pinv(JtJ)
    if prob.sigma_Pa is None:
        s2 = float(resid_Pa @ resid_Pa) / dof  # residuals were in Pa (unit weights)
        cov = cov * s2
        chi2, source, sigma = float(dof), "residuals", math.sqrt(s2)
    else:
        chi2 = float(np.sum((resid_Pa / prob.sigma_Pa) ** 2))
        source, sigma = "trace", float(np.sqrt(np.mean(prob.sigma_Pa**2)))
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    corr = np.where(np.isfinite(corr), corr, 0.0)
    np.fill_diagonal(corr, 1.0)
    value = prob.theta(res.x)
    out = FitResult(
        free=prob.free, value=value, initial=prob.theta0.copy(), stderr=value * se,
        log_cov=cov, correlation=corr, chi2=chi2, dof=dof, rms_Pa=rms, sigma_source=source,
        sigma_Pa=sigma, n_model_runs=runs, converged=bool(res.status > 0), message=res.message,
        time_s=prob.time_s, pressure_Pa=prob.pressure_Pa, model_Pa=P_best,
        initial_model_Pa=P0, params=prob.params_at(res.x), warnings=list(warns),
        problem=prob)
    at_bound = [name for name, m in zip(prob.free, res.active_mask, strict=True) if m != 0]
    if at_bound:
        out.warnings.append(f"{', '.join(at_bound)} ended at a bound of the search "
                            "(bounds_factor): the fit is not a minimum there.")
    if not out.converged:
        out.warnings.append(f"the fit did not converge ({res.message}); raise max_iterations "
                            "or start closer.")
    out.warnings.extend(correlation_warnings(out))
    return out
