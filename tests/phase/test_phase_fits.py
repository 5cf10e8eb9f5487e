"""Fits of the phase diagram recover known laws; the crossover algebra is exact."""

import math

import numpy as np
import pytest
from scipy import stats

from photoporo import phase as pdg


def _power_data(rng, n=25, A=0.73, B=0.17, noise=0.05):
    q = np.geomspace(0.05, 20.0, n)
    y = A * q**B * np.exp(noise * rng.standard_normal(n))
    return q, y


def _grid():
    eta = np.array(pdg.EXPERIMENT_ETA_O)
    Q = np.geomspace(5, 220, 8) * pdg.ML_PER_MIN
    E, QQ = np.meshgrid(eta, Q, indexing="ij")
    return E.ravel(), QQ.ravel()


def test_power_law_recovers_known_law_within_its_interval(rng):
    q, y = _power_data(rng)
    fit = pdg.fit_power_law(q, y)
    assert fit.A_ci[0] < 0.73 < fit.A_ci[1]
    assert fit.B_ci[0] < 0.17 < fit.B_ci[1]
    # the interval is of the size the noise implies: se(B) = sigma / sqrt(sum (log q - mean)^2)
    lq = np.log(q)
    se_expected = 0.05 / math.sqrt(((lq - lq.mean()) ** 2).sum())
    assert fit.B_stderr == pytest.approx(se_expected, rel=0.5)
    assert fit.n == 25 and fit.dof == 23


def test_power_law_exact_data_gives_exact_coefficients():
    q = np.geomspace(0.1, 10, 7)
    fit = pdg.fit_power_law(q, 2.5 * q**-0.4)
    assert fit.A == pytest.approx(2.5, rel=1e-12)
    assert fit.B == pytest.approx(-0.4, abs=1e-12)
    assert fit.r_squared == pytest.approx(1.0)


def test_power_law_interval_coverage_is_nominal(rng):
    """Over 400 synthetic data sets the 95 % intervals hold the truth about 95 % of the time.

    The count of covering intervals is Binomial(400, 0.95): mean 380, sd 4.4; a band of
    +-4 sd (362..398) fails by chance with probability < 1e-4.
    """
    hits_A = hits_B = 0
    for _ in range(400):
        q, y = _power_data(rng, n=10, noise=0.1)
        fit = pdg.fit_power_law(q, y)
        hits_A += fit.A_ci[0] < 0.73 < fit.A_ci[1]
        hits_B += fit.B_ci[0] < 0.17 < fit.B_ci[1]
    assert 362 <= hits_A <= 398
    assert 362 <= hits_B <= 398


def test_power_law_band_contains_truth(rng):
    q, y = _power_data(rng)
    fit = pdg.fit_power_law(q, y)
    lo, hi = fit.interval(q)
    assert np.all(lo < fit.predict(q)) and np.all(fit.predict(q) < hi)
    # the band at the centre of the data equals the CI of the mean of log y there
    t = stats.t.ppf(0.975, fit.dof)
    qc = np.exp(np.log(q).mean())
    lo_c, hi_c = fit.interval(np.array([qc]))
    assert math.log(hi_c[0] / lo_c[0]) / 2 == pytest.approx(
        t * fit.residual_std / math.sqrt(q.size), rel=1e-9)


def test_power_law_drops_nonpositive_and_nan():
    q = np.array([0.1, 1.0, 10.0, -1.0, np.nan, 5.0])
    y = np.array([1.0, 2.0, 4.0, 1.0, 1.0, 0.0])
    fit = pdg.fit_power_law(q, y)
    assert fit.n == 3


@pytest.mark.parametrize(("x", "y", "match"), [
    ([1.0, 2.0], [1.0, 2.0], "2 usable points"),
    ([1.0, 1.0, 1.0], [1.0, 2.0, 3.0], "all x are equal"),
    ([1.0, 2.0, 3.0], [1.0, 2.0], "different lengths"),
])
def test_fit_bad_input_messages(x, y, match):
    with pytest.raises(ValueError, match=match):
        pdg.fit_power_law(x, y)


def test_confidence_out_of_range():
    with pytest.raises(ValueError, match=r"confidence = 1.5 is out of range; valid range is"):
        pdg.fit_linear([0, 1, 2], [0, 1, 2], confidence=1.5)


def test_linear_fit_recovers_known_law(rng):
    C = np.linspace(0.0, 0.046, 20)
    y = 28.23 * C + 0.37 + 0.05 * rng.standard_normal(C.size)
    fit = pdg.fit_linear(C, y)
    assert fit.alpha_ci[0] < 28.23 < fit.alpha_ci[1]
    assert fit.beta_ci[0] < 0.37 < fit.beta_ci[1]
    # textbook standard errors of simple regression
    s = fit.residual_std
    sxx = ((C - C.mean()) ** 2).sum()
    assert fit.alpha_stderr == pytest.approx(s / math.sqrt(sxx), rel=1e-10)
    assert fit.beta_stderr == pytest.approx(
        s * math.sqrt(1 / C.size + C.mean() ** 2 / sxx), rel=1e-10)


def test_linear_interval_coverage_is_nominal(rng):
    C = np.linspace(0.0, 0.046, 8)
    hits_a = hits_b = 0
    for _ in range(400):
        y = 28.23 * C + 0.37 + 0.1 * rng.standard_normal(C.size)
        fit = pdg.fit_linear(C, y)
        hits_a += fit.alpha_ci[0] < 28.23 < fit.alpha_ci[1]
        hits_b += fit.beta_ci[0] < 0.37 < fit.beta_ci[1]
    assert 362 <= hits_a <= 398
    assert 362 <= hits_b <= 398


def test_fit_round_trip_through_dict(rng):
    q, y = _power_data(rng)
    fit = pdg.fit_power_law(q, y)
    again = pdg.PowerLawFit.from_dict(fit.to_dict())
    assert again.A == fit.A and again.B == fit.B
    np.testing.assert_array_equal(again.cov, fit.cov)
    lin = pdg.fit_linear([0, 0.01, 0.02, 0.03], [0.4, 0.6, 0.97, 1.2])
    assert pdg.LinearFit.from_dict(lin.to_dict()).alpha == lin.alpha




def test_collapse_test_accepts_a_law_in_q_tilde(rng):
    E, Q = _grid()
    qt = pdg.q_tilde(E, Q, 1e-10, 1.49e6, 0.053)
    y = 0.73 * qt**0.17 * np.exp(0.02 * rng.standard_normal(qt.size))
    res = pdg.collapse_test(E, Q, y)
    assert res.collapses
    assert res.b_Q_ci[0] < 0.17 < res.b_Q_ci[1]
    assert res.b_eta_ci[0] < 0.17 < res.b_eta_ci[1]


def test_collapse_test_rejects_a_law_in_Q_only(rng):
    E, Q = _grid()
    y = 0.5 * (Q / Q.min()) ** 0.17 * np.exp(0.02 * rng.standard_normal(Q.size))
    res = pdg.collapse_test(E, Q, y)
    assert not res.collapses
    assert res.p_value < 1e-6
    assert res.b_eta_ci[0] < 0.0 < res.b_eta_ci[1]


def test_collapse_test_false_rejection_rate_is_nominal(rng):
    """Under H0 (a law in q~), H0 is rejected about 5 % of the time (Binomial(300, .05):
    mean 15, sd 3.8; accept 2..33)."""
    E, Q = _grid()
    qt = pdg.q_tilde(E, Q, 1e-10, 1.49e6, 0.053)
    rejected = 0
    for _ in range(300):
        y = 0.73 * qt**0.17 * np.exp(0.05 * rng.standard_normal(qt.size))
        rejected += not pdg.collapse_test(E, Q, y).collapses
    assert 2 <= rejected <= 33
