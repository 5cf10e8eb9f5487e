"""The fit problem: free-parameter names, the model at a trace's times, the model's exact
scaling identities (the basis of docs/fitting.md's identifiability argument), unit warnings."""

import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from photoporo import Numerics, Parameters, simulate
from photoporo.fit import model_pressure, resolve_free, trace_warnings

sys.path.insert(0, str(Path(__file__).parent))
from fit_support import COARSE  # noqa: E402


def test_free_names_and_aliases():
    p = Parameters.paper()
    assert resolve_free("M, k, c_sys*V_sys", p) == ("M", "k0", "c_sys")
    assert resolve_free(["K", "eta_o"], p) == ("K", "eta_o")


@pytest.mark.parametrize(("free", "params", "match"), [
    ("M,kk", {}, r"unknown free parameter kk; valid names are Q, eta_w"),
    ("M,M", {}, r"free parameter M is given twice"),
    ("c_sys", {"c_sys": 0.0}, r"free parameter c_sys = 0.0 is out of range; .* \(0, inf\)"),
    ("phi", {}, r"free parameter phi is bounded in \[0, 1\]"),
    ("c_sys,V_sys", {}, r"enter the model only as c_sys\*V_sys"),
    ("", {}, r"names no parameter"),
])
def test_bad_free_parameters_one_line(free, params, match):
    with pytest.raises(ValueError, match=match) as exc:
        resolve_free(free, Parameters.paper(**params))
    assert "\n" not in str(exc.value)


def test_model_at_the_trace_times_is_the_run_itself():
    """The trace's times are the run's output times: P_inj there is the run's, exactly."""
    t = np.array([0.1, 0.37, 0.9, 1.25, 2.0])
    num = COARSE.replace(t_end=2.0, output_times=tuple(t))
    ds = simulate(Parameters.paper(), num)
    P = model_pressure(Parameters.paper(), num, t)
    np.testing.assert_array_equal(P, ds.P_inj.sel(t=t).values)


def test_pressure_unit_identity_is_exact():
    """P_inj(lambda M, lambda K, c_sys / lambda, k0 / lambda) = lambda P_inj(M, K, c_sys, k0).

    Every pressure-dimensioned input scaled by lambda (k0 / eta has units m^2 / (Pa s)): the
    equations are the same in units of lambda Pa, and the step control is relative, so the
    runs take the same steps; agreement to 1e-9 relative (round-off through ~200 steps).
    """
    p = Parameters.paper()
    t = np.linspace(0.1, 3.0, 30)
    num = COARSE.replace(t_end=3.0, output_times=tuple(t))
    lam = 2.5
    P1 = model_pressure(p, num, t)
    P2 = model_pressure(p.replace(M=lam * p.M, K=lam * p.K, c_sys=p.c_sys / lam, k0=p.k0 / lam),
                        num, t)
    np.testing.assert_allclose(P2, lam * P1, rtol=1e-9)


def test_time_unit_identity_holds():
    """P_inj(mu t; Q / mu, k0 / mu) = P_inj(t; Q, k0), with every time setting scaled by mu.

    The time steps scale with mu too (dt_max = None scales by itself: it is a fraction of
    V_pore / Q), so the discrete runs take the same steps up to the
    breakthrough (agreement to 1e-9 relative); the breakthrough event is located to a fixed
    1e-4 s (not scaled), which perturbs what follows by O(1e-4 s / t_bt): 1e-4 relative after.
    """
    p = Parameters.paper()
    t = np.linspace(0.1, 3.0, 30)
    num = COARSE.replace(t_end=3.0, output_times=tuple(t))
    mu = 2.0
    num2 = num.replace(t_end=mu * 3.0, output_times=tuple(mu * t), dt_initial=mu * num.dt_initial,
                       dt_min=mu * num.dt_min,
                       dt_max=None if num.dt_max is None else mu * num.dt_max,
                       output_interval=mu * num.output_interval)
    P1 = model_pressure(p, num, t)
    P2 = model_pressure(p.replace(Q=p.Q / mu, k0=p.k0 / mu), num2, mu * t)
    t_bt = float(simulate(p, num).attrs["breakthrough_time_s"])
    assert 1.0 < t_bt < 3.0
    before = t < t_bt
    np.testing.assert_allclose(P2[before], P1[before], rtol=1e-9)
    np.testing.assert_allclose(P2, P1, rtol=1e-4)


def _trace(P, unit="Pa"):
    tr = pd.DataFrame({"time_s": np.linspace(0.1, 3, len(P)), "pressure_Pa": P})
    tr.attrs["pressure_unit"] = unit
    return tr


def test_wrong_units_are_named():
    p = Parameters.paper()
    model_peak = 300e3
    P = np.linspace(1e3, 300e3, 10)
    assert trace_warnings(_trace(P), p, model_peak) == []
    (w,) = trace_warnings(_trace(P / 1e3), p, model_peak)  # a kPa column read as Pa
    assert "probably kPa read as Pa" in w
    ws = trace_warnings(_trace(P * 1e3, "kPa"), p, model_peak)  # a Pa column read as kPa
    assert any("exceeds the moduli" in w for w in ws)
    assert any("probably Pa read as kPa" in w for w in ws)
    ws = trace_warnings(_trace(P / 1e6), p, model_peak)  # MPa read as Pa
    assert any("below 1 Pa" in w for w in ws) and any("MPa read as Pa" in w for w in ws)
    (w,) = trace_warnings(_trace(P / 6894.76), p, model_peak)
    assert "psi read as Pa" in w


def test_fit_problem_rejects_a_bad_t_range():
    from photoporo.fit import FitProblem

    tr = _trace(np.linspace(1e3, 300e3, 10))
    with pytest.raises(ValueError, match=r"t_range = \(2, 1\) s is out of range"):
        FitProblem.from_trace(tr, Parameters.paper(), Numerics(), "M", t_range=(2.0, 1.0))
    with pytest.raises(ValueError, match=r"holds 2 samples"):
        FitProblem.from_trace(tr, Parameters.paper(), Numerics(), "M", t_range=(0.0, 0.5))
