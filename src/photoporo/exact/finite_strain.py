"""Finite-strain references: drained Lame annulus, steady injection, fluid-driven compression.

The same continuum equations as the finite-strain model (:mod:`photoporo.model.hyperelastic`,
:mod:`photoporo.model.porosity`), solved by methods independent of its finite volumes:

- :func:`drained_annulus`: the pressurised annulus with a fixed outer wall and no pore
  pressure, d(X P_rR)/dX = P_tT, P_rR(X0) = -lambda_t(X0) P, u(R) = 0, by
  ``scipy.integrate.solve_bvp`` (collocation) to a residual tolerance of 1e-10 on a mesh
  refined until the solution stops changing; :func:`drained_annulus_shooting` solves the same
  problem by shooting (``solve_ivp`` + ``brentq``) as an independent check of the reference.
- :func:`steady_injection`: steady single-phase injection into a constrained poroelastic
  annulus (the problem of Auton & MacMinn 2017, Proc. R. Soc. A 473:20160753, with this
  package's skeleton law), Darcy flow r q = Q/(2 pi h) through every material circle with
  k = k(n(J, p)), by ``solve_bvp``.
- :func:`fluid_driven_compression`: the uniaxial (Cartesian) steady fluid-driven compression of
  MacMinn, Dufresne & Wettlaufer 2016 (Phys. Rev. Applied 5:014006): a flux q through a layer of
  relaxed thickness L0 held against a rigid permeable wall, as a quadrature.

Derivations: docs/finite_strain.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import quad, solve_bvp, solve_ivp
from scipy.optimize import brentq

from ..model.hyperelastic import cauchy_effective, piola_total, piola_total_derivatives
from ..model.porosity import permeability_factor


@dataclass(frozen=True)
class FiniteStrainProfile:
    """A steady finite-strain solution on reference radii X (SI units)."""

    X: np.ndarray  # reference radius [m]
    u: np.ndarray  # displacement [m]
    du: np.ndarray  # du/dX [-]
    p: np.ndarray  # pore pressure [Pa] (zero for the drained problem)
    sol: object  # the solve_bvp solution (callable of X -> [u, du, p])
    lam: float
    G: float

    @property
    def P_inj(self) -> float:
        """Pressure at the port [Pa] (injection problem)."""
        return float(self.p[0])

    def at(self, X):
        """(u, du/dX, p) at reference radii X [m, -, Pa] (collocation interpolant)."""
        y = self.sol.sol(np.asarray(X, dtype=float))
        return y[0], y[1], y[2]

    def cauchy(self, X):
        """Cauchy effective stresses (sigma'_rr, sigma'_tt) [Pa] at X."""
        u, du, _ = self.at(X)
        return cauchy_effective(1.0 + du, 1.0 + u / np.asarray(X), self.lam, self.G)


def _second_derivative(X, u, v, p, dp, lam, G, b):
    lr, lt = 1.0 + v, 1.0 + u / X
    PrR, PtT = piola_total(lr, lt, p, lam, G, b)
    a, c, d, *_ = piola_total_derivatives(lr, lt, p, lam, G, b)
    return ((PtT - PrR) / X - c * (lr - lt) / X - d * dp) / a


def _solve(make, X, y0, tol, steps=12, max_nodes=200_000):
    """solve_bvp with continuation in the load: ``make(s)`` gives (fun, bc) at load factor s.

    Each load step starts from the previous solution (the first from the linear guess ``y0``
    scaled by the first factor); the last step is solved to ``tol``.
    """
    factors = np.linspace(1.0 / steps, 1.0, steps)
    x, y = X, y0 * factors[0]
    for k, s in enumerate(factors):
        fun, bc = make(s)
        last = k == steps - 1
        sol = solve_bvp(fun, bc, x, y, tol=tol if last else 1e-6,
                        bc_tol=tol if last else 1e-6, max_nodes=max_nodes)
        if sol.status != 0:
            msg = f"solve_bvp did not converge at load factor {s:.3g}: {sol.message}"
            raise ArithmeticError(msg)
        x, y = sol.x, sol.y * (factors[k + 1] / s if not last else 1.0)
    return sol


def drained_annulus(*, P: float, r0: float, R: float, lam: float, G: float,
                    tol: float = 1e-10, nodes: int = 400) -> FiniteStrainProfile:
    """Drained pressurised annulus with a fixed outer wall, neo-Hookean skeleton.

    Solved in the dimensionless variables X/R, u/R and stresses / (lambda + 2G), so ``tol``
    is relative.

    Args:
        P: pressure on the port [Pa]. r0, R: reference radii [m]. lam, G: Lame constants [Pa].
        tol: ``solve_bvp`` residual and boundary tolerance [-].
    """
    H = lam + 2.0 * G
    l_, g_, P_, x0 = lam / H, G / H, P / H, r0 / R

    def fun(X, y):
        return np.vstack([y[1], _second_derivative(X, y[0], y[1], 0.0, 0.0, l_, g_, 0.0),
                          np.zeros_like(X)])

    def make(s):
        def bc(ya, yb):
            PrR, _ = piola_total(1.0 + ya[1], 1.0 + ya[0] / x0, 0.0, l_, g_, 0.0)
            return np.array([PrR + (1.0 + ya[0] / x0) * s * P_, yb[0], ya[2]])
        return fun, bc

    X = np.linspace(x0, 1.0, nodes)
    A = -P_ / (2.0 * (l_ + g_) + 2.0 * g_ / x0**2)  # linear Lame as the first guess
    y0 = np.vstack([A * X - A / X, A + A / X**2, np.zeros_like(X)])
    sol = _solve(make, X, y0, tol)
    return FiniteStrainProfile(sol.x * R, sol.y[0] * R, sol.y[1], sol.y[2] * H,
                               _Scaled(sol, R, H), lam, G)


class _Scaled:
    """The dimensional interpolant of a dimensionless solve_bvp solution."""

    def __init__(self, sol, L: float, H: float) -> None:
        self._sol, self._L, self._H = sol, L, H

    def sol(self, X):
        y = self._sol.sol(np.asarray(X, dtype=float) / self._L)
        return np.vstack([y[0] * self._L, y[1], y[2] * self._H])


def drained_annulus_shooting(*, P: float, r0: float, R: float, lam: float, G: float) -> float:
    """u(r0) [m] of :func:`drained_annulus` by shooting from the port (an independent check).

    For a trial u0 the port's traction fixes du/dX there; the ODE is integrated to R with
    rtol = 1e-13 and u(R) = 0 is solved for u0 by Brent's method.
    """
    def u_at_R(u0):
        lt = 1.0 + u0 / r0
        lr = brentq(lambda a: piola_total(a, lt, 0.0, lam, G, 0.0)[0] + lt * P, 1e-3, 50.0,
                    xtol=1e-15, rtol=4 * np.finfo(float).eps)
        sol = solve_ivp(lambda X, y: [y[1], _second_derivative(X, y[0], y[1], 0.0, 0.0, lam,
                                                               G, 0.0)],
                        (r0, R), [u0, lr - 1.0], method="DOP853", rtol=1e-13, atol=1e-16)
        return sol.y[0, -1]

    A = -P / (2.0 * (lam + G) + 2.0 * G * R**2 / r0**2)
    u_lin = A * r0 - A * R**2 / r0
    return brentq(u_at_R, 0.2 * u_lin, 3.0 * u_lin, xtol=1e-16, rtol=4 * np.finfo(float).eps)


def steady_injection(*, Q: float, h: float, r0: float, R: float, lam: float, G: float,
                     b: float, phi0: float, M: float, k0: float, eta: float,
                     permeability: str = "constant", tol: float = 1e-10,
                     nodes: int = 400) -> FiniteStrainProfile:
    """Steady single-phase injection into a constrained annulus (u(R) = 0, p(R) = 0).

    .. math::
        \\frac{d(X P_{rR})}{dX} = P_{\\theta\\Theta},\\qquad
        \\frac{dp}{dX} = -\\frac{\\eta\\,Q}{2\\pi h\\,r\\,k(n)}\\lambda_r,\\qquad
        P_{rR}(X_0) = -\\lambda_\\theta(X_0)\\,p(X_0),

    with r = X + u, n = (phi0 + b (J - 1) + p/M)/J and k = k0 k(n)/k0 (:mod:`..porosity`).

    Args:
        Q: flow rate [m^3/s]. h: gap [m]. r0, R: reference radii [m]. lam, G: Lame [Pa].
        b: Biot coefficient [-]. phi0: porosity [-]. M: Biot modulus [Pa]. k0: permeability
        [m^2]. eta: viscosity [Pa s]. permeability: "constant" or "kozeny-carman".
    """
    H = lam + 2.0 * G
    l_, g_, x0, M_ = lam / H, G / H, r0 / R, M / H
    c = eta * Q / (2.0 * math.pi * h * k0 * H)  # dimensionless q eta R / (k0 H) / R

    def grad_p(X, u, v, p):
        lr, lt = 1.0 + v, 1.0 + u / X
        J = lr * lt
        n = (phi0 + b * (J - 1.0) + p / M_) / J
        kf, _ = permeability_factor(n, phi0, permeability)
        return -c * lr / ((X + u) * kf)

    def bc(ya, yb):
        lt = 1.0 + ya[0] / x0
        PrR, _ = piola_total(1.0 + ya[1], lt, ya[2], l_, g_, b)
        return np.array([PrR + lt * ya[2], yb[0], yb[2]])

    def make(s):
        def fun(X, y):
            dp = s * grad_p(X, y[0], y[1], y[2])
            return np.vstack([y[1], _second_derivative(X, y[0], y[1], y[2], dp, l_, g_, b),
                              dp])
        return fun, bc

    X = np.linspace(x0, 1.0, nodes)
    p0 = c * np.log(1.0 / X)  # rigid steady flow, no displacement: the first guess
    y0 = np.vstack([np.zeros_like(X), np.zeros_like(X), p0])
    sol = _solve(make, X, y0, tol)
    return FiniteStrainProfile(sol.x * R, sol.y[0] * R, sol.y[1], sol.y[2] * H,
                               _Scaled(sol, R, H), lam, G)


@dataclass(frozen=True)
class CompressionSolution:
    """Steady uniaxial fluid-driven compression (SI units)."""

    J_wall: float  # volume ratio at the wall [-]
    delta_p: float  # pressure drop across the layer [Pa]
    thickness: float  # deformed thickness [m]


def fluid_driven_compression(*, q: float, L0: float, lam: float, G: float, phi0: float,
                             k0: float, eta: float, permeability: str = "constant"
                             ) -> CompressionSolution:
    """Uniaxial steady compression of a layer by a through-flow q against a permeable wall.

    Incompressible constituents (b = 1, 1/M = 0, n = 1 - (1 - phi0)/J), uniaxial stretch
    lambda_x = J, free upstream face (sigma' = 0), drained wall. The total stress is uniform, so
    d sigma'/dx = dp/dx = -eta q/k(n): with s(J) = sigma'_xx(J) = (G(J^2 - 1) + Lambda ln J)/J,

    .. math::
        L_0 = \\int_{J_w}^{1} \\frac{k(n(J))\\,s'(J)}{\\eta q\\,J}\\,dJ,\\qquad
        \\Delta p = -s(J_w),\\qquad L = \\int_{J_w}^1 \\frac{k\\,s'}{\\eta q}\\,dJ.

    Args:
        q: Darcy flux through the layer [m/s]. L0: relaxed thickness [m]. lam, G: Lame
        constants [Pa]. phi0: relaxed porosity [-]. k0: relaxed permeability [m^2].
        eta: viscosity [Pa s]. permeability: "constant" or "kozeny-carman".
    """
    def ds(J):
        return G * (1.0 + 1.0 / J**2) + lam * (1.0 - math.log(J)) / J**2

    def k(J):
        return k0 * float(permeability_factor(1.0 - (1.0 - phi0) / J, phi0, permeability)[0])

    def L0_of(Jw):
        return quad(lambda J: k(J) * ds(J) / (eta * q * J), Jw, 1.0, epsabs=0.0,
                    epsrel=1e-13, limit=200)[0]

    J_lo = (1.0 - phi0) * (1.0 + 1e-12)
    if L0_of(J_lo) <= L0:
        msg = (f"q = {q:g} m/s is out of range: the layer reaches its solid volume "
               f"(J = 1 - phi0) before carrying it; valid range is (0, "
               f"{q * L0_of(J_lo) / L0:.6g}) m/s.")
        raise ValueError(msg)
    Jw = brentq(lambda a: L0_of(a) - L0, J_lo, 1.0 - 1e-15, xtol=1e-15,
                rtol=4 * np.finfo(float).eps)
    s_w = (G * (Jw**2 - 1.0) + lam * math.log(Jw)) / Jw
    L = quad(lambda J: k(J) * ds(J) / (eta * q), Jw, 1.0, epsabs=0.0, epsrel=1e-13)[0]
    return CompressionSolution(J_wall=Jw, delta_p=-s_w, thickness=L)


def skeleton_energy(lr, lt, lam: float, G: float, J_c: float | None = None):
    """Stored energy W(lambda_r, lambda_t) [Pa] per reference volume, plane strain.

    W = G/2 (lr^2 + lt^2 - 2 - 2 ln J) + U(J), with U of the neo-Hookean law
    (Lambda/2 (ln J)^2, ``J_c`` None) or of Ehlers & Eipper (1999)
    (Lambda (1 - J_c)^2 [(J - 1)/(1 - J_c) - ln((J - J_c)/(1 - J_c))]). Written here from
    the energy alone (complex arguments allowed), independently of the stresses of
    :mod:`photoporo.model.hyperelastic`.
    """
    J = lr * lt
    W = 0.5 * G * (lr * lr + lt * lt - 2.0 - 2.0 * np.log(J))
    if J_c is None:
        return W + 0.5 * lam * np.log(J) ** 2
    a = 1.0 - J_c
    return W + lam * a * a * ((J - 1.0) / a - np.log((J - J_c) / a))


_CS = 1e-30  # complex step: first derivatives exact to round-off
_FD = 2e-3  # central step of the second derivatives, Richardson-extrapolated


def _second(f):
    """df/dd at d = 0: Richardson extrapolation of central differences with steps 2e-3 and
    1e-3 (truncation ~ d^4 f^(5) ~ 1e-12, round-off ~ eps / d ~ 1e-13, relative)."""
    D1 = (f(_FD) - f(-_FD)) / (2 * _FD)
    D2 = (f(0.5 * _FD) - f(-0.5 * _FD)) / _FD
    return (4.0 * D2 - D1) / 3.0


def _energy_gradient(lr, lt, lam, G, J_c):
    """(dW/dlr, dW/dlt) by complex-step differentiation of :func:`skeleton_energy`."""
    lr, lt = np.asarray(lr, dtype=float), np.asarray(lt, dtype=float)
    Wr = np.imag(skeleton_energy(lr + 1j * _CS, lt, lam, G, J_c)) / _CS
    Wt = np.imag(skeleton_energy(lr, lt + 1j * _CS, lam, G, J_c)) / _CS
    return Wr, Wt


def drained_annulus_from_energy(*, P: float, r0: float, R: float, lam: float, G: float,
                                J_c: float | None = None, tol: float = 1e-9,
                                nodes: int = 400) -> FiniteStrainProfile:
    """Drained pressurised annulus (u(R) = 0) from the Euler-Lagrange equation of W.

    .. math::
        \\frac{d}{dX}\\Big(X \\frac{\\partial W}{\\partial \\lambda_r}\\Big)
        = \\frac{\\partial W}{\\partial \\lambda_\\theta},\\qquad
        \\frac{\\partial W}{\\partial \\lambda_r}(X_0) = -\\lambda_\\theta(X_0) P,

    i.e. u'' = [(W_t - W_r)/X - W_rt (lambda_r - lambda_t)/X] / W_rr, with the first
    derivatives of :func:`skeleton_energy` by complex step and the second by Richardson-
    extrapolated central differences of those (~1e-12 relative), solved by ``solve_bvp`` in the
    dimensionless variables of :func:`drained_annulus` (``tol`` relative). ``J_c``: the
    Ehlers-Eipper compaction point, None for neo-Hookean.
    """
    H = lam + 2.0 * G
    l_, g_, P_, x0 = lam / H, G / H, P / H, r0 / R

    def fun(X, y):
        lr, lt = 1.0 + y[1], 1.0 + y[0] / X
        Wr, Wt = _energy_gradient(lr, lt, l_, g_, J_c)
        Wrr = _second(lambda d: _energy_gradient(lr + d, lt, l_, g_, J_c)[0])
        Wrt = _second(lambda d: _energy_gradient(lr, lt + d, l_, g_, J_c)[0])
        d2 = ((Wt - Wr) / X - Wrt * (lr - lt) / X) / Wrr
        return np.vstack([y[1], d2, np.zeros_like(X)])

    def make(s):
        def bc(ya, yb):
            lt = 1.0 + ya[0] / x0
            Wr, _ = _energy_gradient(np.array([1.0 + ya[1]]), np.array([lt]), l_, g_, J_c)
            return np.array([Wr[0] + lt * s * P_, yb[0], ya[2]])
        return fun, bc

    X = np.linspace(x0, 1.0, nodes)
    A = -P_ / (2.0 * (l_ + g_) + 2.0 * g_ / x0**2)
    y0 = np.vstack([A * X - A / X, A + A / X**2, np.zeros_like(X)])
    sol = _solve(make, X, y0, tol)
    return FiniteStrainProfile(sol.x * R, sol.y[0] * R, sol.y[1], sol.y[2] * H,
                               _Scaled(sol, R, H), lam, G)
