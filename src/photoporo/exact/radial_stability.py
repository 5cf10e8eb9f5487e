"""Linear stability of a sharp radial displacement front in a bounded annulus (Darcy flow).

The reference for the two-dimensional model's fingering (issue 18, item 2.3). A fluid of
mobility lambda_in [m^2/(Pa s)] injected at the rate Q [m^3/s] through the port r0 of a cell of
height h [m] and porosity phi displaces a fluid of mobility lambda_out toward the outer wall R,
where p = 0. Both fluids are incompressible, the skeleton rigid, and the front r_f is sharp;
by default there is no capillarity, and an effective front tension gamma [N/m] (a pressure
jump gamma times the front's curvature) can be added. Two port conditions are offered:
``inner="flux"`` (the default), a uniform injection flux over the port (a line source of
uniform strength), so the pressure perturbation has no radial gradient there; and
``inner="pressure"``, a uniform port pressure that adjusts to keep the total rate Q (the port
of a model with one injection pressure P_inj for the whole port, such as photoporo.plane), so
the modes n >= 1 of the pressure vanish at r0 while n = 0 keeps the fixed total flux.

Paterson (J. Fluid Mech. 113, 1981, 513-529) gives the unbounded result (r0 -> 0, R -> inf):

.. math::
    \\sigma_n = \\frac{U}{r_f}\\left[n\\,\\frac{\\lambda_{in} - \\lambda_{out}}
    {\\lambda_{in} + \\lambda_{out}} - 1\\right],\\qquad U = \\frac{Q}{2\\pi r_f h \\phi}.

:func:`growth_rate` is its finite-annulus version (derived in its docstring), which reduces to
it in that limit. Without tension every mode grows faster the larger n is: the problem is
ill-posed (the issue's remark on immiscible fingering); a tension gamma > 0 damps the modes
like n^3 and selects a fastest one (:func:`most_unstable_mode`).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import quad


def _positive(name: str, value: float, unit: str) -> None:
    if not (math.isfinite(value) and value > 0.0):
        msg = f"{name} = {value!r} {unit} is not valid; it must be finite and > 0"
        raise ValueError(msg)


def _mode(n) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        msg = f"n = {n!r} is not valid; the angular mode must be an integer >= 0"
        raise ValueError(msg)
    return int(n)


def _geometry(*, r_front: float, R: float, r0: float) -> None:
    if not (math.isfinite(r0) and r0 >= 0.0):
        msg = f"r0 = {r0!r} m is not valid; the port radius must be finite and >= 0"
        raise ValueError(msg)
    if not (math.isfinite(r_front) and r_front > r0):
        msg = (f"r_front = {r_front!r} m is not valid; the front must lie in (r0, R) = "
               f"({r0!r}, {R!r}) m")
        raise ValueError(msg)
    if not (R > r_front):  # R = inf is the unbounded cell
        msg = f"R = {R!r} m is not valid; the outer radius must be > r_front = {r_front!r} m"
        raise ValueError(msg)


INNER = ("flux", "pressure")


def _inner(inner: str) -> str:
    if inner not in INNER:
        msg = f"inner = {inner!r} is not valid; choose 'flux' or 'pressure'"
        raise ValueError(msg)
    return inner


def _shape_factors(n: int, *, r_front: float, R: float, r0: float,
                   inner: str) -> tuple[float, float]:
    """T_in = tanh (flux) or coth (pressure) of n ln(r_f / r0), T_out = coth(n ln(R / r_f)),
    both 1 when unbounded."""
    if r0 == 0.0:
        t_in = 1.0
    elif inner == "flux":
        t_in = math.tanh(n * math.log(r_front / r0))
    else:
        t_in = 1.0 / math.tanh(n * math.log(r_front / r0))
    t_out = 1.0 if math.isinf(R) else 1.0 / math.tanh(n * math.log(R / r_front))
    return t_in, t_out


def growth_rate(n: int, *, r_front: float, R: float, r0: float, Q: float, h: float,
                phi: float, lambda_in: float, lambda_out: float,
                inner: str = "flux", gamma: float = 0.0) -> float:
    """Growth rate sigma_n [1/s] of the front perturbation r_f + eps(t) cos(n theta).

    With the Darcy flux q / r, q = Q / (2 pi h), the base pressure has the gradient
    -q / (lambda r) in each fluid. The perturbation p' = P(r) cos(n theta) e^{sigma t} is
    harmonic, P = a r^n + b r^{-n}, with dP/dr = 0 at r0 (uniform injection flux) or P = 0 at
    r0 (uniform port pressure, n >= 1) and P = 0 at R, so at the front dP/dr = (n/r_f) T_in P
    inside and -(n/r_f) T_out P outside,

    .. math::
        T_{in} = \\tanh\\!\\left(n \\ln\\frac{r_f}{r_0}\\right)\\ \\text{(flux)},\\quad
        T_{in} = \\coth\\!\\left(n \\ln\\frac{r_f}{r_0}\\right)\\ \\text{(pressure)},\\quad
        T_{out} = \\coth\\!\\left(n \\ln\\frac{R}{r_f}\\right).

    Pressure continuity at the displaced front, P_in - P_out = (q eps / r_f)
    (1/lambda_in - 1/lambda_out); continuity of the normal flux, lambda_in P_in' =
    lambda_out P_out' (the base flux terms cancel: lambda d^2p/dr^2 = q / r^2 in both); and the
    kinematic condition phi d(eps)/dt = -q eps / r_f^2 - lambda_in P_in' give

    .. math::
        \\sigma_n = \\frac{U}{r_f}\\left[n\\,\\frac{(\\lambda_{in} - \\lambda_{out})\\,
        T_{in} T_{out}}{\\lambda_{in} T_{in} + \\lambda_{out} T_{out}} - 1\\right],\\qquad
        U = \\frac{Q}{2 \\pi r_f h \\phi},

    which is Paterson's (1981) result when T_in = T_out = 1 (r0 -> 0, R -> inf). For n = 0 it
    is -U / r_f in every geometry (the front area grows at a fixed rate, so a uniform shift of
    the front decays like 1 / r_f).

    With a front tension, p_in - p_out = gamma kappa and the curvature perturbation
    (n^2 - 1) eps / r_f^2 adds to the pressure jump, so

    .. math::
        \\sigma_n \\mathrel{+}= -\\frac{n (n^2 - 1)\\,\\gamma}{\\phi\\, r_f^3}\\,
        \\frac{\\lambda_{in}\\lambda_{out} T_{in} T_{out}}
        {\\lambda_{in} T_{in} + \\lambda_{out} T_{out}},

    which in a Hele-Shaw cell (lambda = b^2 / (12 eta), phi = 1, unbounded) is Paterson's
    tension term -b^2 gamma n (n^2 - 1) / (12 (eta_in + eta_out) r_f^3).

    Args:
        n: angular mode, an integer >= 0.
        r_front: front radius r_f [m], r0 < r_f < R.
        R: outer radius [m], where p = 0; ``math.inf`` for the unbounded cell.
        r0: port radius [m], >= 0 (0: a point source).
        Q: injection rate [m^3/s], > 0.
        h: cell height [m], > 0.
        phi: porosity [-], in (0, 1].
        lambda_in: mobility k / eta of the invading (inner) fluid [m^2/(Pa s)], > 0.
        lambda_out: mobility of the displaced (outer) fluid [m^2/(Pa s)], > 0.
        inner: the port condition, ``"flux"`` (uniform injection flux) or ``"pressure"``
            (uniform port pressure at the fixed total rate Q).
        gamma: effective tension of the front [N/m], >= 0 (0: no capillarity).

    Returns:
        sigma_n [1/s]: d(eps)/dt = sigma_n eps at this front radius.
    """
    n = _mode(n)
    inner = _inner(inner)
    _geometry(r_front=r_front, R=R, r0=r0)
    for name, value, unit in (("Q", Q, "m^3/s"), ("h", h, "m"), ("phi", phi, ""),
                              ("lambda_in", lambda_in, "m^2/(Pa s)"),
                              ("lambda_out", lambda_out, "m^2/(Pa s)")):
        _positive(name, value, unit)
    if phi > 1.0:
        msg = f"phi = {phi!r} is not valid; the porosity must lie in (0, 1]"
        raise ValueError(msg)
    if not (math.isfinite(gamma) and gamma >= 0.0):
        msg = f"gamma = {gamma!r} N/m is not valid; the front tension must be finite and >= 0"
        raise ValueError(msg)
    rate = front_speed(r_front, Q=Q, h=h, phi=phi) / r_front  # U / r_f [1/s]
    sigma = rate * _bracket(n, r_front=r_front, R=R, r0=r0, lambda_in=lambda_in,
                            lambda_out=lambda_out, inner=inner)
    if gamma > 0.0 and n >= 2:
        t_in, t_out = _shape_factors(n, r_front=r_front, R=R, r0=r0, inner=inner)
        series = lambda_in * lambda_out * t_in * t_out / (lambda_in * t_in + lambda_out * t_out)
        sigma -= n * (n * n - 1) * gamma / (phi * r_front**3) * series
    return sigma


def most_unstable_mode(*, r_front: float, R: float, r0: float, Q: float, h: float,
                       phi: float, lambda_in: float, lambda_out: float, gamma: float,
                       inner: str = "flux", n_max: int = 100_000) -> tuple[int, float]:
    """The mode n >= 0 with the largest :func:`growth_rate` and that rate [1/s].

    Needs a front tension gamma > 0 [N/m] (without one the rate grows without bound in n).
    Scans n upward and stops once the rate has fallen for 3 consecutive modes: unbounded, the
    rate a n - b n (n^2 - 1) - c is concave in n, so its first fall marks the maximum; the walls
    only change T_in and T_out toward 1 as n grows.
    Other arguments and units as :func:`growth_rate`; n_max bounds the scan [-].
    """
    if not (math.isfinite(gamma) and gamma > 0.0):
        msg = f"gamma = {gamma!r} N/m is not valid; a fastest mode needs a tension > 0"
        raise ValueError(msg)
    args = {"r_front": r_front, "R": R, "r0": r0, "Q": Q, "h": h, "phi": phi,
            "lambda_in": lambda_in, "lambda_out": lambda_out, "inner": inner, "gamma": gamma}
    rates = [growth_rate(0, **args)]
    best = 0
    falling = 0
    for n in range(1, n_max + 1):
        rates.append(growth_rate(n, **args))
        if rates[n] > rates[best]:
            best, falling = n, 0
        else:
            falling += 1
            if falling >= 3 and n >= 3:
                break
    else:
        msg = f"n_max = {n_max!r} is too small; the growth rate still rises at n = {n_max}"
        raise ValueError(msg)
    return best, rates[best]


def _bracket(n: int, *, r_front: float, R: float, r0: float, lambda_in: float,
             lambda_out: float, inner: str) -> float:
    """sigma_n r_f / U [-]: the bracket of :func:`growth_rate`."""
    if n == 0:
        return -1.0
    t_in, t_out = _shape_factors(n, r_front=r_front, R=R, r0=r0, inner=inner)
    return (n * (lambda_in - lambda_out) * t_in * t_out
            / (lambda_in * t_in + lambda_out * t_out) - 1.0)


def front_speed(r_front: float, *, Q: float, h: float, phi: float) -> float:
    """Speed U = Q / (2 pi r_f h phi) [m/s] of the unperturbed sharp front at radius r_f [m].

    Args: r_front [m], Q [m^3/s], h [m], phi [-].
    """
    return Q / (2.0 * math.pi * r_front * h * phi)


def front_radius(t, *, Q: float, h: float, phi: float, r_start: float):
    """Base-state front radius r_f(t) [m] of a piston displacement started at r_start [m].

    The invaded pore volume grows at the injection rate, pi (r_f^2 - r_start^2) h phi = Q t:

    .. math:: r_f(t) = \\sqrt{r_{start}^2 + \\frac{Q t}{\\pi h \\phi}}.

    Args:
        t: time since the front was at r_start [s], >= 0 (scalar or array).
        Q: injection rate [m^3/s]. h: cell height [m]. phi: porosity [-].
        r_start: front radius at t = 0 [m], >= 0 (usually the port radius r0).
    """
    for name, value, unit in (("Q", Q, "m^3/s"), ("h", h, "m"), ("phi", phi, "")):
        _positive(name, value, unit)
    if not (math.isfinite(r_start) and r_start >= 0.0):
        msg = f"r_start = {r_start!r} m is not valid; it must be finite and >= 0"
        raise ValueError(msg)
    t = np.asarray(t, dtype=float)
    if np.any(t < 0.0):
        msg = f"t = {np.min(t)!r} s is not valid; times must be >= 0"
        raise ValueError(msg)
    return np.sqrt(r_start**2 + Q * t / (math.pi * h * phi))


def amplitude_ratio(n: int, *, r_start: float, r_end: float, R: float, r0: float,
                    lambda_in: float, lambda_out: float, inner: str = "flux") -> float:
    """Growth eps(r_end) / eps(r_start) [-] of mode n while the front moves from r_start to r_end.

    The growth rate changes as the front moves, so a seeded mode grows by the integral of
    sigma_n over the base-state motion. With dr_f/dt = U and no front tension the rate Q, h
    and phi drop out:

    .. math::
        \\ln\\frac{\\varepsilon(r_{end})}{\\varepsilon(r_{start})}
        = \\int_{r_{start}}^{r_{end}} \\frac{\\sigma_n}{U}\\,dr_f
        = \\int_{r_{start}}^{r_{end}} \\left[n\\,\\frac{(\\lambda_{in} - \\lambda_{out})
        T_{in} T_{out}}{\\lambda_{in} T_{in} + \\lambda_{out} T_{out}} - 1\\right]
        \\frac{dr_f}{r_f},

    (adaptive quadrature in ln r_f), which is (r_end / r_start)^{n A - 1} with
    A = (lambda_in - lambda_out)/(lambda_in + lambda_out) in the unbounded cell.

    Args:
        n: angular mode, an integer >= 0.
        r_start, r_end: front radii [m], r0 < r_start <= r_end < R.
        R: outer radius [m] (``math.inf``: unbounded). r0: port radius [m], >= 0.
        lambda_in, lambda_out: mobilities of the inner and outer fluids [m^2/(Pa s)], > 0.
        inner: the port condition, ``"flux"`` or ``"pressure"`` (see :func:`growth_rate`).
    """
    n = _mode(n)
    inner = _inner(inner)
    _geometry(r_front=r_start, R=R, r0=r0)
    _geometry(r_front=r_end, R=R, r0=r0)
    if r_end < r_start:
        msg = f"r_end = {r_end!r} m is not valid; it must be >= r_start = {r_start!r} m"
        raise ValueError(msg)
    _positive("lambda_in", lambda_in, "m^2/(Pa s)")
    _positive("lambda_out", lambda_out, "m^2/(Pa s)")

    def integrand(s):  # s = ln r_f
        return _bracket(n, r_front=math.exp(s), R=R, r0=r0, lambda_in=lambda_in,
                        lambda_out=lambda_out, inner=inner)

    value, _ = quad(integrand, math.log(r_start), math.log(r_end), epsabs=0.0, epsrel=1e-12,
                    limit=200)
    return math.exp(value)
