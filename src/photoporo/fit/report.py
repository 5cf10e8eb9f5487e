"""What a fit reports: the warnings on correlated pairs, a run against a measured trace.

A pair of free parameters with |rho| > 0.95 is not determined separately; the warning names
the combination the trace does determine (:func:`photoporo.fit.result.constrained_combination`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from photoporo.fit.result import FitResult, constrained_combination

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd
    import xarray as xr


CORRELATION_THRESHOLD = 0.95
"""|rho| above which two free parameters are reported as not separately determined."""


def _power(name: str, e: float) -> str:
    if abs(e - 1) < 5e-3:
        return f"* {name}"
    if abs(e + 1) < 5e-3:
        return f"/ {name}"
    return f"* {name}^{e:.3g}"


def correlation_warnings(result: FitResult, threshold: float = CORRELATION_THRESHOLD,
                         ) -> list[str]:
    """One line per pair of free parameters with |rho| > ``threshold``, naming what is known."""
    out = []
    names = result.free
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            rho = float(result.correlation[i, j])
            if abs(rho) <= threshold:
                continue
            e, rel = constrained_combination(result.log_cov, i, j)
            combo = f"{names[i]} {_power(names[j], e)}"
            out.append(f"{names[i]} and {names[j]} are strongly correlated (rho = {rho:+.3f}): "
                       f"the trace constrains {combo} (to {100 * rel:.2g} %), not "
                       f"{names[i]} and {names[j]} separately; see their misfit profiles.")
    return out


def compare_run_to_trace(ds: xr.Dataset, trace: pd.DataFrame) -> dict[str, float | None]:
    """Misfit of a run to a measured trace, and their peaks and the model's breakthrough.

    The model P_inj is interpolated (linearly, on the run's every-step series) to the trace's
    times within the run; returns rms_kPa, n_compared, the measured and the modelled peak
    [Pa] and its time [s] (measured: of the trace smoothed by
    :func:`photoporo.phase.smooth_trace`, so that one noisy sample is not taken for the peak),
    the model's breakthrough time [s], and the pressures measured and modelled then [Pa]
    (None where undefined).
    """
    t = trace["time_s"].to_numpy(dtype=float)
    P = trace["pressure_Pa"].to_numpy(dtype=float)
    ts, Ps = ds.t_series.values, ds.P_inj_series.values
    inside = (t >= ts[0]) & (t <= ts[-1])
    model = np.interp(t[inside], ts, Ps)
    rms = float(np.sqrt(np.mean((model - P[inside]) ** 2))) if inside.any() else math.nan
    bt = float(ds.attrs.get("breakthrough_time_s", math.nan))
    from photoporo.phase.traces import smooth_trace

    tu, Pu, _, _ = smooth_trace(t, P)  # the measured peak of the smoothed trace, not of noise
    i, k = int(np.argmax(Pu)), int(np.argmax(Ps))

    def num(v):
        return float(v) if v is not None and math.isfinite(v) else None

    return {
        "rms_kPa": num(rms / 1e3),
        "n_compared": int(inside.sum()),
        "measured_peak_Pa": num(Pu[i]), "measured_peak_time_s": num(tu[i]),
        "model_peak_Pa": num(Ps[k]), "model_peak_time_s": num(ts[k]),
        "model_breakthrough_s": num(bt),
        "model_P_at_breakthrough_Pa": num(np.interp(bt, ts, Ps)) if math.isfinite(bt) else None,
        "measured_P_at_breakthrough_Pa": (num(np.interp(bt, t, P))
                                          if math.isfinite(bt) and t[0] <= bt <= t[-1] else None),
    }


def format_comparison(c: dict[str, float | None]) -> str:
    """The comparison of :func:`compare_run_to_trace` as a few lines of text."""

    def f(v, scale=1.0, fmt=".4g"):
        return "n/a" if v is None else format(v * scale, fmt)

    lines = [
        f"trace misfit (rms)       {f(c['rms_kPa'])} kPa over {c['n_compared']} samples",
        f"peak P_inj measured      {f(c['measured_peak_Pa'], 1e-3)} kPa at "
        f"{f(c['measured_peak_time_s'], fmt='.3g')} s",
        f"peak P_inj model         {f(c['model_peak_Pa'], 1e-3)} kPa at "
        f"{f(c['model_peak_time_s'], fmt='.3g')} s",
    ]
    if c["model_breakthrough_s"] is not None:
        lines.append(f"at the model's breakthrough ({f(c['model_breakthrough_s'], fmt='.3g')} s): "
                     f"measured {f(c['measured_P_at_breakthrough_Pa'], 1e-3)} kPa, model "
                     f"{f(c['model_P_at_breakthrough_Pa'], 1e-3)} kPa")
    return "\n".join(lines)
