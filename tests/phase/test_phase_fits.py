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


# ---- Student t at small n, against an independent computation (issue 12, section 5) ---------
@pytest.mark.parametrize("n", [3, 4, 5, 6])
def test_power_law_intervals_are_student_t_against_scipy_linregress(rng, n):
    """The intervals equal scipy.stats.linregress's standard errors times t_{n-2}.

    Independent: linregress computes the slope and intercept standard errors by its own
    formulas; the quantile is scipy's t.ppf. Agreement to 1e-9 relative (round-off only); a
    normal quantile (1.96 instead of t_{1, 0.975} = 12.7 at n = 3) misses by a factor > 1.1
    at every n here.
    """
    q = np.geomspace(0.1, 10.0, n)
    y = 0.7 * q**0.2 * np.exp(0.05 * rng.standard_normal(n))
    fit = pdg.fit_power_law(q, y)
    lr = stats.linregress(np.log(q), np.log(y))
    t = stats.t.ppf(0.975, n - 2)
    assert fit.B_ci[1] - fit.B == pytest.approx(t * lr.stderr, rel=1e-9)
    assert fit.B - fit.B_ci[0] == pytest.approx(t * lr.stderr, rel=1e-9)
    assert math.log(fit.A_ci[1]) - fit.log_A == pytest.approx(t * lr.intercept_stderr, rel=1e-9)
    assert fit.A_stderr == pytest.approx(fit.A * lr.intercept_stderr, rel=1e-9)
    lo, hi = fit.interval(np.array([2.0]))
    # the band of the mean at x: se^2 = s^2 (1/n + (lx - mean)^2 / Sxx), by hand
    lx = np.log(q)
    s2 = np.sum((np.log(y) - lr.intercept - lr.slope * lx) ** 2) / (n - 2)
    se = math.sqrt(s2 * (1 / n + (math.log(2.0) - lx.mean()) ** 2 / np.sum((lx - lx.mean()) ** 2)))
    assert math.log(hi[0]) - (lr.intercept + lr.slope * math.log(2.0)) == pytest.approx(
        t * se, rel=1e-9)
    assert math.log(lo[0]) == pytest.approx(lr.intercept + lr.slope * math.log(2.0) - t * se,
                                            rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("n", [3, 4, 5, 6])
def test_linear_fit_intervals_are_student_t_against_scipy_linregress(rng, n):
    """As above for sigma~'_c = alpha C + beta: alpha, beta intervals = t_{n-2} x linregress se."""
    C = np.linspace(0.0, 0.04, n)
    y = 28.0 * C + 0.4 + 0.05 * rng.standard_normal(n)
    fit = pdg.fit_linear(C, y)
    lr = stats.linregress(C, y)
    t = stats.t.ppf(0.975, n - 2)
    assert fit.alpha == pytest.approx(lr.slope, rel=1e-10)
    assert fit.alpha_ci[1] - fit.alpha == pytest.approx(t * lr.stderr, rel=1e-9)
    assert fit.beta_ci[1] - fit.beta == pytest.approx(t * lr.intercept_stderr, rel=1e-9)
    assert fit.alpha_stderr == pytest.approx(lr.stderr, rel=1e-9)


def _wald_by_reparametrisation(eta, Q, y):
    """An independent test of b_Q = b_eta: regress log y on (log Q + log eta, log Q).

    log y = c + b_eta (log Q + log eta) + d log Q with d = b_Q - b_eta: d and its standard
    error come straight from the diagonal of this design's covariance, with no covariance
    term to get right (the quantity the collapse test forms as var_Q + var_eta - 2 cov).
    """
    X = np.column_stack([np.ones_like(y), np.log(Q) + np.log(eta), np.log(Q)])
    coef, *_ = np.linalg.lstsq(X, np.log(y), rcond=None)
    r = np.log(y) - X @ coef
    dof = y.size - 3
    cov = (r @ r / dof) * np.linalg.inv(X.T @ X)
    d, se = coef[2], math.sqrt(cov[2, 2])
    return d, se, 2 * stats.t.sf(abs(d) / se, dof)


def test_collapse_test_on_an_unbalanced_design_matches_an_independent_wald_test(rng):
    """On an unbalanced design (Q and eta_o correlated) the covariance term matters.

    Balanced designs make cov(b_Q, b_eta) = 0, so a wrong sign of it cannot be seen there;
    here the rates go up with the viscosity (corr(log Q, log eta) = 0.8), and the difference,
    its standard error and the p-value must equal the reparametrised regression's to 1e-9.
    """
    eta = np.repeat([29.13, 97.1, 291.3], [6, 3, 2])
    Q = np.concatenate([np.geomspace(5, 40, 6), np.geomspace(20, 120, 3), [100.0, 220.0]])
    Q = Q * pdg.ML_PER_MIN
    assert np.corrcoef(np.log(Q), np.log(eta))[0, 1] > 0.5
    cov_design = np.cov(np.log(Q), np.log(eta))[0, 1]
    assert abs(cov_design) > 0.1  # the cross term is not negligible
    for trial in range(5):
        y = 0.7 * (eta * Q / 1e-7) ** 0.17 * Q ** (0.03 * trial) * np.exp(
            0.03 * rng.standard_normal(eta.size))
        res = pdg.collapse_test(eta, Q, y)
        d, se, p = _wald_by_reparametrisation(eta, Q, y)
        assert res.difference == pytest.approx(d, rel=1e-9, abs=1e-12)
        assert res.difference_stderr == pytest.approx(se, rel=1e-9)
        assert res.p_value == pytest.approx(p, rel=1e-7, abs=1e-12)


def test_collapse_test_false_rejection_rate_on_an_unbalanced_design(rng):
    """Under H0 (a law in q~) the test rejects about 5 % of the time on the unbalanced design.

    400 trials: the count of rejections is Binomial(400, 0.05) (mean 20, sd 4.4): the band
    [8, 34] is +-2.7 sd plus the continuity margin; with the covariance sign flipped the rate
    falls well below 2 % (the issue measured 0.2 %), below the band.
    """
    eta = np.repeat([29.13, 97.1, 291.3], [6, 3, 2])
    Q = np.concatenate([np.geomspace(5, 40, 6), np.geomspace(20, 120, 3), [100.0, 220.0]])
    Q = Q * pdg.ML_PER_MIN
    rejected = 0
    for _ in range(400):
        y = 0.7 * (eta * Q / 1e-7) ** 0.17 * np.exp(0.03 * rng.standard_normal(eta.size))
        rejected += not pdg.collapse_test(eta, Q, y).collapses
    assert 8 <= rejected <= 34
