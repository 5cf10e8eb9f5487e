"""Radial Buckley-Leverett displacement in a rigid, incompressible pack (Welge construction).

With b = 0, 1/M = 0 and c_sys = 0 the total flux is q_t = Q/(2 pi r h) and the water balance
(paper eq. 20 with the storage terms gone) reduces to

.. math::
    \\phi\\,\\partial_t S + \\frac{Q}{2\\pi h r}\\,\\partial_r f_w(S) = 0
    \\quad\\Longleftrightarrow\\quad
    \\partial_t S + Q\\,\\partial_V f_w(S) = 0,\\qquad V = \\pi h\\phi(r^2 - r_0^2),

with the fractional flow

.. math:: f_w(S) = \\frac{k_{rw}(S)/\\eta_w}{k_{rw}(S)/\\eta_w + k_{ro}(S)/\\eta_o}

and Corey relative permeabilities (:func:`photoporo.constitutive.relperm_water`,
:func:`~photoporo.constitutive.relperm_oil`). Injecting pure water (f_w = 1) into a pack at
S = S_i gives a Riemann problem whose solution depends on the injected pore volumes
:math:`\\xi = V/(Qt)` only: behind the front the rarefaction :math:`\\xi = f_w'(S)`
(S from S_max = 1 - S_ro down to S_f); a shock at :math:`\\xi_f = f_w'(S_f)
= (f_w(S_f) - f_w(S_i))/(S_f - S_i)` (Welge's tangent from (S_i, f_w(S_i))); S = S_i ahead.
The derivation is in docs/verification_exact.md.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from ..constitutive import drelperm_oil, drelperm_water, relperm_oil, relperm_water


def _check(eta_w, eta_o, S_wc, S_ro, a_w, a_o):
    for name, v in (("eta_w", eta_w), ("eta_o", eta_o), ("a_w", a_w), ("a_o", a_o)):
        if not (math.isfinite(v) and v > 0.0):
            msg = f"{name} = {v!r} is out of range; valid range is (0, inf)."
            raise ValueError(msg)
    if not (0.0 <= S_wc < 1.0 and 0.0 <= S_ro < 1.0 and S_wc + S_ro < 1.0):
        msg = (f"S_wc = {S_wc!r}, S_ro = {S_ro!r} are out of range; valid range is S_wc, S_ro "
               "in [0, 1) with S_wc + S_ro < 1.")
        raise ValueError(msg)


def fractional_flow(S, *, eta_w: float, eta_o: float, S_wc: float, S_ro: float, a_w: float,
                    a_o: float):
    """Water fractional flow f_w(S) [-] with Corey relative permeabilities.

    .. math:: f_w = \\frac{\\lambda_w}{\\lambda_w + \\lambda_o},\\quad
              \\lambda_w = k_{rw}/\\eta_w,\\ \\lambda_o = k_{ro}/\\eta_o

    Args:
        S: water saturation [-]. eta_w, eta_o: viscosities [Pa s]. S_wc: critical water
        saturation [-]. S_ro: residual oil saturation [-]. a_w, a_o: Corey exponents [-].

    Returns:
        f_w, same shape as S; 0 where k_rw = 0, 1 where k_ro = 0.
    """
    S = np.asarray(S, dtype=float)
    lw = relperm_water(S, S_wc, a_w) / eta_w
    lo = relperm_oil(S, S_ro, a_o) / eta_o
    return lw / (lw + lo)


def fractional_flow_derivative(S, *, eta_w: float, eta_o: float, S_wc: float, S_ro: float,
                               a_w: float, a_o: float):
    """Derivative df_w/dS [-] of :func:`fractional_flow`.

    .. math::
        f_w' = \\frac{\\lambda_w'\\lambda_o - \\lambda_w\\lambda_o'}{(\\lambda_w+\\lambda_o)^2}
    """
    S = np.asarray(S, dtype=float)
    lw = relperm_water(S, S_wc, a_w) / eta_w
    lo = relperm_oil(S, S_ro, a_o) / eta_o
    dlw = drelperm_water(S, S_wc, a_w) / eta_w
    dlo = drelperm_oil(S, S_ro, a_o) / eta_o
    return (dlw * lo - lw * dlo) / (lw + lo) ** 2


def welge_front(*, eta_w: float, eta_o: float, S_wc: float, S_ro: float, a_w: float, a_o: float,
                S_i: float = 0.0) -> tuple[float, float]:
    """Front (shock) saturation S_f [-] and front position xi_f [-] in injected pore volumes.

    Welge's construction: S_f maximises the chord slope from the initial state,

    .. math:: g(S) = \\frac{f_w(S) - f_w(S_i)}{S - S_i},\\qquad S_i < S \\le 1 - S_{ro},
              \\qquad \\xi_f = g(S_f) = f_w'(S_f)\\ \\text{(tangency, if } S_f < 1 - S_{ro}).

    Robust for very large viscosity ratios, where f_w jumps from 0 to ~1 within a tiny interval
    above S_wc: g is sampled on a grid that is geometric towards S_wc (down to 1e-14 of the
    mobile range) and uniform elsewhere, and the best sample is refined with a bounded Brent
    search between its neighbours (then a root of the tangency residual, when bracketed).

    Special cases: if g is largest as S -> S_i (f_w concave above S_i, no shock), S_f = S_i and
    xi_f = f_w'(S_i); if it is largest at S = 1 - S_ro (pure shock, e.g. f_w convex),
    S_f = 1 - S_ro.

    Args:
        eta_w, eta_o [Pa s]; S_wc, S_ro [-]; a_w, a_o [-]: as in :func:`fractional_flow`.
        S_i: initial water saturation [-], 0 <= S_i < 1 - S_ro (may be below S_wc).

    Returns:
        (S_f, xi_f): front saturation [-] and its position xi = pi h phi (r^2 - r0^2)/(Q t) [-].
    """
    _check(eta_w, eta_o, S_wc, S_ro, a_w, a_o)
    kw = dict(eta_w=eta_w, eta_o=eta_o, S_wc=S_wc, S_ro=S_ro, a_w=a_w, a_o=a_o)
    S_max = 1.0 - S_ro
    if not 0.0 <= S_i < S_max:
        msg = f"S_i = {S_i!r} is out of range; valid range is [0, 1 - S_ro) = [0, {S_max:g})."
        raise ValueError(msg)
    f_i = float(fractional_flow(S_i, **kw))

    def g(S):
        S = np.asarray(S, dtype=float)
        return (fractional_flow(S, **kw) - f_i) / (S - S_i)

    if S_i <= S_wc:
        # f_w(S_i) = 0: the chord f_w(S)/(S - S_i) loses no digits, so the grid may crowd
        # S_wc as closely as needed for steep (large viscosity ratio) fractional flows
        near = S_wc + (S_max - S_wc) * np.geomspace(1e-14, 1.0, 4001)
    else:
        # not closer to S_i than 1e-6 of the range, where the chord would lose digits
        near = S_i + (S_max - S_i) * np.geomspace(1e-6, 1.0, 4001)
    grid = np.concatenate([near, np.linspace(S_i, S_max, 4001)[1:]])
    grid = np.unique(grid[(grid > S_i) & (grid <= S_max)])
    gv = g(grid)
    k = int(np.argmax(gv))
    if gv[-1] >= gv[k] * (1.0 - 1e-12):
        # the chord to S_max is (within round-off) the steepest: a pure shock. This also
        # resolves the degenerate linear f_w (every chord equally steep) to the contact
        # discontinuity from S_max.
        return S_max, float(gv[-1])
    if k == grid.size - 1:
        S_f = S_max
        # a true interior maximum could hide between the last two samples only if g were
        # non-monotone there; refine to be sure
        res = minimize_scalar(lambda s: -g(s), bounds=(grid[k - 1], S_max), method="bounded",
                              options={"xatol": 1e-15 * S_max})
        if -res.fun > gv[k] * (1 + 1e-14):
            S_f = float(res.x)
        return S_f, float(g(S_f))
    if k == 0:
        # largest chord slope at the smallest sample: no shock (rarefaction down to S_i), and
        # xi_f = f_w'(S_i+) (the one-sided limit; the clamped relperm derivative vanishes at
        # S_i = S_wc itself)
        d_i = float(fractional_flow_derivative(S_i, **kw))
        return float(S_i), max(d_i, float(gv[0]))
    a, b = grid[k - 1], grid[k + 1]

    def tangency(s):
        return float(fractional_flow_derivative(s, **kw) * (s - S_i) - (fractional_flow(s, **kw)
                                                                         - f_i))

    ta, tb = tangency(a), tangency(b)
    if ta > 0.0 > tb:
        S_f = brentq(tangency, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
    else:
        res = minimize_scalar(lambda s: -g(s), bounds=(a, b), method="bounded",
                              options={"xatol": 1e-15})
        S_f = float(res.x)
    return float(S_f), float(g(S_f))


def _invert_derivative(xi, S_lo, S_hi, kw, iterations=80):
    """S in [S_lo, S_hi] with f_w'(S) = xi by vectorised bisection (f_w' decreasing there).

    xi >= f_w'(S_lo) gives S_lo, xi <= f_w'(S_hi) gives S_hi.
    """
    xi = np.asarray(xi, dtype=float)
    a = np.full(xi.shape, S_lo)
    b = np.full(xi.shape, S_hi)
    for _ in range(iterations):
        m = 0.5 * (a + b)
        above = fractional_flow_derivative(m, **kw) > xi  # root lies to the right
        a = np.where(above, m, a)
        b = np.where(above, b, m)
        if np.all(b - a <= 4 * np.finfo(float).eps * np.maximum(abs(S_hi), 1.0)):
            break
    return 0.5 * (a + b)


def saturation_of_xi(xi, *, eta_w: float, eta_o: float, S_wc: float, S_ro: float, a_w: float,
                     a_o: float, S_i: float = 0.0):
    """Self-similar saturation S(xi) [-] of the Buckley-Leverett Riemann problem.

    .. math::
        S(\\xi) = \\begin{cases} (f_w')^{-1}(\\xi) & 0 \\le \\xi < \\xi_f \\\\
                               S_i & \\xi > \\xi_f \\end{cases}

    (S = 1 - S_ro where xi <= f_w'(1 - S_ro)). Assumes f_w' decreases on [S_f, 1 - S_ro],
    true for S-shaped fractional flows (one inflection point), e.g. Corey curves with
    a_w, a_o >= 1.

    Args:
        xi: injected pore volumes pi h phi (r^2 - r0^2)/(Q t) [-], >= 0.
        other arguments: as in :func:`welge_front`.
    """
    kw = dict(eta_w=eta_w, eta_o=eta_o, S_wc=S_wc, S_ro=S_ro, a_w=a_w, a_o=a_o)
    S_f, xi_f = welge_front(**kw, S_i=S_i)
    xi = np.asarray(xi, dtype=float)
    behind = xi < xi_f
    S = np.full(xi.shape, float(S_i))
    if np.any(behind):
        S[behind] = _invert_derivative(xi[behind], S_f, 1.0 - S_ro, kw)
    return S


def saturation_profile(r, t, *, Q: float, h: float, phi: float, r0: float, eta_w: float,
                       eta_o: float, S_wc: float, S_ro: float, a_w: float, a_o: float,
                       S_i: float = 0.0):
    """Water saturation S(r, t) [-] of radial Buckley-Leverett injection at constant rate.

    .. math:: S(r, t) = S(\\xi),\\qquad \\xi = \\frac{\\pi h \\phi (r^2 - r_0^2)}{Q t}

    (see :func:`saturation_of_xi`). Valid also after breakthrough at any r <= R: the outer
    boundary is an outflow boundary of a hyperbolic problem and does not act upstream.

    Args:
        r: radii [m] >= r0 (array). t: time [s] > 0 (scalar). Q: injection rate [m^3/s].
        h: cell gap [m]. phi: porosity [-]. r0: port radius [m]. Others as in
        :func:`welge_front`.

    Returns:
        S with the shape of r.
    """
    if not t > 0.0:
        msg = f"t = {t!r} s is out of range; valid range is (0, inf) s."
        raise ValueError(msg)
    r = np.asarray(r, dtype=float)
    xi = math.pi * h * phi * (r * r - r0 * r0) / (Q * t)
    return saturation_of_xi(xi, eta_w=eta_w, eta_o=eta_o, S_wc=S_wc, S_ro=S_ro, a_w=a_w,
                            a_o=a_o, S_i=S_i)


def front_radius(t, *, Q: float, h: float, phi: float, r0: float, eta_w: float, eta_o: float,
                 S_wc: float, S_ro: float, a_w: float, a_o: float, S_i: float = 0.0):
    """Radius of the water front (the shock) r_f(t) [m].

    .. math:: r_f = \\sqrt{r_0^2 + \\frac{\\xi_f Q t}{\\pi h \\phi}}

    Args:
        t: time(s) [s] >= 0. Others as in :func:`saturation_profile`.
    """
    _, xi_f = welge_front(eta_w=eta_w, eta_o=eta_o, S_wc=S_wc, S_ro=S_ro, a_w=a_w, a_o=a_o,
                          S_i=S_i)
    t = np.asarray(t, dtype=float)
    return np.sqrt(r0 * r0 + xi_f * Q * t / (math.pi * h * phi))


def _tanh_sinh_nodes(a: float, b: float, levels: int = 6):
    """Tanh-sinh nodes and weights on [a, b]: x = tanh(pi/2 sinh t), |t| <= 3.2, step 2^-levels.

    Exact to ~1e-14 for integrands analytic inside (a, b) with integrable endpoint
    singularities, such as S(r) at the port, where S ~ S_max - c xi^(1/(a_o - 1)).
    """
    step = 2.0**-levels
    tk = np.arange(-3.2 / step, 3.2 / step + 1) * step
    u = 0.5 * np.pi * np.sinh(tk)
    w = 0.5 * np.pi * np.cosh(tk) / np.cosh(u) ** 2
    dist = 2.0 / (np.exp(2.0 * np.abs(u)) + 1.0)  # 1 - |x| without cancellation
    half = 0.5 * (b - a)
    x = np.where(u < 0, a + half * dist, b - half * dist)
    return x, step * half * w


def injection_pressure(t, *, Q: float, h: float, phi: float, r0: float, R: float, k0: float,
                       eta_w: float, eta_o: float, S_wc: float, S_ro: float, a_w: float,
                       a_o: float, S_i: float = 0.0):
    """Injection pressure P_inj(t) [Pa] of the rigid, incompressible displacement (p(R) = 0).

    The total flux is q_t = Q/(2 pi r h) everywhere, so Darcy's law integrates to

    .. math::
        P_{inj}(t) = \\frac{Q}{2\\pi h k_0}\\int_{r_0}^{R}
            \\frac{dr}{r\\,\\lambda_t(S(r,t))},\\qquad
        \\lambda_t = \\frac{k_{rw}}{\\eta_w} + \\frac{k_{ro}}{\\eta_o},

    evaluated with the self-similar profile (tanh-sinh quadrature behind the front, where S
    varies; the closed form ln(R/r_f)/lambda_t(S_i) ahead of it). Valid before and after
    breakthrough.

    Args:
        t: times [s] > 0 (1-d array or scalar). k0: intrinsic permeability [m^2]. R: outer
        radius [m]. Others as in :func:`saturation_profile`.

    Returns:
        P_inj [Pa] with the shape of t.
    """
    kw = dict(eta_w=eta_w, eta_o=eta_o, S_wc=S_wc, S_ro=S_ro, a_w=a_w, a_o=a_o)
    t_arr = np.atleast_1d(np.asarray(t, dtype=float))
    if np.any(t_arr <= 0.0):
        msg = "t is out of range; valid range is (0, inf) s."
        raise ValueError(msg)

    def lam_t(S):
        return relperm_water(S, S_wc, a_w) / eta_w + relperm_oil(S, S_ro, a_o) / eta_o

    r_f = front_radius(t_arr, Q=Q, h=h, phi=phi, r0=r0, **kw, S_i=S_i)
    out = np.empty(t_arr.shape)
    for k, (tk, rfk) in enumerate(zip(t_arr, r_f, strict=True)):
        r_end = min(float(rfk), R)
        x, w = _tanh_sinh_nodes(r0, r_end)
        S = saturation_profile(x, float(tk), Q=Q, h=h, phi=phi, r0=r0, **kw, S_i=S_i)
        integral = float(np.sum(w / (x * lam_t(S))))
        if rfk < R:
            integral += math.log(R / rfk) / float(lam_t(S_i))
        out[k] = Q / (2.0 * math.pi * h * k0) * integral
    return out if np.ndim(t) else float(out[0])


def breakthrough_time(*, Q: float, h: float, phi: float, r0: float, R: float, eta_w: float,
                      eta_o: float, S_wc: float, S_ro: float, a_w: float, a_o: float,
                      S_i: float = 0.0) -> float:
    """Time [s] at which the water front reaches the outer radius R.

    .. math:: t_{bt} = \\frac{\\pi h \\phi (R^2 - r_0^2)}{Q\\,\\xi_f}

    (the pore volume divided by Q xi_f). Args as in :func:`saturation_profile`, R [m].
    """
    _, xi_f = welge_front(eta_w=eta_w, eta_o=eta_o, S_wc=S_wc, S_ro=S_ro, a_w=a_w, a_o=a_o,
                          S_i=S_i)
    return math.pi * h * phi * (R * R - r0 * r0) / (Q * xi_f)
