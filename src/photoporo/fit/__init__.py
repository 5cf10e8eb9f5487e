"""Fitting the model to a measured injection-pressure trace (parameters with uncertainties).

- :mod:`~photoporo.fit.problem`: free parameters, the model at a trace's times, unit checks;
- :mod:`~photoporo.fit.least_squares`: :func:`fit_trace` (weighted least squares in
  ln theta) and :class:`FitResult`;
- :mod:`~photoporo.fit.profile`: misfit profiles along each free parameter;
- :mod:`~photoporo.fit.report`: fit.json, constrained combinations, a run against a trace;
- :mod:`~photoporo.fit.plots`: figures (not imported here: numerics never import plotting).

The command ``photoporo fit`` is :mod:`photoporo.cli.fit`. See docs/fitting.md.
"""

from photoporo.fit.least_squares import fit_trace
from photoporo.fit.problem import (
    FREE_ALIASES,
    FitProblem,
    FitWarning,
    model_pressure,
    resolve_free,
    trace_warnings,
)
from photoporo.fit.profile import MisfitProfile, misfit_profiles
from photoporo.fit.report import (
    compare_run_to_trace,
    correlation_warnings,
    format_comparison,
)
from photoporo.fit.result import FitResult, constrained_combination

__all__ = [
    "FREE_ALIASES",
    "FitProblem",
    "FitResult",
    "FitWarning",
    "MisfitProfile",
    "compare_run_to_trace",
    "constrained_combination",
    "correlation_warnings",
    "fit_trace",
    "format_comparison",
    "misfit_profiles",
    "model_pressure",
    "resolve_free",
    "trace_warnings",
]
