"""Identifiability before breakthrough: M and k0 are strongly correlated, as the model's
exact scaling identities say (docs/fitting.md), and the fit says so."""

import sys
import warnings
from pathlib import Path

import numpy as np

from photoporo import Parameters, simulate
from photoporo.fit import constrained_combination, fit_trace, model_pressure

sys.path.insert(0, str(Path(__file__).parent))
from fit_support import COARSE, synthetic_trace  # noqa: E402

T_END = 1.5  # [s], before the breakthrough (2.1 s on this grid, checked below)


def _sensitivities_from_identities(p: Parameters, t: np.ndarray, h: float = 1e-4):
    """dP/dln M and dP/dln k0 without running the model at another M or k0.

    From the time-unit identity, s_k = t dP/dt - s_Q; from the pressure-unit identity,
    s_M + s_K - s_c - s_k = P (docs/fitting.md). dP/dt by a central difference of +-1e-3 s,
    s_Q, s_K, s_c by forward differences of the model in ln Q, ln K, ln c_sys.
    """
    num = COARSE.replace(t_end=T_END + 0.01)

    def P_at(q, times):
        return model_pressure(q, num.replace(output_times=tuple(times)), times)

    P = P_at(p, t)
    dt = 1e-3
    dPdt = (P_at(p, t + dt) - P_at(p, t - dt)) / (2 * dt)
    s = {name: (P_at(p.replace(**{name: getattr(p, name) * np.exp(h)}), t) - P) / h
         for name in ("Q", "K", "c_sys")}
    s_k = t * dPdt - s["Q"]
    s_M = P - s["K"] + s["c_sys"] + s_k
    return s_M, s_k


def test_before_breakthrough_M_and_k0_are_correlated_as_the_identities_say(rng):
    """The fit's correlation and constrained combination match the linearised theory.

    Theory: the covariance (J^T J)^-1 sigma^2 with J's columns from the scaling identities,
    at the fitted parameters (independent of the fit's own differences in M and k0).
    Tolerances: the correlation within 0.01 and the exponent of the constrained combination
    within 10 %, the size of forward-difference errors (steps 1e-2 and 1e-4 in ln theta, over
    sensitivities that change by a few % per unit of ln theta) and of the step control's
    noise; the warning must name the pair and the combination.
    """
    truth = Parameters.paper()
    ds = simulate(truth, COARSE)
    assert float(ds.attrs["breakthrough_time_s"]) > T_END + 0.3
    trace, _ = synthetic_trace(rng, truth, t_end=T_END, n=30, sigma_Pa=1e3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the fit reports through its result, not warnings
        res = fit_trace(trace, truth.replace(M=1.1 * truth.M, k0=0.9 * truth.k0), COARSE,
                        free=("M", "k0"))
    rho = res.correlation[0, 1]
    assert rho > 0.95
    s_M, s_k = _sensitivities_from_identities(res.params, res.time_s)
    J = np.column_stack([s_M, s_k]) / 1e3
    cov = np.linalg.inv(J.T @ J)
    rho_theory = cov[0, 1] / np.sqrt(cov[0, 0] * cov[1, 1])
    assert abs(rho - rho_theory) < 0.01, (rho, rho_theory)
    e_fit, _ = constrained_combination(res.log_cov, 0, 1)
    e_theory, _ = constrained_combination(cov, 0, 1)
    assert abs(e_fit - e_theory) < 0.1 * abs(e_theory), (e_fit, e_theory)
    (w,) = [w for w in res.warnings if "strongly correlated" in w]
    assert w.startswith("M and k0 are strongly correlated (rho = +0.9")
    assert "the trace constrains M * k0^" in w
