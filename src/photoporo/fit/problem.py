"""The fit problem: which parameters are free, the model's P_inj at a trace's times, checks.

A fit compares the model's injection pressure P_inj(t) (:func:`photoporo.simulate`, every
parameter but the free ones fixed from the case) with a measured trace at the trace's own
sample times: the run's output times are the trace's times, so no interpolation is involved.
The free parameters enter as x = ln(theta / theta_0) (positive by construction, and scaled so
that one unit of x is a factor e whatever the parameter's size).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from photoporo.dataclass_fields import field_names
from photoporo.parameters import Numerics, Parameters

FREE_ALIASES = {
    "k": "k0", "k_0": "k0", "permeability": "k0",
    "c": "c_sys", "csys": "c_sys", "c_sys*V_sys": "c_sys", "c_sysV_sys": "c_sys",
    "c_sys_V_sys": "c_sys", "cV": "c_sys", "compressibility": "c_sys",
    "V": "V_sys", "Vsys": "V_sys",
    "Biot_modulus": "M", "bulk_modulus": "K",
}
"""Names users type for a free parameter, mapped to the :class:`Parameters` field.

``c_sys`` and ``V_sys`` enter the model only as the product c_sys V_sys (the injection system
stores c_sys V_sys dP_inj/dt, eq. 22): freeing ``c_sys`` (or ``c_sys*V_sys``) fits the product
with V_sys fixed; freeing both is refused.
"""

_NOT_FREE = {"nu", "b", "phi", "S_wc", "S_ro", "S_wi"}  # bounded in (0, 1): not log-parameters


class FitWarning(UserWarning):
    """A trace or a fit that is probably wrong (units, correlated parameters)."""


def resolve_free(free, params: Parameters) -> tuple[str, ...]:
    """The :class:`Parameters` fields named by ``free`` (a comma list or a sequence).

    Raises a one-line ValueError for an unknown name, a repeated one, one that is not a
    positive scale parameter, a starting value that is not positive, or c_sys with V_sys.
    """
    names = [s.strip() for s in free.split(",")] if isinstance(free, str) else list(free)
    names = [n for n in names if n]
    if not names:
        msg = "free = '' names no parameter; give one or more of M, k0, c_sys, K, ..."
        raise ValueError(msg)
    valid = [n for n in field_names(Parameters) if n not in _NOT_FREE]
    out: list[str] = []
    for name in names:
        field_name = FREE_ALIASES.get(name, name)
        if field_name in _NOT_FREE:
            msg = (f"free parameter {name} is bounded in [0, 1] and cannot be fitted in log "
                   f"form; valid free parameters are {', '.join(valid)}.")
            raise ValueError(msg)
        if field_name not in valid:
            msg = (f"unknown free parameter {name}; valid names are {', '.join(valid)} "
                   "(also k for k0, c_sys*V_sys for c_sys).")
            raise ValueError(msg)
        if field_name in out:
            msg = f"free parameter {name} is given twice (as {field_name}); name each once."
            raise ValueError(msg)
        value = getattr(params, field_name)
        if not (math.isfinite(value) and value > 0):
            msg = (f"free parameter {field_name} = {value!r} is out of range; a free parameter "
                   "needs a starting value in (0, inf).")
            raise ValueError(msg)
        out.append(field_name)
    if "c_sys" in out and "V_sys" in out:
        msg = ("free parameters c_sys and V_sys enter the model only as c_sys*V_sys; free one "
               "of them (c_sys fits the product).")
        raise ValueError(msg)
    return tuple(out)


def model_pressure(params: Parameters, numerics: Numerics, times: np.ndarray) -> np.ndarray:
    """The model's P_inj [Pa] at ``times`` [s] (the run's output times are ``times``)."""
    from photoporo.model import ModelValidityWarning, simulate

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelValidityWarning)
        ds = simulate(params, numerics)
    return np.interp(times, ds.t.values, ds.P_inj.values)


def _run_point(args) -> tuple[np.ndarray | None, float]:
    """One model run for a process pool: (params dict, numerics, times) -> (P_inj or None,
    the run's CPU time [s] in the process that ran it)."""
    import time

    from photoporo.model import ConvergenceError, ModelValidityError

    pdict, numerics, times = args
    c0 = time.process_time()
    try:
        P = model_pressure(Parameters(**pdict), numerics, times)
    except (ConvergenceError, ModelValidityError, ValueError):
        P = None
    return P, time.process_time() - c0


@dataclass
class FitProblem:
    """A trace, the case, the free parameters: residuals as a function of x = ln(theta/theta_0).

    Attributes:
        time_s, pressure_Pa: the samples fitted (within ``t_range``) [s], [Pa].
        sigma_Pa: per-sample standard deviation [Pa], or None (then the fit estimates one
            common sigma from the residuals).
        params, numerics: the case (numerics with output times = the samples' times).
        free: the free :class:`Parameters` fields; theta0 their starting values (SI).
    """

    time_s: np.ndarray
    pressure_Pa: np.ndarray
    sigma_Pa: np.ndarray | None
    params: Parameters
    numerics: Numerics
    free: tuple[str, ...]
    theta0: np.ndarray = field(init=False)
    n_runs: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        self.theta0 = np.array([getattr(self.params, n) for n in self.free], dtype=float)

    @classmethod
    def from_trace(cls, trace: pd.DataFrame, params: Parameters, numerics: Numerics | None,
                   free, *, t_range: tuple[float, float] | None = None) -> FitProblem:
        """Select the samples in ``t_range`` [s] (default: t > 0 to the end of the trace)."""
        numerics = numerics or Numerics()
        t = trace["time_s"].to_numpy(dtype=float)
        P = trace["pressure_Pa"].to_numpy(dtype=float)
        sig = trace["sigma_Pa"].to_numpy(dtype=float) if "sigma_Pa" in trace else None
        lo, hi = (0.0, float(t[-1])) if t_range is None else (float(t_range[0]),
                                                              float(t_range[1]))
        if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo < hi):
            msg = (f"t_range = ({lo:g}, {hi:g}) s is out of range; valid range is "
                   "0 <= start < end s.")
            raise ValueError(msg)
        keep = (t > 0) & (t >= lo) & (t <= hi)
        if keep.sum() < 5:
            msg = (f"t_range = ({lo:g}, {hi:g}) s holds {int(keep.sum())} samples with t > 0; "
                   "valid range is at least 5 samples.")
            raise ValueError(msg)
        t, P = t[keep], P[keep]
        sig = None if sig is None else sig[keep]
        num = numerics.replace(t_end=float(t[-1]), output_times=tuple(float(x) for x in t))
        return cls(time_s=t, pressure_Pa=P, sigma_Pa=sig, params=params, numerics=num,
                   free=resolve_free(free, params))

    def theta(self, x) -> np.ndarray:
        """Free parameters [SI] at x = ln(theta / theta_0)."""
        return self.theta0 * np.exp(np.asarray(x, dtype=float))

    def params_at(self, x) -> Parameters:
        return self.params.replace(**dict(zip(self.free, self.theta(x).tolist(), strict=True)))

    def task(self, x):
        """The arguments of :func:`_run_point` for the point x (picklable)."""
        return (self.params_at(x).to_dict(), self.numerics, self.time_s)

    def weights(self, scale: float = 1.0) -> np.ndarray:
        """1 / sigma per sample [1/Pa] (``scale`` when the trace gives no sigma)."""
        if self.sigma_Pa is None:
            return np.full(self.time_s.shape, 1.0 / scale)
        return 1.0 / self.sigma_Pa

    def residuals_of(self, P_model: np.ndarray | None, scale: float = 1.0) -> np.ndarray:
        """Weighted residuals (P_model - P) / sigma; a model failure gives a large constant."""
        if P_model is None:
            return np.full(self.time_s.shape, 1.0e3 * max(float(np.ptp(self.pressure_Pa)), 1.0)
                           * self.weights(scale).max())
        return (P_model - self.pressure_Pa) * self.weights(scale)


def trace_warnings(trace: pd.DataFrame, params: Parameters,
                   model_peak_Pa: float | None = None) -> list[str]:
    """Warnings for a trace whose pressure is probably in the wrong unit.

    Checks (in Pa): a peak below 1 Pa; a peak above the moduli (max of K_u = K + b^2 M and M);
    and, given the model's peak at the starting parameters, a ratio close to a unit factor
    (1000: kPa/Pa, 6895: psi/Pa, 1e5: bar/Pa, 1e6: MPa/Pa) or off by more than 30x.
    """
    peak = float(np.nanmax(np.abs(trace["pressure_Pa"].to_numpy(dtype=float))))
    unit = trace.attrs.get("pressure_unit", "Pa") or "Pa"
    out = []
    moduli = max(params.K_u, params.M)
    if peak < 1.0:
        out.append(f"peak P_inj = {peak:.3g} Pa is below 1 Pa: the pressure column is probably in "
                   f"MPa, bar or kPa but read as {unit}; check the unit in its header.")
    elif peak > moduli:
        out.append(f"peak P_inj = {peak:.3g} Pa exceeds the moduli (K + b^2 M = "
                   f"{params.K_u:.3g} Pa, M = {params.M:.3g} Pa): the pressure is probably in Pa "
                   f"but read as {unit} (e.g. kPa); check the unit in its header.")
    if model_peak_Pa and model_peak_Pa > 0 and peak > 0:
        ratio = peak / model_peak_Pa
        for factor, name in ((1e3, "kPa"), (6894.76, "psi"), (1e5, "bar"), (1e6, "MPa")):
            for r, how in ((ratio, f"Pa read as {name}"), (1 / ratio, f"{name} read as Pa")):
                if abs(math.log(r / factor)) < math.log(2.0):
                    out.append(f"the trace's peak ({peak:.3g} Pa) is {r:.3g}x "
                               f"{'above' if r == ratio else 'below'} the model's "
                               f"({model_peak_Pa:.3g} Pa): probably {how}; check the unit "
                               "in its header.")
        if not out and abs(math.log(ratio)) > math.log(30.0):
            out.append(f"the trace's peak ({peak:.3g} Pa) differs from the model's "
                       f"({model_peak_Pa:.3g} Pa) by {ratio:.3g}x: check the units and the case.")
    return out
