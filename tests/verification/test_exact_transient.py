"""Verification of the semi-analytic transient single-phase solution, independent of the simulator.

:func:`photoporo.exact.transient.single_phase_transient` (Laplace transform + fixed Talbot
inversion) is checked against

(i)   the steady closed forms of :mod:`photoporo.exact` at late time;
(ii)  a method-of-lines solve of the same PDE system written here: Chebyshev collocation in r of
      the reduced scalar equation S dp/dt + (b/H) dC/dt = kappa lap(p), with the non-local
      C(t) = l . p, integrated in time by ``solve_ivp`` (Radau);
(iii) the early-time asymptotics with c_sys > 0, P_inj ~ Q t/(c_sys V_sys), including the first
      correction and the undrained (Mandel-Cryer-like) pressure rise inside the pack;
plus the global fluid-volume balance and the boundary conditions.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.polynomial import chebyshev as cheb_poly
from scipy.integrate import solve_ivp

from photoporo.constitutive import lame
from photoporo.exact import (
    steady_radial_displacement,
    steady_radial_injection_pressure,
    steady_radial_pressure,
)
from photoporo.exact.transient import single_phase_transient, talbot_nodes

# The paper's Table 1 mechanics with water (kappa = k0/eta_w) and a small rate (linear problem:
# every field scales with Q).
PAPER = dict(Q=1.0e-8, mobility=1.0e-10 / 1.0e-3, h=1.92e-3, r0=4.0e-3, R=5.3e-2, K=200.0e3,
             nu=0.4, b=0.88, M=1.49e6, c_sys=6.0e-8, V_sys=30.0e-6)
# A different, softer, less coupled set, to make sure nothing is tuned to the paper's numbers.
OTHER = dict(Q=3.0e-7, mobility=2.0e-8, h=1.0e-3, r0=2.0e-3, R=3.0e-2, K=1.0e6, nu=0.25, b=0.6,
             M=5.0e5, c_sys=1.0e-9, V_sys=1.0e-5)
CASES = {"paper": PAPER, "other": OTHER, "paper_no_csys": {**PAPER, "c_sys": 0.0},
         "other_no_csys": {**OTHER, "c_sys": 0.0}}


def _moduli(kw):
    lam, G = lame(kw["K"], kw["nu"])
    H = lam + 2.0 * G
    S = 1.0 / kw["M"] + kw["b"] ** 2 / H
    return lam, G, H, S


def _diffusion_time(kw) -> float:
    """S R^2 / kappa [s], the pack's pressure-diffusion time."""
    return _moduli(kw)[3] * kw["R"] ** 2 / kw["mobility"]


def test_talbot_rule_inverts_known_transforms():
    """The contour rule alone: L^-1[1/s] = 1, L^-1[1/(s+1)] = e^-t, L^-1[1/s^2] = t.

    Weideman-Trefethen's optimised contour converges like exp(-1.358 N): 24 nodes reach
    round-off, which is amplified by max|exp(z) z'| ~ 1e2 over the nodes (measured: 1e-14 for
    1/s and 1/(s+1), 2e-12 for 1/s^2); asserted 1e-11.
    """
    z, w = talbot_nodes(24)
    for t in (1e-6, 0.3, 1.0, 50.0):
        s = z / t
        assert np.imag(w / s).sum() / t == pytest.approx(1.0, rel=1e-11)
        assert np.imag(w / (s + 1.0)).sum() / t == pytest.approx(math.exp(-t), abs=1e-11)
        assert np.imag(w / s**2).sum() / t == pytest.approx(t, rel=1e-11)


@pytest.mark.parametrize("name", ["paper", "other", "paper_no_csys"])
def test_late_time_limit_is_steady_radial_flow(name):
    """At t = 100 S R^2/kappa the transient is exp(-100 * j^2)-small, so the solution must equal
    the steady closed forms (pressure, injection pressure and displacement) to round-off; 1e-9
    relative allows for the Talbot round-off (1e-12) and the mild cancellation in the
    displacement integral at small |s|.
    """
    kw = CASES[name]
    r = np.linspace(kw["r0"], kw["R"], 23)
    t = 100.0 * _diffusion_time(kw)
    sol = single_phase_transient([t], r, **kw)
    P = steady_radial_injection_pressure(Q=kw["Q"], mobility=kw["mobility"], h=kw["h"],
                                         r0=kw["r0"], R=kw["R"])
    assert sol["P_inj"][0] == pytest.approx(P, rel=1e-9)
    p_ss = steady_radial_pressure(r, P=P, r0=kw["r0"], R=kw["R"])
    np.testing.assert_allclose(sol["p"][0], p_ss, rtol=0, atol=1e-9 * P)
    u_ss = steady_radial_displacement(r, P=P, r0=kw["r0"], R=kw["R"], K=kw["K"], nu=kw["nu"],
                                      b=kw["b"])
    np.testing.assert_allclose(sol["u_r"][0], u_ss, rtol=0, atol=1e-9 * np.abs(u_ss).max())


@pytest.mark.parametrize("name", ["paper", "other_no_csys"])
def test_boundary_conditions_and_constitutive_identities(name):
    """p(r0) = P_inj, p(R) = u(R) = 0, sigma_rr(r0) = C - 2G u(r0)/r0 = -P_inj and
    (lambda + 2G) eps_kk - b p = C at every radius, at early, middle and late times.
    These hold exactly in the Laplace domain, so only the inversion round-off (~1e-12 of the
    field scale) remains; 1e-10 is asserted.
    """
    kw = CASES[name]
    _, G, H, _ = _moduli(kw)
    Td = _diffusion_time(kw)
    r = np.geomspace(kw["r0"], kw["R"], 17)
    sol = single_phase_transient(Td * np.array([1e-4, 1e-2, 0.3, 3.0]), r, **kw)
    P = sol["P_inj"]
    assert np.all(P > 0)
    np.testing.assert_allclose(sol["p"][:, 0], P, rtol=1e-10)
    np.testing.assert_allclose(sol["p"][:, -1], 0.0, atol=1e-10 * P.max())
    u_scale = np.abs(sol["u_r"]).max()
    np.testing.assert_allclose(sol["u_r"][:, -1], 0.0, atol=1e-10 * u_scale)
    sigma_rr0 = sol["C"] - 2.0 * G * sol["u_r"][:, 0] / kw["r0"]
    np.testing.assert_allclose(sigma_rr0, -P, rtol=1e-10)
    C_r = H * sol["eps_kk"] - kw["b"] * sol["p"]
    np.testing.assert_allclose(C_r, np.broadcast_to(sol["C"][:, None], C_r.shape), rtol=0,
                               atol=1e-10 * P.max())


@pytest.mark.parametrize("name", ["paper", "other", "other_no_csys"])
def test_fluid_volume_balance(name):
    """The fluid stored in the pack equals what left the syringe system minus the outflow:

    .. math:: \\int_{r_0}^{R}\\left(b\\,\\epsilon_{kk} + \\frac{p}{M}\\right) 2\\pi r h\\,dr
              = Q t - c_{sys}V_{sys}P_{inj}(t) - V_{out}(t).

    Holds exactly for the continuum solution; the check integrates the returned fields with
    Gauss-Legendre panels graded towards both walls (where the diffusion layers are), which
    resolves them to ~1e-11 of Q t at the times used; asserted 1e-8 of Q t.
    """
    kw = CASES[name]
    Td = _diffusion_time(kw)
    t = Td * np.array([1e-4, 1e-2, 0.3, 3.0])
    x, wq = np.polynomial.legendre.leggauss(40)
    g = np.geomspace(1e-6, 0.5, 14)
    frac = np.concatenate([[0.0], g, 1.0 - g[::-1][1:], [1.0]])
    edges = kw["r0"] + (kw["R"] - kw["r0"]) * frac
    lo, hi = edges[:-1], edges[1:]
    r = (0.5 * (hi - lo)[:, None] * x + 0.5 * (lo + hi)[:, None]).ravel()
    w = (0.5 * (hi - lo)[:, None] * wq).ravel()
    sol = single_phase_transient(t, r, **kw)
    zeta = kw["b"] * sol["eps_kk"] + sol["p"] / kw["M"]
    stored = (zeta * 2.0 * math.pi * r * kw["h"] * w).sum(axis=1)
    injected = kw["Q"] * t - kw["c_sys"] * kw["V_sys"] * sol["P_inj"] - sol["V_out"]
    err = (stored - injected) / (kw["Q"] * t)
    assert np.all(np.abs(err) <= 1e-8), err
    assert np.all(sol["V_out"][1:] > 0)


# --------------------------------------------------------------------------------------------
# (ii) an independent method-of-lines solve
# --------------------------------------------------------------------------------------------
def _cheb(n):
    """Chebyshev-Lobatto differentiation matrix and points on [-1, 1] (Trefethen, SMM ch. 6)."""
    x = np.cos(np.pi * np.arange(n + 1) / n)
    c = np.hstack([2.0, np.ones(n - 1), 2.0]) * (-1.0) ** np.arange(n + 1)
    dx = x[:, None] - x[None, :]
    D = np.outer(c, 1.0 / c) / (dx + np.eye(n + 1))
    return D - np.diag(D.sum(axis=1)), x


def _clenshaw_curtis(n):
    """Clenshaw-Curtis weights on the points cos(pi j/n) of [-1, 1] (Trefethen, SMM ch. 12)."""
    theta = np.pi * np.arange(n + 1) / n
    w = np.zeros(n + 1)
    v = np.ones(n - 1)
    if n % 2 == 0:
        w[0] = w[n] = 1.0 / (n * n - 1)
        for k in range(1, n // 2):
            v -= 2.0 * np.cos(2 * k * theta[1:-1]) / (4 * k * k - 1)
        v -= np.cos(n * theta[1:-1]) / (n * n - 1)
    else:
        w[0] = w[n] = 1.0 / n**2
        for k in range(1, (n - 1) // 2 + 1):
            v -= 2.0 * np.cos(2 * k * theta[1:-1]) / (4 * k * k - 1)
    w[1:-1] = 2.0 * v / n
    return w


def method_of_lines(t_out, r_out, *, Q, mobility, h, r0, R, K, nu, b, M, c_sys, V_sys, n=48,
                    rtol=1e-10):
    """Chebyshev-collocation method of lines for the reduced single-phase problem.

    Unknown p at the Chebyshev points x_0 = r0, ..., x_n = R (p_n = 0). With
    C = -(H r0^2 p_0 + 2 G b J)/(H r0^2 + 2 G (R^2 - r0^2)/2), J = int r p dr (Clenshaw-Curtis),
    the interior rows are S dp_i/dt + (b/H) dC/dt = kappa (p'' + p'/r)_i, and the port row is
    c_sys V_sys dp_0/dt = Q + 2 pi r0 h kappa p'(r0); with c_sys V_sys = 0 that row is the
    algebraic flux condition and p_0 is eliminated, the initial state being the one with zero
    fluid content (p jumps at t = 0+ only at the port node). The linear ODE system is integrated
    with Radau. Returns (P_inj, p(r_out), u(r_out)) per output time, u from
    r u = -(C (R^2 - r^2)/2 + b int_r^R s p ds)/H with the Chebyshev interpolant.
    """
    lam, G = lame(K, nu)
    H = lam + 2.0 * G
    S = 1.0 / M + b * b / H
    cV = c_sys * V_sys
    D, xs = _cheb(n)
    x = r0 + (R - r0) * (xs[::-1] + 1.0) / 2.0  # ascending, x[0] = r0
    D = D[::-1, ::-1] * 2.0 / (R - r0)
    w = _clenshaw_curtis(n)[::-1] * (R - r0) / 2.0
    A2 = 0.5 * (R * R - r0 * r0)
    den = H * r0 * r0 + 2.0 * G * A2
    ell = -2.0 * G * b * w * x / den
    ell[0] -= H * r0 * r0 / den  # C = ell . p
    lap = mobility * (D @ D + D / x[:, None])
    if cV > 0.0:
        T = np.eye(n + 1)[:, :n]  # p = T y + c0
        c0 = np.zeros(n + 1)
        mass = np.zeros((n, n))
        stiff = np.zeros((n, n))
        g = np.zeros(n)
        mass[0, 0] = cV
        stiff[0] = 2.0 * math.pi * r0 * h * mobility * D[0, :n]
        g[0] = Q
        mass[1:] = (b / H) * ell[:n]
        mass[1:, 1:] += S * np.eye(n - 1)
        stiff[1:] = lap[1:n, :n]
        y0 = np.zeros(n)
    else:
        T = np.zeros((n + 1, n - 1))
        T[1:n] = np.eye(n - 1)
        T[0] = -D[0, 1:n] / D[0, 0]
        c0 = np.zeros(n + 1)
        c0[0] = -Q / (2.0 * math.pi * r0 * h * mobility) / D[0, 0]
        mass = S * np.eye(n - 1) + (b / H) * (ell @ T)[None, :]
        stiff = lap[1:n] @ T
        g = lap[1:n] @ c0
        y0 = -np.linalg.solve(mass, (b / H) * (ell @ c0) * np.ones(n - 1))
    A = np.linalg.solve(mass, stiff)
    gg = np.linalg.solve(mass, g)
    p_scale = Q * math.log(R / r0) / (2.0 * math.pi * h * mobility)
    sol = solve_ivp(lambda _t, y: A @ y + gg, (0.0, float(np.max(t_out))), y0, method="Radau",
                    jac=A, t_eval=np.asarray(t_out, dtype=float), rtol=rtol,
                    atol=1e-13 * p_scale)
    assert sol.success
    P_out, p_out, u_out = [], [], []
    for k in range(len(t_out)):
        p = T @ sol.y[:, k] + c0
        C = ell @ p
        p_fit = cheb_poly.Chebyshev.fit(x, p, n, domain=[r0, R])
        sp_int = cheb_poly.Chebyshev.fit(x, x * p, n, domain=[r0, R]).integ(lbnd=R)
        J = -sp_int(r_out)  # int_r^R s p ds
        P_out.append(p[0])
        p_out.append(p_fit(r_out))
        u_out.append(-(C * 0.5 * (R * R - r_out**2) + b * J) / (H * r_out))
    return np.array(P_out), np.array(p_out), np.array(u_out)


@pytest.mark.parametrize("name", ["paper", "other", "paper_no_csys", "other_no_csys"])
def test_against_method_of_lines(name):
    """Laplace/Talbot solution vs a Chebyshev (n = 48) method of lines with Radau (rtol 1e-10,
    1e-9 without system compressibility, where the sqrt(t) start makes Radau slow).

    Measured while writing this test: the two agree to ~3e-10 relative for n = 48 (the spectral
    error is 2e-8 at n = 32 and 1e-10 at n = 64, so the comparison is limited by the
    method of lines). Asserted: 1e-7 relative to the field's maximum, for P_inj, p and u_r at
    radii across the pack and at times from 1e-2 to 2 diffusion times S R^2/kappa.
    """
    kw = CASES[name]
    Td = _diffusion_time(kw)
    t = Td * np.array([1e-2, 0.1, 0.5, 2.0])
    r = np.linspace(kw["r0"], kw["R"], 21)
    rtol = 1e-10 if kw["c_sys"] > 0 else 1e-9
    P_mol, p_mol, u_mol = method_of_lines(t, r, **kw, rtol=rtol)
    ex = single_phase_transient(t, r, **kw)
    np.testing.assert_allclose(ex["P_inj"], P_mol, rtol=1e-7)
    for k in range(len(t)):
        np.testing.assert_allclose(ex["p"][k], p_mol[k], rtol=0, atol=1e-7 * ex["P_inj"][k])
        u_scale = np.abs(ex["u_r"][k]).max()
        np.testing.assert_allclose(ex["u_r"][k], u_mol[k], rtol=0, atol=1e-7 * u_scale)


# --------------------------------------------------------------------------------------------
# (iii) early time with system compressibility
# --------------------------------------------------------------------------------------------
def _undrained_ratio(kw) -> float:
    """Interior pressure / port pressure just after the start, beta_u [-].

    Away from the thin diffusion layers at r0 and R the pack is undrained,
    S dp/dt = -(b/H) dC/dt, so p = -(b/(H S)) C uniformly, and with
    C = -(H r0^2 P + 2 G b J)/(H r0^2 + 2 G A2), J ~ A2 p, A2 = (R^2 - r0^2)/2:

    .. math:: \\beta_u = \\frac{b r_0^2}{S H r_0^2 + 2 G A_2/M}.
    """
    _, G, H, S = _moduli(kw)
    A2 = 0.5 * (kw["R"] ** 2 - kw["r0"] ** 2)
    return kw["b"] * kw["r0"] ** 2 / (S * H * kw["r0"] ** 2 + 2.0 * G * A2 / kw["M"])


def test_early_time_injection_pressure_is_syringe_compression():
    """For t -> 0 with c_sys > 0 the pack takes no fluid yet, so P_inj ~ Q t / (c_sys V_sys).

    The first correction comes from the diffusion layer at the port, driven by P_inj - p_u with
    p_u = beta_u P_inj (undrained interior, see :func:`_undrained_ratio`): for P_inj = alpha t
    the flux into a half-space of storage S is 2 kappa (1 - beta_u) alpha sqrt(t/(pi c)),
    c = kappa/S, so

    .. math:: 1 - \\frac{c_{sys}V_{sys}P_{inj}}{Q t} \\simeq d(t) =
              \\frac{4}{3}(1-\\beta_u)\\frac{2\\pi r_0 h}{c_{sys}V_{sys}}
              \\sqrt{\\frac{\\kappa S t}{\\pi}},

    with a relative error O(sqrt(t)) (curvature of the port and the next order of the
    syringe-pack exchange). Asserted: the ratio tends to 1, the correction to d(t) within
    1e-3 at t = 1e-10 s and 2 % at 1e-6 s (measured 6e-5 and 6e-3), and the interior pressure
    to beta_u within 1e-4 at 1e-12 s.
    """
    kw = PAPER
    _, _, _, S = _moduli(kw)
    cV = kw["c_sys"] * kw["V_sys"]
    t = np.array([1e-12, 1e-10, 1e-8, 1e-6])
    mid = 0.5 * (kw["r0"] + kw["R"])
    sol = single_phase_transient(t, np.array([kw["r0"], mid]), **kw)
    ratio = sol["P_inj"] * cV / (kw["Q"] * t)
    assert np.all(np.diff(ratio) < 0) and 0.0 < ratio[-1] < 1.0
    beta_u = _undrained_ratio(kw)
    d = (4.0 / 3.0) * (1.0 - beta_u) * (2.0 * math.pi * kw["r0"] * kw["h"] / cV) * np.sqrt(
        kw["mobility"] * S * t / math.pi)
    rel = (1.0 - ratio) / d
    assert abs(ratio[0] - 1.0) < 2e-5
    assert abs(rel[1] - 1.0) < 1e-3
    assert abs(rel[3] - 1.0) < 2e-2
    assert sol["p"][0, 1] / sol["P_inj"][0] == pytest.approx(beta_u, rel=1e-4)


def test_input_validation():
    with pytest.raises(ValueError, match="nu"):
        single_phase_transient([1.0], [0.01], **{**PAPER, "nu": 0.5})
    with pytest.raises(ValueError, match="r must lie"):
        single_phase_transient([1.0], [0.1], **PAPER)
    with pytest.raises(ValueError, match="storage"):
        single_phase_transient([1.0], [0.01], **{**PAPER, "b": 0.0, "M": math.inf})
