"""Sweep runners: the default runner (simulate + summary), a cheap demo runner, runner names.

A *runner* maps (parameters, numerics) to a dict of scalar results, or to a tuple
(dict, xarray.Dataset). It must be picklable (a module-level function or an instance of a
module-level class) to run on processes or Dask. Its name (:func:`runner_name`) is part of the
case id.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from photoporo.parameters import Numerics, Parameters

Runner = Callable[[Parameters, Numerics], Any]
"""A runner maps (parameters, numerics) to a dict of scalar results, or to a tuple
(dict, xarray.Dataset). It must be picklable (a module-level function or an instance of a
module-level class) to run on processes or Dask."""

PUBLIC_MODULE = "photoporo.sweeps"
"""The public module of the runners defined here: their names in case ids (and pickles) are
``photoporo.sweeps.<name>``, whichever submodule defines them."""


def simulate_summary(params: Parameters, numerics: Numerics):
    """The default runner: ``photoporo.simulate`` then ``photoporo.results.dataset.summary``.

    Returns:
        (summary dict, Dataset).
    """
    import photoporo
    from photoporo.results import dataset

    ds = photoporo.simulate(params, numerics)
    return dataset.summary(ds), ds


simulate_summary.__module__ = PUBLIC_MODULE


@dataclasses.dataclass(frozen=True)
class DemoRunner:
    """A cheap, deterministic stand-in for the simulator, for tests and demonstrations.

    Its "results" are closed-form functions of the inputs with the names of the real summary:
    the hoop stress follows sigma'_t,max = K * 0.73 q~^0.17 exactly, the peak pressure
    2 sigma'_t,max; the breakthrough time is the pore volume over Q. It fails (raises
    :class:`FloatingPointError`) when ``fail_above_q_tilde`` is set and q~ exceeds it, to test
    error handling, and sleeps ``delay_s`` [s] to test progress and interruption. ``delay_s``
    does not change the results and is not part of the case id.
    """

    delay_s: float = 0.0
    fail_above_q_tilde: float | None = None
    dataset: bool = True

    @property
    def case_key(self) -> str:
        """Runner name for case ids: the options that change results, not ``delay_s``."""
        key = f"{type(self).__module__}.{type(self).__qualname__}"
        if self.fail_above_q_tilde is not None:
            key += f"(fail_above_q_tilde={self.fail_above_q_tilde!r})"
        return key

    def __call__(self, params: Parameters, numerics: Numerics):
        if self.delay_s > 0:
            time.sleep(self.delay_s)
        q = params.q_tilde
        if self.fail_above_q_tilde is not None and q > self.fail_above_q_tilde:
            msg = f"demo failure: q_tilde = {q:g} > {self.fail_above_q_tilde:g}"
            raise FloatingPointError(msg)
        sigma = params.K * 0.73 * q**0.17
        summary = {
            "breakthrough_time_s": params.pore_volume / params.Q,
            "peak_P_inj_Pa": 2.0 * sigma,
            "peak_P_inj_time_s": min(numerics.t_end, 0.1 * params.T_pe),
            "max_hoop_effective_stress_Pa": sigma,
            "water_balance_relative_error": 0.0,
            "cells": numerics.cells,
            "steps": int(10 + numerics.cells),
            "wall_time_s": self.delay_s,
        }
        if not self.dataset:
            return summary
        import xarray as xr

        t = numerics.times()
        P = 2.0 * sigma * (1.0 - np.exp(-t / max(t[-1], 1e-30)))
        ds = xr.Dataset({"P_inj": ("t", P, {"units": "Pa", "long_name": "injection pressure"})},
                        coords={"t": ("t", t, {"units": "s", "long_name": "time"})},
                        attrs={"runner": "DemoRunner"})
        return summary, ds


DemoRunner.__module__ = PUBLIC_MODULE

demo_runner = DemoRunner()
"""A :class:`DemoRunner` without delay: ``sweep(..., runner=demo_runner)``."""


def runner_name(runner: Runner) -> str:
    """Name of a runner, part of the case id.

    ``runner.case_key`` when the runner defines it, else ``module.qualname`` of the function,
    or of the class of a callable instance.
    """
    key = getattr(runner, "case_key", None)
    if isinstance(key, str):
        return key
    qual = getattr(runner, "__qualname__", None)
    if isinstance(qual, str):
        return f"{runner.__module__}.{qual}"
    cls = type(runner)
    return f"{cls.__module__}.{cls.__qualname__}"
