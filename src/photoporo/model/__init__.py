"""The model: one time step of each sub-problem, and the time loop that drives them."""

from __future__ import annotations

from collections.abc import Callable

import xarray as xr

from ..parameters import Numerics, Parameters
from .errors import ConvergenceError, ModelValidityError, ModelValidityWarning
from .time_loop import Simulator


def simulate(params: Parameters, numerics: Numerics | None = None, *,
             progress: Callable[[float], None] | None = None) -> xr.Dataset:
    """Run the two-phase poroelastic injection model (radial, or plane with geometry="plane").

    Args:
        params: physical parameters (SI units), e.g. ``Parameters.paper()``.
        numerics: numerical settings (cells, t_end [s], ...); defaults to ``Numerics()``.
        progress: optional callback called with the time [s] after every accepted step.

    Returns:
        The run as an xarray Dataset (see :func:`photoporo.results.dataset.to_dataset`).

    Warns:
        PlausibilityWarning: the case is far outside any granular-pack experiment (most likely
            a unit mistake; see :func:`photoporo.checks.plausibility.plausibility`).

    Raises:
        ConvergenceError: a step failed even at ``numerics.dt_min``.
        ModelValidityError: the Biot pore volume became <= 0 (conservative storage form).
    """
    from ..checks.plausibility import warn_if_implausible
    from ..results.dataset import to_dataset

    warn_if_implausible(params)  # PlausibilityWarning: a likely unit mistake, before the run
    numerics = numerics or Numerics()
    if numerics.geometry == "plane":  # the two-dimensional model (docs/plane_model.md)
        from ..plane.dataset import to_plane_dataset
        from ..plane.run import run_plane

        return to_plane_dataset(run_plane(params, numerics, progress=progress))
    rec = Simulator(params, numerics).run(progress=progress)
    return to_dataset(rec)


__all__ = ["simulate", "Simulator", "ConvergenceError", "ModelValidityError",
           "ModelValidityWarning"]
