"""Semi-analytic transient solution of single-phase radial poroelastic injection.

The saturation is frozen, so one fluid of mobility :math:`\\kappa = k/\\eta` [m^2/(Pa s)] fills
the pack. The problem on :math:`r_0 \\le r \\le R` (radial plane strain, small strain, SI units,
tension positive) is

.. math::
    b\\,\\partial_t\\epsilon_{kk} + \\frac{1}{M}\\partial_t p
        = \\kappa\\,\\frac{1}{r}\\partial_r(r\\,\\partial_r p),\\qquad
    \\partial_r\\sigma_{rr} + \\frac{\\sigma_{rr}-\\sigma_{\\theta\\theta}}{r} = 0,

with :math:`\\sigma = \\sigma' - b p I`,
:math:`\\sigma'_{rr} = \\lambda\\epsilon_{kk} + 2G\\epsilon_{rr}`,
:math:`\\sigma'_{\\theta\\theta} = \\lambda\\epsilon_{kk} + 2G\\epsilon_{\\theta\\theta}`,
:math:`\\epsilon_{rr} = \\partial_r u`, :math:`\\epsilon_{\\theta\\theta} = u/r`. The force balance
makes :math:`H\\epsilon_{kk} - b p = C(t)` uniform in :math:`r` (:math:`H = \\lambda + 2G`), and
then :math:`\\sigma_{rr} = C - 2G u/r`. Boundary conditions:
:math:`p(R) = u(R) = 0`; :math:`p(r_0) = P_{inj}`, :math:`\\sigma_{rr}(r_0) = -P_{inj}` and
:math:`2\\pi r_0 h\\kappa(-\\partial_r p)(r_0) = Q - c_{sys}V_{sys}\\,dP_{inj}/dt`; initially
everything is zero and :math:`Q` is constant for :math:`t > 0`.

Eliminating :math:`\\epsilon_{kk}` gives
:math:`S\\,\\partial_t p + (b/H)\\,dC/dt = \\kappa\\nabla^2 p` with the storage
:math:`S = 1/M + b^2/H` [1/Pa]. In the Laplace domain (:math:`t \\to s`, :math:`q^2 = sS/\\kappa`)

.. math::
    \\hat p = A I_0(qr) + B K_0(qr) - D,\\qquad D = \\frac{b\\hat C}{HS},

and the five unknowns :math:`A, B, \\hat C, \\hat P, \\hat u_0 = \\hat u(r_0)` solve

.. math::
    \\hat p(R) = 0,\\quad \\hat p(r_0) = \\hat P,\\quad
    -2\\pi r_0 h\\kappa\\,q\\,[A I_1(qr_0) - B K_1(qr_0)] = Q/s - c_{sys}V_{sys}\\,s\\hat P,

    \\hat C - 2G\\hat u_0/r_0 = -\\hat P,\\qquad
    r_0\\hat u_0 = -\\frac{1}{H}\\int_{r_0}^{R}(\\hat C + b\\hat p)\\,r\\,dr,

the last from :math:`\\epsilon_{kk} = r^{-1}\\partial_r(r u)` and :math:`u(R) = 0`, with
:math:`\\int r I_0(qr)dr = r I_1(qr)/q` and :math:`\\int r K_0(qr)dr = -r K_1(qr)/q`. Then
:math:`r\\hat u(r) = -H^{-1}[\\hat C (R^2 - r^2)/2 + b\\int_r^R \\hat p\\, s\\,ds]` and
:math:`\\hat\\epsilon_{kk} = (\\hat C + b\\hat p)/H`.

The Bessel functions are evaluated exponentially scaled (``scipy.special.ive``/``kve``) with
rescaled amplitudes :math:`A = a e^{-\\mathrm{Re}(q) R}`, :math:`B = \\beta e^{q r_0}`, so nothing
overflows along the contour, and the transform is inverted with the optimised fixed Talbot
contour of Weideman & Trefethen (2007), :math:`s = z(\\theta)/t`,
:math:`z(\\theta) = N(0.5017\\,\\theta\\cot(0.6407\\,\\theta) - 0.6122 + 0.2645\\,i\\theta)`, by the
midpoint rule in :math:`\\theta` (error :math:`\\sim e^{-1.358N}` for transforms whose
singularities lie on the negative real axis, which holds here: the problem is a dissipative
diffusion with positive storage). The derivation is in docs/verification_exact.md.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import ive, kve

from ..constitutive import lame

# Weideman & Trefethen (2007), "Parabolic and hyperbolic contours for computing the Bromwich
# integral", Math. Comp. 76, optimised cotangent (Talbot) contour.
_TALBOT_SIGMA = -0.6122
_TALBOT_MU = 0.5017
_TALBOT_ALPHA = 0.6407
_TALBOT_NU = 0.2645


def talbot_nodes(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes z_k and weights w_k of the fixed Talbot rule on the upper half of the contour.

    .. math:: f(t) \\approx \\frac{1}{t}\\sum_k \\mathrm{Im}\\left[w_k\\, F(z_k/t)\\right],
              \\qquad w_k = \\frac{2}{N} e^{z_k} z'(\\theta_k)

    for a real function f whose transform F satisfies F(conj s) = conj F(s).

    Args:
        n: number N of midpoint nodes on the whole contour (even; half of them are used).

    Returns:
        (z, w): complex arrays of length N/2 (dimensionless).
    """
    if n < 4 or n % 2:
        msg = f"n = {n} is out of range; valid values are even integers >= 4."
        raise ValueError(msg)
    theta = (np.arange(n // 2) + 0.5) * (2.0 * np.pi / n)  # midpoints in (0, pi)
    a = _TALBOT_ALPHA * theta
    z = n * (_TALBOT_MU * theta / np.tan(a) + _TALBOT_SIGMA + 1j * _TALBOT_NU * theta)
    dz = n * (_TALBOT_MU / np.tan(a) - _TALBOT_MU * a / np.sin(a) ** 2 + 1j * _TALBOT_NU)
    w = (2.0 / n) * np.exp(z) * dz
    return z, w


def _laplace_fields(s, r, *, Q, mobility, h, r0, R, lam, G, b, M_inv, cV):
    """Laplace-domain solution at complex frequencies ``s`` (any shape) and radii ``r``.

    Returns (P, p, u, eps, V_out): P and V_out have the shape of s ([Pa s], [m^3 s]); p, u, eps
    have shape s.shape + r.shape ([Pa s], [m s], [s]).
    """
    H = lam + 2.0 * G
    S = M_inv + b * b / H
    s = np.asarray(s, dtype=complex)[..., None]  # (..., 1) to broadcast against r
    q = np.sqrt(s * S / mobility)  # principal branch: Re q >= 0
    qr = q.real
    L = R - r0
    Ps = Q / (2.0 * math.pi * h * mobility)  # pressure scale [Pa]
    A2 = 0.5 * (R * R - r0 * r0)

    i0R, i1R = ive(0, q * R), ive(1, q * R)
    i0a, i1a = ive(0, q * r0), ive(1, q * r0)
    k0R, k1R = kve(0, q * R), kve(1, q * R)
    k0a, k1a = kve(0, q * r0), kve(1, q * r0)
    eR = np.exp(-qr * L)  # |I0(q r0)|-type rescaling between the walls
    eK = np.exp(-q * L)

    # J(r0) = int_{r0}^{R} r p dr = a*jA + beta*jB - D*A2
    jA = (R * i1R - r0 * i1a * eR) / q
    jB = -(R * k1R * eK - r0 * k1a) / q
    g = b / (H * S)  # D = g * C

    shape = np.broadcast_shapes(s.shape)
    mat = np.zeros(shape + (5, 5), dtype=complex)
    rhs = np.zeros(shape + (5,), dtype=complex)
    # unknowns x = (a, beta, C, P, U) with U = 2 G u0 / r0, all in [Pa s]
    # (E1) p(R) = 0
    mat[..., 0, 0] = i0R
    mat[..., 0, 1] = k0R * eK
    mat[..., 0, 2] = -g
    # (E2) p(r0) = P
    mat[..., 1, 0] = i0a * eR
    mat[..., 1, 1] = k0a
    mat[..., 1, 2] = -g
    mat[..., 1, 3] = -1.0
    # (E3) flux, divided by 2 pi h kappa: -r0 q (A I1 - B K1) + cV/(2 pi h kappa) s P = Ps / s
    mat[..., 2, 0] = -r0 * q * i1a * eR
    mat[..., 2, 1] = r0 * q * k1a
    mat[..., 2, 3] = cV / (2.0 * math.pi * h * mobility) * s
    rhs[..., 2] = Ps / s
    # (E4) C - U + P = 0
    mat[..., 3, 2] = 1.0
    mat[..., 3, 3] = 1.0
    mat[..., 3, 4] = -1.0
    # (E5) U + 2G/(H r0^2) (C A2 + b J(r0)) = 0
    c5 = 2.0 * G / (H * r0 * r0)
    mat[..., 4, 0] = c5 * b * jA
    mat[..., 4, 1] = c5 * b * jB
    mat[..., 4, 2] = c5 * (A2 - b * g * A2)
    mat[..., 4, 4] = 1.0
    x = np.linalg.solve(mat, rhs[..., None])[..., 0]
    a, beta, C, P = (x[..., i] for i in range(4))  # shape (..., 1), broadcasts against r

    rr = np.asarray(r, dtype=float)
    qrr = q * rr
    e_i = np.exp(-qr * (R - rr))
    e_k = np.exp(-q * (rr - r0))
    D = g * C
    p = a * ive(0, qrr) * e_i + beta * kve(0, qrr) * e_k - D
    # J(r) = int_r^R s p ds
    J = (a * (R * i1R - rr * ive(1, qrr) * e_i) / q
         - beta * (R * k1R * eK - rr * kve(1, qrr) * e_k) / q
         - D * 0.5 * (R * R - rr * rr))
    u = -(C * 0.5 * (R * R - rr * rr) + b * J) / (H * rr)
    eps = (C + b * p) / H
    # cumulative outflow through r = R: V_out^ = -2 pi R h kappa p'(R) / s
    dpdR = q * (a * i1R - beta * k1R * eK)
    V_out = -2.0 * math.pi * R * h * mobility * dpdR / s
    return P[..., 0], p, u, eps, V_out[..., 0]


def single_phase_transient(
    t,
    r,
    *,
    Q: float,
    mobility: float,
    h: float,
    r0: float,
    R: float,
    K: float,
    nu: float,
    b: float,
    M: float,
    c_sys: float,
    V_sys: float,
    n_nodes: int = 24,
) -> dict[str, np.ndarray]:
    """Transient single-phase poroelastic radial injection at constant rate, by Laplace transform.

    Solves (see the module docstring for the derivation)

    .. math::
        b\\,\\partial_t\\epsilon_{kk} + \\frac{1}{M}\\partial_t p
            = \\kappa\\,r^{-1}\\partial_r(r\\partial_r p),\\qquad
        (\\lambda+2G)\\epsilon_{kk} - b p = C(t),

        p(R) = u(R) = 0,\\quad \\sigma_{rr}(r_0) = -p(r_0) = -P_{inj},\\quad
        2\\pi r_0 h\\kappa(-\\partial_r p)(r_0) = Q - c_{sys}V_{sys}\\dot P_{inj},

    from rest, with :math:`\\lambda = 3K\\nu/(1+\\nu)`, :math:`G = 3K(1-2\\nu)/(2(1+\\nu))`
    (paper eqs. 11-16 and 17-21 with the saturation frozen). The long-time limit is steady
    radial flow, :math:`P_{inj} \\to Q\\ln(R/r_0)/(2\\pi h\\kappa)`.

    Accuracy: about 1e-12 relative to the field's scale for ``n_nodes = 24`` (the inversion
    error decays like exp(-1.36 n_nodes) until round-off, which grows slowly with n_nodes).
    At very late times cancellation in the displacement integral (terms ~ 1/|q R|^2 at small
    |s|) costs digits: u_r is good to 5e-11 at t = 1e3 S R^2/kappa and 6e-9 at 1e5 S R^2/kappa;
    use the steady solution beyond.

    Args:
        t: times [s], any 1-d array; t <= 0 returns zeros (the initial state).
        r: radii [m], r0 <= r <= R, 1-d array.
        Q: injection rate [m^3/s].
        mobility: kappa = k/eta [m^2/(Pa s)].
        h: cell gap [m].
        r0, R: port and outer radii [m].
        K: drained bulk modulus [Pa]. nu: drained Poisson ratio [-]. b: Biot coefficient [-].
        M: Biot modulus [Pa] (``math.inf`` for incompressible constituents, if b > 0).
        c_sys: injection-system compressibility [1/Pa]. V_sys: its volume [m^3].
        n_nodes: number N of Talbot nodes (even).

    Returns:
        dict with ``t`` [s] and ``r`` [m] (as given), ``P_inj`` (shape t) [Pa], ``p`` (t x r)
        [Pa], ``u_r`` (t x r) [m], ``eps_kk`` (t x r) [-], ``C`` (shape t) [Pa] (the uniform
        H eps_kk - b p), ``V_out`` (shape t) [m^3] (the volume of fluid that has left through
        r = R, int_0^t 2 pi R h kappa (-dp/dr)(R) dt), and ``storage``
        S = 1/M + b^2/(lambda+2G) [1/Pa].
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    r = np.atleast_1d(np.asarray(r, dtype=float))
    if t.ndim != 1 or r.ndim != 1:
        msg = "t and r must be one-dimensional arrays of times [s] and radii [m]."
        raise ValueError(msg)
    for name, value in (("Q", Q), ("mobility", mobility), ("h", h), ("r0", r0), ("R", R),
                        ("K", K), ("M", M)):
        if not value > 0.0:
            msg = f"{name} = {value!r} is out of range; valid range is (0, inf)."
            raise ValueError(msg)
    if not -1.0 < nu < 0.5:
        msg = f"nu = {nu!r} is out of range; valid range is (-1, 0.5)."
        raise ValueError(msg)
    if not 0.0 <= b <= 1.0:
        msg = f"b = {b!r} is out of range; valid range is [0, 1]."
        raise ValueError(msg)
    if r0 >= R or np.any(r < r0 * (1 - 1e-12)) or np.any(r > R * (1 + 1e-12)):
        msg = f"r must lie in [r0, R] = [{r0:g}, {R:g}] m with r0 < R."
        raise ValueError(msg)
    if c_sys < 0.0 or V_sys < 0.0:
        msg = f"c_sys = {c_sys!r}, V_sys = {V_sys!r} are out of range; valid range is [0, inf)."
        raise ValueError(msg)
    lam, G = lame(K, nu)
    H = lam + 2.0 * G
    M_inv = 0.0 if math.isinf(M) else 1.0 / M
    S = M_inv + b * b / H
    if not S > 0.0:
        msg = "storage 1/M + b^2/(lambda + 2G) is zero; give a finite M or b > 0."
        raise ValueError(msg)

    nt, nr = t.size, r.size
    out = {
        "P_inj": np.zeros(nt),
        "p": np.zeros((nt, nr)),
        "u_r": np.zeros((nt, nr)),
        "eps_kk": np.zeros((nt, nr)),
        "C": np.zeros(nt),
        "V_out": np.zeros(nt),
    }
    pos = t > 0.0
    if np.any(pos):
        z, w = talbot_nodes(n_nodes)
        tp = t[pos]
        s = z[None, :] / tp[:, None]  # (nt+, N/2)
        with np.errstate(all="ignore"):  # harmless underflow in scaled Bessel factors
            P, p, u, eps, V_out = _laplace_fields(
                s, r, Q=Q, mobility=mobility, h=h, r0=r0, R=R, lam=lam, G=G, b=b,
                M_inv=M_inv, cV=c_sys * V_sys)
            # C = H eps_kk - b p, the same at every radius
            Cs = H * eps[..., 0] - b * p[..., 0]
        inv_t = 1.0 / tp
        out["P_inj"][pos] = np.imag(P * w).sum(axis=-1) * inv_t
        out["C"][pos] = np.imag(Cs * w).sum(axis=-1) * inv_t
        out["V_out"][pos] = np.imag(V_out * w).sum(axis=-1) * inv_t
        for key, val in (("p", p), ("u_r", u), ("eps_kk", eps)):
            out[key][pos] = np.imag(val * w[None, :, None]).sum(axis=1) * inv_t[:, None]
    out["t"] = t
    out["r"] = r
    out["storage"] = S
    return out
