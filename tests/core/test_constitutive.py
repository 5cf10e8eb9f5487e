"""Relative permeabilities, elasticity and the signed stress difference."""

import numpy as np
import pytest

from photoporo import Parameters, delta_sigma_eff, relperm_oil, relperm_water
from photoporo.constitutive import drelperm_oil, drelperm_water, lame
from photoporo.model.transport import RelativePermeability


def test_corey_end_points_and_clamps():
    S = np.array([0.0, 0.1, 0.2, 0.6, 0.8, 0.9, 1.0])
    krw = relperm_water(S, 0.2, 2.0)
    kro = relperm_oil(S, 0.2, 5.0)
    assert np.all(krw[:3] == 0.0)  # immobile below S_wc (clamped, not (S - S_wc)^2 > 0)
    assert krw[3] == pytest.approx(((0.6 - 0.2) / 0.8) ** 2)
    assert krw[-1] == 1.0
    assert kro[0] == 1.0
    assert kro[3] == pytest.approx((1 - 0.6 / 0.8) ** 5)
    assert np.all(kro[4:] == 0.0)  # immobile above 1 - S_ro


def test_derivatives_match_finite_differences():
    S = np.linspace(0.21, 0.79, 50)
    h = 1e-7
    for k, dk, args in ((relperm_water, drelperm_water, (0.2, 2.0)),
                        (relperm_oil, drelperm_oil, (0.2, 5.0))):
        fd = (k(S + h, *args) - k(S - h, *args)) / (2 * h)
        np.testing.assert_allclose(dk(S, *args), fd, rtol=1e-6, atol=1e-9)


def test_fused_mobilities_and_fractional_flow():
    p = Parameters.paper()
    kr = RelativePermeability(p)
    S = np.linspace(0.0, 1.0, 101)
    lw, lo, dlw, dlo = kr.mobilities_and_derivatives(S)
    np.testing.assert_allclose(lw, p.k0 * relperm_water(S, p.S_wc, p.a_w) / p.eta_w)
    np.testing.assert_allclose(lo, p.k0 * relperm_oil(S, p.S_ro, p.a_o) / p.eta_o)
    f, df = kr.fractional_flow_and_derivative(S)
    np.testing.assert_allclose(f, lw / (lw + lo), rtol=1e-12)
    inside = (S > 0.25) & (S < 0.79)
    h = 1e-6
    fd = (kr.fractional_flow(S + h) - kr.fractional_flow(S - h)) / (2 * h)
    np.testing.assert_allclose(df[inside], fd[inside], rtol=1e-4, atol=1e-8)
    # the inflection point sits just above S_wc for the paper's viscosity ratio
    assert p.S_wc < kr.S_inflection < p.S_wc + 0.01


def test_lame_constants():
    lam, G = lame(200e3, 0.4)
    assert lam == pytest.approx(3 * 200e3 * 0.4 / 1.4)
    assert 2 * G == pytest.approx(3 * 200e3 * 0.2 / 1.4)
    # Young's modulus and Poisson ratio back from (lambda, G)
    E = G * (3 * lam + 2 * G) / (lam + G)
    assert lam / (2 * (lam + G)) == pytest.approx(0.4)
    assert E == pytest.approx(3 * 200e3 * (1 - 2 * 0.4))


def test_signed_stress_difference_follows_the_paper():
    # hoop-dominated: positive (circumferential force chains)
    assert delta_sigma_eff(-1.0, 5.0) == 6.0
    # radial-dominated compression: negative (radial force chains)
    assert delta_sigma_eff(-5.0, -1.0) == -4.0
    # the magnitude is always the principal difference
    rng = np.random.default_rng(1)
    a, b = rng.normal(size=100), rng.normal(size=100)
    np.testing.assert_allclose(np.abs(delta_sigma_eff(a, b)), np.abs(a - b))


def test_effective_stresses_of_the_drained_cylinder_are_its_closed_form():
    """lambda eps_kk + 2G eps_rr and lambda eps_kk + 2G eps_tt of the drained cylinder's exact
    strains give its closed-form stresses 2(lambda + G) A -+ 2 G B / r^2 (derived separately in
    exact/steady.py): agreement to round-off (rtol 1e-12). A mutmut run flipped the sign of
    2G eps_rr and replaced 2G by 2/G unseen by the constitutive and cylinder tests."""
    from photoporo.constitutive import effective_stresses
    from photoporo.exact import pressurised_cylinder

    p = Parameters.paper()
    r = np.linspace(p.r0, p.R, 7)
    sol = pressurised_cylinder(r, P=1e5, r0=p.r0, R=p.R, K=p.K, nu=p.nu)
    lam, G = lame(p.K, p.nu)
    s_rr, s_tt = effective_stresses(sol.eps_rr + sol.eps_tt, sol.eps_rr, sol.eps_tt, lam, G)
    np.testing.assert_allclose(s_rr, sol.sigma_rr_eff, rtol=1e-12)
    np.testing.assert_allclose(s_tt, sol.sigma_tt_eff, rtol=1e-12)
    assert s_rr[0] == pytest.approx(-1e5, rel=1e-12)  # sigma'_rr(r0) = -P
