"""Verification of the radial Buckley-Leverett (Welge) solution against closed forms.

Cases with closed-form answers (derived in docs/verification_exact.md):

* linear relative permeabilities (S_wc = S_ro = 0, a_w = a_o = 1), m = eta_w/eta_o:
  f = S/(m + (1 - m) S). m = 1: f = S, a contact discontinuity S = 1 | S_i at xi = 1.
  m > 1 (f convex): a pure shock from S = 1 at xi_f = 1. m < 1 (f concave): no shock, the
  rarefaction S(xi) = (sqrt(m/xi) - m)/(1 - m) on m <= xi <= 1/m.
* quadratic Corey (a_w = a_o = 2) from S_i = S_wc: with x = S - S_wc, L = 1 - S_wc - S_ro and
  mu = m (1 - S_wc)^2/(1 - S_ro)^2, f = x^2/(x^2 + mu (L - x)^2) and the Welge tangent from
  (S_wc, 0) touches at x_f = L sqrt(mu/(1 + mu)), xi_f = x_f/(x_f^2 + mu (L - x_f)^2).

and, for any case, the tangency and maximality of the Welge chord and the mass balance
int phi (S - S_i) dV = Q t (1 - f(S_i)) before breakthrough.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from photoporo.exact.buckley_leverett import (
    breakthrough_time,
    fractional_flow,
    fractional_flow_derivative,
    front_radius,
    saturation_of_xi,
    saturation_profile,
    welge_front,
)

PAPER_REL = dict(S_wc=0.2, S_ro=0.2, a_w=2.0, a_o=5.0)
GEOM = dict(Q=100.0e-6 / 60.0, h=1.92e-3, phi=0.4, r0=4.0e-3)


def _lin(m):
    return dict(eta_w=m, eta_o=1.0, S_wc=0.0, S_ro=0.0, a_w=1.0, a_o=1.0)


def test_fractional_flow_and_derivative():
    """f_w against its definition and f_w' against a fourth-order centred difference (step
    h = 1e-4: truncation h^4 f^(5)/30 and round-off eps f/h both ~1e-11 here; asserted 1e-8
    relative)."""
    kw = dict(eta_w=1e-3, eta_o=1e-2, **PAPER_REL)
    S = np.linspace(0.21, 0.79, 59)
    krw = ((S - 0.2) / 0.8) ** 2
    kro = (1.0 - S / 0.8) ** 5
    np.testing.assert_allclose(fractional_flow(S, **kw),
                               (krw / 1e-3) / (krw / 1e-3 + kro / 1e-2), rtol=1e-14)
    d = 1e-4

    def f(x):
        return fractional_flow(x, **kw)

    fd = (8 * (f(S + d) - f(S - d)) - (f(S + 2 * d) - f(S - 2 * d))) / (12 * d)
    np.testing.assert_allclose(fractional_flow_derivative(S, **kw), fd, rtol=1e-8, atol=1e-12)
    # clamped ends: f = 0 below S_wc (water immobile), 1 above 1 - S_ro (oil immobile)
    assert fractional_flow(0.1, **kw) == 0.0 and fractional_flow(0.9, **kw) == 1.0


@pytest.mark.parametrize("S_i", [0.0, 0.1])
def test_linear_equal_viscosities_is_a_contact_discontinuity(S_i):
    """f = S: every chord is equally steep; the solution is S = 1 for xi < 1, S_i beyond."""
    kw = _lin(1.0)
    S_f, xi_f = welge_front(**kw, S_i=S_i)
    assert S_f == pytest.approx(1.0, abs=1e-12)
    assert xi_f == pytest.approx(1.0, rel=1e-12)
    xi = np.array([0.0, 0.3, 0.999, 1.001, 2.0])
    np.testing.assert_allclose(saturation_of_xi(xi, **kw, S_i=S_i), [1, 1, 1, S_i, S_i],
                               atol=1e-12)


def test_linear_convex_is_a_pure_shock():
    """m = eta_w/eta_o = 3 > 1: f = S/(3 - 2S) is convex, the shock runs from S = 1, xi_f = 1."""
    kw = _lin(3.0)
    S_f, xi_f = welge_front(**kw)
    assert S_f == 1.0 and xi_f == pytest.approx(1.0, rel=1e-12)
    np.testing.assert_allclose(saturation_of_xi([0.5, 0.99, 1.01], **kw), [1, 1, 0], atol=1e-12)


def test_linear_concave_is_a_pure_rarefaction():
    """m = 1/3 < 1: f = S/(m + (1 - m) S) is concave, no shock; S(xi) = (sqrt(m/xi) - m)/(1 - m)
    for m <= xi <= 1/m. The bisection inverts f' to round-off (~1e-15); asserted 1e-12."""
    m = 1.0 / 3.0
    kw = _lin(m)
    S_f, xi_f = welge_front(**kw)
    assert S_f == 0.0
    assert xi_f == pytest.approx(1.0 / m, rel=1e-10)  # f'(0+) = 1/m (one-sided limit)
    xi = np.linspace(m, 1.0 / m, 41)[1:-1]
    S_exact = (np.sqrt(m / xi) - m) / (1.0 - m)
    np.testing.assert_allclose(saturation_of_xi(xi, **kw), S_exact, atol=1e-12)
    np.testing.assert_allclose(saturation_of_xi([0.0, 0.2, 3.5], **kw), [1, 1, 0], atol=1e-12)


@pytest.mark.parametrize(
    ("eta_o_over_eta_w", "S_wc", "S_ro"),
    [(10.0, 0.0, 0.0), (2.0, 0.0, 0.0), (10.0, 0.2, 0.2), (1000.0, 0.1, 0.3), (2.9e5, 0.2, 0.2)],
)
def test_quadratic_corey_welge_tangent_closed_form(eta_o_over_eta_w, S_wc, S_ro):
    """a_w = a_o = 2 from S_i = S_wc: x_f = L sqrt(mu/(1+mu)), xi_f = x_f/(x_f^2 + mu (L-x_f)^2).

    The numerical tangent is a root of the tangency residual found by Brent's method to ~1e-15;
    asserted 1e-11 relative (S_f) and 1e-10 relative (xi_f, which carries f'(S_f))."""
    m = 1.0 / eta_o_over_eta_w
    kw = dict(eta_w=1e-3, eta_o=1e-3 * eta_o_over_eta_w, S_wc=S_wc, S_ro=S_ro, a_w=2.0, a_o=2.0)
    L = 1.0 - S_wc - S_ro
    mu = m * (1.0 - S_wc) ** 2 / (1.0 - S_ro) ** 2
    x_f = L * math.sqrt(mu / (1.0 + mu))
    xi_f_exact = x_f / (x_f**2 + mu * (L - x_f) ** 2)
    S_f, xi_f = welge_front(**kw, S_i=S_wc)
    assert S_f == pytest.approx(S_wc + x_f, rel=1e-11)
    assert xi_f == pytest.approx(xi_f_exact, rel=1e-10)


CASES = {
    "moderate": dict(eta_w=1e-3, eta_o=1e-2, **PAPER_REL, S_i=0.0),
    "moderate_Si_at_Swc": dict(eta_w=1e-3, eta_o=1e-2, **PAPER_REL, S_i=0.2),
    "moderate_Si_above_Swc": dict(eta_w=1e-3, eta_o=3e-3, **PAPER_REL, S_i=0.25),
    "paper": dict(eta_w=1e-3, eta_o=291.3, **PAPER_REL, S_i=0.0),
    "quadratic": dict(eta_w=1e-3, eta_o=5e-3, S_wc=0.0, S_ro=0.0, a_w=2.0, a_o=2.0, S_i=0.0),
}


@pytest.mark.parametrize("name", list(CASES))
def test_welge_tangency_and_maximality(name):
    """At S_f the chord from (S_i, f(S_i)) is tangent, f'(S_f) = (f(S_f) - f(S_i))/(S_f - S_i),
    and no other chord is steeper (sampled on 2e5 points, geometric towards S_wc). The paper's
    ratio (2.9e5) puts S_f a few 1e-3 above S_wc, where f' changes by O(1) over 1e-4: a poor
    search would miss it. Asserted: tangency to 1e-10 relative, maximality to 1e-12."""
    kw = dict(CASES[name])
    S_i = kw.pop("S_i")
    S_f, xi_f = welge_front(**kw, S_i=S_i)
    f_i = fractional_flow(S_i, **kw)
    chord = (fractional_flow(S_f, **kw) - f_i) / (S_f - S_i)
    assert chord == pytest.approx(xi_f, rel=1e-12)
    assert fractional_flow_derivative(S_f, **kw) == pytest.approx(chord, rel=1e-10)
    S_max = 1.0 - kw["S_ro"]
    lo = max(S_i, kw["S_wc"])
    S = np.concatenate([lo + (S_max - lo) * np.geomspace(1e-9, 1.0, 100_000),
                        np.linspace(lo, S_max, 100_001)[1:]])
    S = S[S > S_i + 1e-6]
    g = (fractional_flow(S, **kw) - f_i) / (S - S_i)
    assert g.max() <= xi_f * (1.0 + 1e-12)
    # Oleinik/Lax: characteristics enter the shock, f'(S_i) <= xi_f (f'(S_i) = 0 here or less)
    assert fractional_flow_derivative(S_i, **kw) <= xi_f * (1.0 + 1e-12)


def test_paper_ratio_front_is_just_above_S_wc():
    """eta_o/eta_w = 2.9e5: f rises from 0 to 0.5 within 0.8 sqrt(eta_w/eta_o) ~ 1.5e-3 of S_wc,
    so S_f sits in (S_wc, S_wc + 0.02) and, since f(S_f) ~ 1, xi_f ~ f(S_f)/S_f ~ 1/S_f."""
    kw = dict(CASES["paper"])
    kw.pop("S_i")
    S_f, xi_f = welge_front(**kw)
    assert 0.2 < S_f < 0.22
    assert 0.98 < fractional_flow(S_f, **kw) < 1.0
    assert xi_f == pytest.approx(fractional_flow(S_f, **kw) / S_f, rel=1e-12)


def _tanh_sinh(fun, a, b, levels=7):
    """Tanh-sinh quadrature of fun on [a, b] (vectorised fun), robust to endpoint singularities
    such as S ~ S_max - c xi^(1/(a_o - 1)) at the port. Nodes x = tanh(pi/2 sinh t), |t| <= 3.2
    (the weights beyond are < 1e-15), step 2^-levels; ~1e-14 for levels >= 6."""
    h = 2.0**-levels
    tk = np.arange(-3.2 / h, 3.2 / h + 1) * h
    u = 0.5 * np.pi * np.sinh(tk)
    w = 0.5 * np.pi * np.cosh(tk) / np.cosh(u) ** 2
    dist = 2.0 / (np.exp(2.0 * np.abs(u)) + 1.0)  # 1 - |x|, without cancellation
    half = 0.5 * (b - a)
    r = np.where(u < 0, a + half * dist, b - half * dist)
    return h * half * np.sum(w * fun(r))


@pytest.mark.parametrize("name", list(CASES))
def test_mass_balance_before_breakthrough(name):
    """int_{r0}^{inf} phi (S - S_i) 2 pi r h dr = Q t (1 - f(S_i)) (water injected minus water
    pushed out ahead of the front, which moves at f(S_i) Q). Integrated numerically over the
    profile (tanh-sinh on [r0, r_f], S = S_i beyond), not through the Welge identity;
    asserted 1e-8 relative, the quadrature being ~1e-12."""
    kw = dict(CASES[name])
    S_i = kw.pop("S_i")
    t = 2.0
    r_f = float(front_radius(t, **GEOM, **kw, S_i=S_i))
    geom = dict(GEOM)

    def integrand(r):
        S = saturation_profile(r, t, **geom, **kw, S_i=S_i)
        return GEOM["phi"] * (S - S_i) * 2.0 * math.pi * r * GEOM["h"]

    stored = _tanh_sinh(integrand, GEOM["r0"], r_f)
    expected = GEOM["Q"] * t * (1.0 - fractional_flow(S_i, **kw))
    assert stored == pytest.approx(expected, rel=1e-8)
    # and the profile beyond the front is the initial state
    assert np.all(saturation_profile(np.array([r_f * 1.0001, 2 * r_f]), t, **geom, **kw,
                                     S_i=S_i) == S_i)


def test_profile_shape_monotone_and_bounded():
    """S decreases from 1 - S_ro at the port to S_f at the front, then jumps to S_i."""
    kw = dict(CASES["moderate"])
    kw.pop("S_i")
    t = 1.5
    r_f = float(front_radius(t, **GEOM, **kw))
    S_f, _ = welge_front(**kw)
    r = np.linspace(GEOM["r0"], r_f * 0.999999, 500)
    S = saturation_profile(r, t, **GEOM, **kw)
    assert S[0] == pytest.approx(0.8, abs=1e-12)
    assert np.all(np.diff(S) <= 0.0)
    assert S[-1] == pytest.approx(S_f, abs=1e-4)


def test_front_radius_and_breakthrough_time():
    """pi h phi (r_f^2 - r0^2) = xi_f Q t, and r_f(t_bt) = R."""
    kw = dict(CASES["moderate"])
    kw.pop("S_i")
    R = 5.3e-2
    _, xi_f = welge_front(**kw)
    t = np.array([0.0, 0.5, 1.0])
    r_f = front_radius(t, **GEOM, **kw)
    np.testing.assert_allclose(math.pi * GEOM["h"] * GEOM["phi"] * (r_f**2 - GEOM["r0"] ** 2),
                               xi_f * GEOM["Q"] * t, rtol=1e-13, atol=1e-20)
    t_bt = breakthrough_time(**GEOM, R=R, **kw)
    assert float(front_radius(t_bt, **GEOM, **kw)) == pytest.approx(R, rel=1e-13)
    pv = math.pi * (R**2 - GEOM["r0"] ** 2) * GEOM["h"] * GEOM["phi"]
    assert t_bt == pytest.approx(pv / (GEOM["Q"] * xi_f), rel=1e-14)


def test_bad_input():
    kw = dict(CASES["moderate"])
    kw.pop("S_i")
    with pytest.raises(ValueError, match="S_i"):
        welge_front(**kw, S_i=0.9)
    with pytest.raises(ValueError, match="eta_o"):
        welge_front(**{**kw, "eta_o": -1.0})
    with pytest.raises(ValueError, match="t ="):
        saturation_profile(np.array([0.01]), 0.0, **GEOM, **kw)
