"""The crossover q~*(C): exact algebra, the paper's printed coefficients, its band."""

import math

import numpy as np
import pytest

from photoporo import phase as pdg


def _power_data(rng, n=25, A=0.73, B=0.17, noise=0.05):
    q = np.geomspace(0.05, 20.0, n)
    y = A * q**B * np.exp(noise * rng.standard_normal(n))
    return q, y


def test_crossover_equates_the_two_laws_exactly():
    C = np.linspace(0.0, 0.05, 51)
    A, B, alpha, beta = 0.73, 0.17, 28.23, 0.37
    q = pdg.crossover(C, (alpha, beta), (A, B))
    np.testing.assert_allclose(A * q**B, alpha * C + beta, rtol=1e-12, atol=0)


def test_crossover_coefficients_match_the_papers_printed_numbers():
    a, b, n = pdg.crossover_coefficients()
    assert a == pytest.approx(38.67, abs=0.005)  # 28.23 / 0.73 = 38.671
    assert b == pytest.approx(0.51, abs=0.005)  # 0.37 / 0.73 = 0.5068
    assert n == pytest.approx(1 / 0.17, rel=1e-15)  # 5.88; the paper prints 6.0
    C = np.array([0.0, 0.012, 0.044])
    np.testing.assert_allclose(pdg.crossover(C), (a * C + b) ** n, rtol=1e-12)


def test_crossover_with_fit_objects_and_nonpositive_strength(rng):
    q, y = _power_data(rng)
    pw = pdg.fit_power_law(q, y)
    lin = pdg.fit_linear([0, 0.01, 0.02, 0.03], [0.37, 0.65, 0.94, 1.22])
    C = 0.02
    assert pdg.crossover(C, lin, pw) == pytest.approx(
        ((lin.alpha * C + lin.beta) / pw.A) ** (1 / pw.B), rel=1e-13)
    assert math.isnan(pdg.crossover(-1.0))


def test_crossover_interval_brackets_and_matches_monte_carlo(rng):
    """The delta-method band agrees with a Monte-Carlo band (fits resampled) to 20 %."""
    q, y = _power_data(rng, noise=0.05)
    pw = pdg.fit_power_law(q, y)
    C = np.linspace(0, 0.045, 10)
    lin = pdg.fit_linear(C, 28.23 * C + 0.37 + 0.03 * rng.standard_normal(C.size))
    c0 = np.array([0.02])
    lo, hi = pdg.crossover_interval(c0, lin, pw)
    mid = pdg.crossover(c0, lin, pw)
    assert lo[0] < mid[0] < hi[0]
    draws_pow = rng.multivariate_normal([pw.log_A, pw.B], pw.cov, 20000)
    draws_lin = rng.multivariate_normal([lin.alpha, lin.beta], lin.cov, 20000)
    s = draws_lin[:, 0] * 0.02 + draws_lin[:, 1]
    logq = (np.log(s) - draws_pow[:, 0]) / draws_pow[:, 1]
    mc_half = (np.quantile(logq, 0.975) - np.quantile(logq, 0.025)) / 2
    assert math.log(hi[0] / lo[0]) / 2 == pytest.approx(mc_half, rel=0.2)


def test_crossover_band_is_the_delta_method_with_correlated_power_law_coefficients(rng):
    """The band against an independent delta method: the gradient of
    log q* = (log(alpha C + beta) - log A) / B by central differences (step 1e-6, error
    ~1e-10 relative), the fits' full covariances, and the normal quantile; agreement 1e-6.

    Here q~ spans 1 to 100, so log q~ is not centred and log A and B are strongly correlated
    (the other band test centres log q~ on 0, where cov(log A, B) ~ 0 and the sign of the
    d/dB term cannot be seen: a mutation test flipped it unseen)."""
    from scipy import stats

    q = np.geomspace(1.0, 100.0, 12)
    y = 0.73 * q**0.17 * np.exp(0.05 * rng.standard_normal(q.size))
    pw = pdg.fit_power_law(q, y)
    corr = pw.cov[0, 1] / math.sqrt(pw.cov[0, 0] * pw.cov[1, 1])
    assert corr < -0.8  # the case this test is for
    C = np.linspace(0, 0.045, 10)
    lin = pdg.fit_linear(C, 28.23 * C + 0.37 + 0.03 * rng.standard_normal(C.size))
    c0 = 0.02

    def logq(alpha, beta, log_A, B):
        return (math.log(alpha * c0 + beta) - log_A) / B

    x = np.array([lin.alpha, lin.beta, pw.log_A, pw.B])
    grad = np.empty(4)
    for i in range(4):
        h = 1e-6 * abs(x[i])
        up, dn = x.copy(), x.copy()
        up[i] += h
        dn[i] -= h
        grad[i] = (logq(*up) - logq(*dn)) / (2 * h)
    cov = np.zeros((4, 4))
    cov[:2, :2], cov[2:, 2:] = lin.cov, pw.cov
    half = stats.norm.ppf(0.975) * math.sqrt(grad @ cov @ grad)
    lo, hi = pdg.crossover_interval(np.array([c0]), lin, pw)
    assert math.log(hi[0] / lo[0]) / 2 == pytest.approx(half, rel=1e-6)
    assert math.log(hi[0] * lo[0]) / 2 == pytest.approx(logq(*x), rel=1e-12)
