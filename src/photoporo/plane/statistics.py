"""Pattern statistics of a plane run at a chosen time (issue 18, verification 6).

:func:`statistics_at` evaluates the :mod:`.metrics` of a plane-run Dataset
(:func:`photoporo.simulate` with ``geometry="plane"``) at a time: the invaded area linearly
interpolated between the two bracketing outputs (it is continuous in time), the finger count
and the fracture length at the first output at or after that time (the finger count is an
integer; the fracture length only grows). :func:`statistics_at_breakthrough` does it at the
run's breakthrough time.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from .grid import PolarGrid
from .metrics import pattern_metrics


def grid_of(ds: xr.Dataset) -> PolarGrid:
    """The polar grid of a plane-run Dataset."""
    rn = ds.r_node.values
    return PolarGrid(float(rn[0]), float(rn[-1]), int(ds.sizes["r"]), int(ds.sizes["theta"]))


def statistics_at(ds: xr.Dataset, t: float) -> dict:
    """Pattern metrics of a plane run at time t [s] (keys as :func:`.metrics.pattern_metrics`).

    Args:
        ds: a plane-run Dataset. t: the time [s], within the run's output times.

    Raises:
        ValueError: t is not finite or outside the output times.
    """
    times = ds.t.values
    if not (math.isfinite(t) and times[0] <= t <= times[-1]):
        msg = (f"t = {t!r} s is out of range; valid range is the output times "
               f"[{times[0]:g}, {times[-1]:g}] s")
        raise ValueError(msg)
    g = grid_of(ds)
    S_wc = float(ds.attrs["S_wc"])
    k = int(np.searchsorted(times, t - 1e-12))  # first output at or after t
    k0 = max(k - 1, 0)

    def metrics(i):
        return pattern_metrics(g, ds.S_w.isel(t=i).values, ds.damage.isel(t=i).values,
                               S_wc=S_wc)

    after = metrics(k)
    if k == k0 or times[k] == t:
        return after
    before = metrics(k0)
    w = (t - times[k0]) / (times[k] - times[k0])
    out = dict(after)
    for key in ("invaded_area_m2", "invaded_fraction"):
        out[key] = (1.0 - w) * before[key] + w * after[key]
    return out


def statistics_at_breakthrough(ds: xr.Dataset) -> dict:
    """:func:`statistics_at` the run's breakthrough time, plus ``breakthrough_time_s``.

    Raises:
        ValueError: the run has no breakthrough (water never reached the wall by t_end).
    """
    t_bt = float(ds.attrs["breakthrough_time_s"])
    if not math.isfinite(t_bt):
        msg = ("breakthrough_time_s = nan is not valid here; the run ended before water "
               "reached the wall (raise t_end)")
        raise ValueError(msg)
    return {"breakthrough_time_s": t_bt, **statistics_at(ds, t_bt)}
