"""The fit recovers known parameters from synthetic noisy traces, within its intervals."""

import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from photoporo import Parameters
from photoporo.fit import fit_trace, misfit_profiles

sys.path.insert(0, str(Path(__file__).parent))
from fit_support import COARSE, synthetic_trace  # noqa: E402

TRUE = Parameters.paper()
FREE = ("M", "k0", "c_sys")


def test_recovers_three_parameters_within_their_intervals(rng):
    """Start 30 % off; the truth must lie within the 99.9 % intervals (3.4 se at 37 dof).

    One fixed noise realisation: each parameter is outside its 99.9 % interval with
    probability 1e-3 if the intervals are right (the slow test checks the 95 % coverage over
    100 realisations); the fit must also converge and leave residuals of the noise's size.
    """
    trace, _ = synthetic_trace(rng, TRUE, sigma_Pa=1e3)
    start = TRUE.replace(M=1.3 * TRUE.M, k0=0.7 * TRUE.k0, c_sys=1.3 * TRUE.c_sys)
    res = fit_trace(trace, start, COARSE, free=FREE)
    assert res.converged
    truth = np.array([getattr(TRUE, n) for n in FREE])
    z = np.abs(np.log(res.value / truth)) / np.sqrt(np.diag(res.log_cov))
    assert np.all(z < stats.t.ppf(0.9995, res.dof)), z
    assert 0.7e3 < res.rms_Pa < 1.3e3  # sqrt(chi2_37 / 40) x 1 kPa within +-30 %
    assert res.chi2 / res.dof == pytest.approx(res.rms_Pa**2 * res.time_s.size / res.dof / 1e6)
    d = res.to_dict()
    assert set(d["parameters"]["M"]) == {"value", "stderr", "initial"}
    assert d["parameters"]["k0"]["initial"] == pytest.approx(0.7e-10)
    for key in ("correlation", "chi2", "dof", "rms_Pa", "n_model_runs", "converged"):
        assert key in d
    assert d["n_model_runs"] == res.n_model_runs > 4


def test_without_a_sigma_column_sigma_is_estimated_from_the_residuals(rng):
    """No sigma column: one sigma = rms sqrt(n / dof); it estimates the noise (2 kPa) to within
    the chi-square spread (+-35 % at 38 dof, 98 % two-sided), and chi2 = dof by construction."""
    trace, _ = synthetic_trace(rng, TRUE, sigma_Pa=2e3, with_sigma=False)
    res = fit_trace(trace, TRUE.replace(M=1.2 * TRUE.M), COARSE, free=("M", "c_sys"))
    assert res.sigma_source == "residuals"
    assert 0.65 * 2e3 < res.sigma_Pa < 1.35 * 2e3
    assert res.chi2 == res.dof


def test_profiles_are_parabolas_for_a_well_determined_parameter(rng):
    """Along the linearised valley, Delta chi2 of the model matches delta^2 / C_ii within 20 %
    at +-2 se (a nearly linear problem: the noise is 0.3 % of the signal)."""
    trace, _ = synthetic_trace(rng, TRUE, sigma_Pa=1e3)
    res = fit_trace(trace, TRUE, COARSE, free=("M", "c_sys"))
    profiles = misfit_profiles(res, points=5, span=2.0)
    for pr in profiles:
        assert pr.delta_chi2[2] == pytest.approx(0.0, abs=1e-6)
        np.testing.assert_allclose(pr.delta_chi2[[0, 1, 3, 4]], pr.quadratic[[0, 1, 3, 4]],
                                   rtol=0.2)


def test_parallel_jacobian_gives_the_serial_fit_exactly(rng):
    """Columns computed in worker processes are the same runs: identical results, bit for bit."""
    trace, _ = synthetic_trace(rng, TRUE, n=15)
    kw = {"free": ("M", "c_sys"), "max_iterations": 2}
    serial = fit_trace(trace, TRUE.replace(M=1.2 * TRUE.M), COARSE, workers=1, **kw)
    parallel = fit_trace(trace, TRUE.replace(M=1.2 * TRUE.M), COARSE, workers=2, **kw)
    np.testing.assert_array_equal(serial.value, parallel.value)
    np.testing.assert_array_equal(serial.log_cov, parallel.log_cov)
    assert serial.n_model_runs == parallel.n_model_runs
