"""The Michell reference of the clamped annulus, checked against three independent things.

:func:`photoporo.exact.michell.michell_annulus` is what the two-dimensional model's mechanics is
verified against (issue 18, item 2.2), so it is itself verified here:

- its axisymmetric part against the existing Lame reference
  :func:`photoporo.exact.pressurised_cylinder` (a separate implementation);
- its boundary conditions to round-off;
- the polar equilibrium equations, stress compatibility (the Laplacian of the stress sum) and
  Hooke's law of the returned displacements, by central differences of the returned fields:
  each residual must vanish at the observed order 2 under three step refinements;
- the n = 2 mode against :func:`scipy.integrate.solve_bvp` on the Navier equations in polar
  components (written out below from the textbook form, not from the closed form's exponents).
"""

import numpy as np
import pytest
from scipy.integrate import solve_bvp

from photoporo import Parameters, pressurised_cylinder
from photoporo.constitutive import lame
from photoporo.exact.michell import (
    lame_annulus,
    lame_onset_pressure,
    michell_annulus,
    michell_mode,
)

PRM = Parameters.paper()
R0, R = PRM.r0, PRM.R  # [m]
LAM, G = PRM.lam, PRM.G  # [Pa]
P0, P2 = 1.0e4, 3.0e3  # [Pa]


def _fields(r, theta, n=2, *, lam=LAM, G=G):
    if n == 2:
        return michell_annulus(r, theta, r0=R0, R=R, p0=P0, p2=P2, lam=lam, G=G)
    return michell_mode(r, theta, n, r0=R0, R=R, p_n=P2, lam=lam, G=G)


def test_axisymmetric_part_is_the_lame_cylinder():
    """Two implementations of the same closed form agree to round-off (rtol 1e-12)."""
    r = np.linspace(R0, R, 41)
    ref = pressurised_cylinder(r, P=P0, r0=R0, R=R, K=PRM.K, nu=PRM.nu)
    axi = lame_annulus(r, r0=R0, R=R, p0=P0, lam=LAM, G=G)
    full = michell_annulus(r, 0.0 * r + 0.7, r0=R0, R=R, p0=P0, p2=0.0, lam=LAM, G=G)
    for f in (axi, full):
        np.testing.assert_allclose(f["u_r"], ref.u_r, rtol=1e-12, atol=1e-12 * np.max(ref.u_r))
        np.testing.assert_allclose(f["sigma_rr"], ref.sigma_rr_eff, rtol=1e-12)
        np.testing.assert_allclose(f["sigma_tt"], ref.sigma_tt_eff, rtol=1e-12)
        assert np.max(np.abs(f["u_theta"])) == 0.0
        assert np.max(np.abs(f["sigma_rt"])) == 0.0


@pytest.mark.parametrize("nu", [0.0, 0.25, 0.4, 0.499])
@pytest.mark.parametrize("n", [2, 3, 6])
def test_boundary_conditions_to_round_off(n, nu):
    """Traction at r0 and clamping at R hold to 1e-12 of the load (nu = 0, n = 2 is the case
    where one solution has no radial part; nu -> 1/2 the nearly incompressible one)."""
    lam, g = lame(PRM.K, nu)
    theta = np.linspace(0.0, 2.0 * np.pi, 37)
    inner = _fields(np.full_like(theta, R0), theta, n, lam=lam, G=g)
    outer = _fields(np.full_like(theta, R), theta, n, lam=lam, G=g)
    load = (P0 if n == 2 else 0.0) + P2 * np.cos(n * theta)
    np.testing.assert_allclose(inner["sigma_rr"], -load, rtol=0.0, atol=1e-12 * (P0 + P2))
    np.testing.assert_allclose(inner["sigma_rt"], 0.0, atol=1e-12 * (P0 + P2))
    scale = np.max(np.abs(inner["u_r"])) + np.max(np.abs(inner["u_theta"]))
    assert scale > 0.0
    assert np.max(np.abs(outer["u_r"])) < 1e-12 * scale
    assert np.max(np.abs(outer["u_theta"])) < 1e-12 * scale


def test_shear_traction_mode_boundary_conditions_and_equilibrium():
    """A tangential traction tau sin(3 theta) on the hole: sigma_rt(r0) = -tau sin 3 theta and
    sigma_rr(r0) = 0 to 1e-12 of tau, the wall clamped to 1e-12, and equilibrium by central
    differences at order 2 (within 0.1)."""
    tau = 2.0e3
    theta = np.linspace(0.0, 2.0 * np.pi, 25)

    def f(r, t):
        return michell_mode(r, t, 3, r0=R0, R=R, p_n=0.0, tau_n=tau, lam=LAM, G=G)

    inner, outer = f(np.full_like(theta, R0), theta), f(np.full_like(theta, R), theta)
    np.testing.assert_allclose(inner["sigma_rt"], -tau * np.sin(3 * theta), atol=1e-12 * tau)
    np.testing.assert_allclose(inner["sigma_rr"], 0.0, atol=1e-12 * tau)
    scale = np.max(np.abs(inner["u_theta"]))
    assert np.max(np.abs(outer["u_r"])) + np.max(np.abs(outer["u_theta"])) < 1e-12 * scale
    r = R0 + (R - R0) * np.array([0.2, 0.5, 0.8])[:, None]
    t = np.linspace(0.1, 2.0, 5)[None, :]
    res = []
    for h in (R - R0) * np.array([0.01, 0.005, 0.0025]):
        c, rp, rm = f(r, t), f(r + h, t), f(r - h, t)
        tp, tm = f(r, t + h / r), f(r, t - h / r)
        eq_r = ((rp["sigma_rr"] - rm["sigma_rr"]) / (2 * h)
                + (tp["sigma_rt"] - tm["sigma_rt"]) / (2 * h) + (c["sigma_rr"] - c["sigma_tt"]) / r)
        eq_t = ((rp["sigma_rt"] - rm["sigma_rt"]) / (2 * h)
                + (tp["sigma_tt"] - tm["sigma_tt"]) / (2 * h) + 2 * c["sigma_rt"] / r)
        res.append(max(np.max(np.abs(eq_r)), np.max(np.abs(eq_t))))
    orders = np.log2(np.array(res[:-1]) / np.array(res[1:]))
    assert np.all(np.abs(orders - 2.0) < 0.1), orders


def _residuals(n, h):
    """Max residuals of equilibrium, compatibility and Hooke's law by central differences.

    Step h [m] in r and h / r in theta at fixed interior points; scaled by P2 / R0 (stress
    gradients), P2 / R0^2 (the Laplacian) and P2 (stresses).
    """
    r = R0 + (R - R0) * np.array([0.1, 0.25, 0.5, 0.75, 0.9])[:, None]
    t = np.linspace(0.1, 3.0, 7)[None, :]
    dt = h / r

    def at(dr=0.0, dth=0.0):
        return _fields(r + dr, t + dth, n)

    c, rp, rm, tp, tm = at(), at(h), at(-h), at(0.0, dt), at(0.0, -dt)

    def d_r(k):
        return (rp[k] - rm[k]) / (2.0 * h)

    def d_t(k):
        return (tp[k] - tm[k]) / (2.0 * dt)

    eq_r = d_r("sigma_rr") + d_t("sigma_rt") / r + (c["sigma_rr"] - c["sigma_tt"]) / r
    eq_t = d_r("sigma_rt") + d_t("sigma_tt") / r + 2.0 * c["sigma_rt"] / r
    s = {k: f["sigma_rr"] + f["sigma_tt"] for k, f in (("c", c), ("rp", rp), ("rm", rm),
                                                       ("tp", tp), ("tm", tm))}
    lap = ((s["rp"] - 2.0 * s["c"] + s["rm"]) / h**2 + (s["rp"] - s["rm"]) / (2.0 * h * r)
           + (s["tp"] - 2.0 * s["c"] + s["tm"]) / (r * dt) ** 2)
    e_rr = d_r("u_r")
    e_tt = (c["u_r"] + d_t("u_theta")) / r
    g_rt = d_t("u_r") / r + d_r("u_theta") - c["u_theta"] / r
    hooke = np.max(np.abs(np.array([
        LAM * (e_rr + e_tt) + 2.0 * G * e_rr - c["sigma_rr"],
        LAM * (e_rr + e_tt) + 2.0 * G * e_tt - c["sigma_tt"],
        G * g_rt - c["sigma_rt"]])))
    return (max(np.max(np.abs(eq_r)), np.max(np.abs(eq_t))) * R0 / P2,
            np.max(np.abs(lap)) * R0**2 / P2, hooke / P2)


@pytest.mark.parametrize("n", [2, 4])
def test_field_equations_by_central_differences_converge_at_order_two(n):
    """Each residual is the truncation error of the difference formula, O(h^2): the observed
    order over three halvings must lie in [1.9, 2.1] (the formula's order, not the closed
    form's), and at the finest step the residuals are small (< 2e-3 of the load scale)."""
    steps = (R - R0) * np.array([0.01, 0.005, 0.0025])
    res = np.array([_residuals(n, h) for h in steps])  # (steps, 3 residuals)
    orders = np.log2(res[:-1] / res[1:])
    assert np.all((orders > 1.9) & (orders < 2.1)), orders
    assert np.all(res[-1] < 2e-3), res[-1]


def _navier_bvp(n, p_n, tol):
    """The mode u_r = f(r) cos n theta, u_theta = g(r) sin n theta of Navier's equations

    G (lap u_r - u_r / r^2 - 2 / r^2 du_theta/dtheta) + (lam + G) de/dr = 0,
    G (lap u_theta - u_theta / r^2 + 2 / r^2 du_r/dtheta) + (lam + G) / r de/dtheta = 0,

    with e = f' + f / r + n g / r (times cos n theta), solved as a first-order system in
    y = (f, g, f', g'), with the traction sigma_rr(r0) = -p_n, sigma_rtheta(r0) = 0 and
    f(R) = g(R) = 0.
    """
    H = LAM + 2.0 * G

    def rhs(r, y):
        f, g, fp, gp = y
        # G (f'' + f'/r - (n^2+1) f/r^2 - 2n g/r^2) + (lam+G)(f'' + f'/r - f/r^2 + n g'/r - n g/r^2)
        fpp = -(G * (fp / r - (n**2 + 1) * f / r**2 - 2 * n * g / r**2)
                + (LAM + G) * (fp / r - f / r**2 + n * gp / r - n * g / r**2)) / H
        # G (g'' + g'/r - (n^2+1) g/r^2 - 2n f/r^2) - (lam+G) n/r (f' + f/r + n g/r)
        gpp = -(G * (gp / r - (n**2 + 1) * g / r**2 - 2 * n * f / r**2)
                - (LAM + G) * n / r * (fp + f / r + n * g / r)) / G
        return np.vstack([fp, gp, fpp, gpp])

    def bc(ya, yb):
        f, g, fp, gp = ya
        s_rr = LAM * (fp + f / R0 + n * g / R0) + 2.0 * G * fp
        s_rt = G * (-n * f / R0 + gp - g / R0)
        return np.array([s_rr + p_n, s_rt / G, yb[0], yb[1]]) / np.array([p_n, 1.0, R0, R0])

    r = R0 + (R - R0) * np.linspace(0.0, 1.0, 60) ** 2  # denser toward the port
    sol = solve_bvp(rhs, bc, r, np.zeros((4, r.size)), tol=tol, max_nodes=20000)
    assert sol.success, sol.message
    return sol


def test_n2_mode_agrees_with_solve_bvp_on_the_navier_equations():
    """solve_bvp (4th-order collocation, tol = 1e-8 on the relative collocation residual)
    resolves these smooth power laws to 1.4e-10 of the amplitude (measured, scipy 1.x); the
    bound 1e-7 is that tolerance's order with a margin of 10, and far below the O(1) error of
    a wrong exponent, shape or sign."""
    sol = _navier_bvp(2, P2, tol=1e-8)
    r = np.linspace(R0, R, 201)
    ex = michell_mode(r, 0.0, 2, r0=R0, R=R, p_n=P2, lam=LAM, G=G)
    ex_t = michell_mode(r, np.pi / 4.0, 2, r0=R0, R=R, p_n=P2, lam=LAM, G=G)  # sin 2 theta = 1
    f, g = sol.sol(r)[:2]
    scale = np.max(np.abs(ex["u_r"]))
    assert np.max(np.abs(f - ex["u_r"])) < 1e-7 * scale
    assert np.max(np.abs(g - ex_t["u_theta"])) < 1e-7 * scale


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"r0": 0.0}, "r0 = 0.0 m"),
    ({"R": 0.003}, "R = 0.003 m"),
    ({"G": -1.0}, "G = -1.0 Pa"),
    ({"lam": -2.0e6}, "lam = -2000000.0 Pa"),
])
def test_bad_input_names_the_parameter(kwargs, match):
    args = {"r0": R0, "R": R, "p0": P0, "p2": P2, "lam": LAM, "G": G} | kwargs
    with pytest.raises(ValueError, match=match):
        michell_annulus(np.array([R0]), 0.0, **args)


def test_bad_mode_and_radii_are_refused():
    with pytest.raises(ValueError, match="n = 1 is not valid"):
        michell_mode(R0, 0.0, 1, r0=R0, R=R, p_n=P2, lam=LAM, G=G)
    with pytest.raises(ValueError, match="must lie in"):
        michell_annulus(2.0 * R, 0.0, r0=R0, R=R, p0=P0, p2=P2, lam=LAM, G=G)


def test_damage_onset_pressure_is_where_the_lame_hoop_stress_reaches_sigma_c():
    """At p_c the hoop stress of the existing Lame reference at r0 equals sigma_c (1e-12),
    it is the largest principal stress there and the largest hoop stress of the annulus;
    a wall at R^2 / r0^2 <= (lambda + G) / G never puts the hole in tension (inf)."""
    sigma_c = 2.0e3
    p_c = lame_onset_pressure(sigma_c, r0=R0, R=R, lam=LAM, G=G)
    r = np.linspace(R0, R, 101)
    ref = pressurised_cylinder(r, P=p_c, r0=R0, R=R, K=PRM.K, nu=PRM.nu)
    assert ref.sigma_tt_eff[0] == pytest.approx(sigma_c, rel=1e-12)
    assert ref.sigma_rr_eff[0] < 0.0 < ref.sigma_tt_eff[0]
    assert np.argmax(ref.sigma_tt_eff) == 0
    thin = R0 * np.sqrt((LAM + G) / G) * 0.99
    assert lame_onset_pressure(sigma_c, r0=R0, R=thin, lam=LAM, G=G) == float("inf")
    with pytest.raises(ValueError, match="sigma_c = 0.0 Pa"):
        lame_onset_pressure(0.0, r0=R0, R=R, lam=LAM, G=G)
