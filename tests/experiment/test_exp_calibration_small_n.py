"""The stress-optic calibration's F and its interval at small n, against scipy.

A mutation test replaced the Student-t quantile of the F interval by the normal one and no
test saw it: every calibration test has 30 or more points, where t and z differ by 4 %. At
n = 5 they differ by 30 % (t_{0.975,3} = 3.18 against 1.96), so the reference here is scipy:
``scipy.stats.linregress`` (slope, its standard error, with an intercept) and
``scipy.optimize.curve_fit`` (weighted, through the origin, covariance scaled by the residual
variance), with the t quantile of n - p degrees of freedom. Both are exact computations of the
same estimator: they agree to round-off (rtol 1e-9; 1e-7 for curve_fit's iterative
solution).
"""

import numpy as np
import pytest
from scipy import optimize, stats

from photoporo.experiment.photoelastic.calibration import fit_F

TH = np.array([120.0, 260.0, 410.0, 530.0, 790.0])  # |delta sigma'| [Pa]
I_ = np.array([2.1, 3.0, 4.9, 5.2, 8.8])  # intensities [counts], scattered about 0.01 th + 1


def test_interval_with_an_intercept_matches_linregress():
    fit = fit_F(I_, TH, intercept=True, confidence=0.95)
    ref = stats.linregress(TH, I_)
    t = stats.t.ppf(0.975, TH.size - 2)
    assert fit["F"] == pytest.approx(ref.slope, rel=1e-9)
    assert fit["F_std"] == pytest.approx(ref.stderr, rel=1e-9)
    assert fit["intercept_std"] == pytest.approx(ref.intercept_stderr, rel=1e-9)
    assert fit["ci_low"] == pytest.approx(ref.slope - t * ref.stderr, rel=1e-9)
    assert fit["ci_high"] == pytest.approx(ref.slope + t * ref.stderr, rel=1e-9)
    assert fit["dof"] == 3


def test_weighted_interval_through_the_origin_matches_curve_fit():
    w = np.array([40.0, 25.0, 60.0, 10.0, 30.0])  # pixel counts of the bins
    fit = fit_F(I_, TH, weights=w, confidence=0.9)
    popt, pcov = optimize.curve_fit(lambda x, F: F * x, TH, I_, p0=[0.01],
                                    sigma=1.0 / np.sqrt(w), absolute_sigma=False)
    se = float(np.sqrt(pcov[0, 0]))
    t = stats.t.ppf(0.95, TH.size - 1)
    assert fit["F"] == pytest.approx(popt[0], rel=1e-9)
    assert fit["F_std"] == pytest.approx(se, rel=1e-7)
    assert fit["ci_high"] - fit["F"] == pytest.approx(t * se, rel=1e-7)
