"""The fit's covariance, standard errors and intervals at few degrees of freedom, against an
independent Gauss-Newton computation."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from photoporo import Parameters
from photoporo.fit import fit_trace, model_pressure

sys.path.insert(0, str(Path(__file__).parent))
from fit_support import COARSE, synthetic_trace  # noqa: E402

TRUE = Parameters.paper()
FREE = ("M", "c_sys")


def _jacobian(params, times):
    """dP(t_i)/d ln theta_j [Pa] by central differences (step 1e-2 in ln theta; before the
    breakthrough P is smooth in theta: steps 1e-3 to 3e-2 agree to 0.2 %), from
    model_pressure alone."""
    num = COARSE.replace(t_end=float(times[-1]), output_times=tuple(times))
    cols = []
    for name in FREE:
        v = getattr(params, name)
        up = model_pressure(params.replace(**{name: v * math.exp(1e-2)}), num, times)
        dn = model_pressure(params.replace(**{name: v * math.exp(-1e-2)}), num, times)
        cols.append((up - dn) / 2e-2)
    return np.column_stack(cols)


@pytest.mark.parametrize("with_sigma", [True, False])
def test_covariance_errors_and_t_intervals_at_three_degrees_of_freedom(rng, with_sigma):
    """Five samples to 1.5 s (before the breakthrough), two free parameters: dof = 3, where
    Student's t_{0.975} = 3.18 and the normal 1.96 differ by 60 % (every other fit test has
    20 or more dof, where they differ by 4 %: a mutation test's z went unseen). At the fit's
    optimum the covariance of ln theta is (J^T W J)^-1 with W = 1/sigma^2 (sigma column) or
    s^2 (J^T J)^-1 with s^2 = sum r^2 / dof (no column); J here by central differences of
    model_pressure, the fit's own by forward differences (step 1e-2): they agree to 1.2 %;
    tolerance 3 %, far below the factors checked (t/z = 1.6; s^2 against s ~ 1e3;
    sigma^2 ~ 1e6)."""
    trace, _ = synthetic_trace(rng, TRUE, t_end=1.5, n=5, sigma_Pa=1e3, with_sigma=with_sigma)
    res = fit_trace(trace, TRUE.replace(M=1.1 * TRUE.M), COARSE, free=FREE)
    assert res.dof == 3
    t = trace["time_s"].to_numpy()
    J = _jacobian(res.params, t)
    if with_sigma:
        cov = np.linalg.inv(J.T @ J / 1e3**2)
    else:
        r = model_pressure(res.params, COARSE.replace(t_end=float(t[-1]), output_times=tuple(t)),
                           t) - trace["pressure_Pa"].to_numpy()
        cov = float(r @ r) / 3 * np.linalg.inv(J.T @ J)
    se = np.sqrt(np.diag(cov))
    np.testing.assert_allclose(np.sqrt(np.diag(res.log_cov)), se, rtol=0.03)
    np.testing.assert_allclose(res.stderr, res.value * se, rtol=0.03)
    lo, hi = res.interval(0.95)
    np.testing.assert_allclose(np.log(hi / res.value), stats.t.ppf(0.975, 3) * se, rtol=0.03)
    np.testing.assert_allclose(np.log(res.value / lo), stats.t.ppf(0.975, 3) * se, rtol=0.03)
