"""Michell's solution: a plane-strain elastic annulus loaded at its inner wall by a Fourier mode.

The annulus r0 <= r <= R carries the total traction sigma_rr(r0) = -(p0 + p_n cos n theta),
sigma_rtheta(r0) = 0 at its inner wall and is clamped, u_r = u_theta = 0, at its outer wall.
This is the off-symmetry check of the two-dimensional model's mechanics (issue 18, item 2.2):
the axisymmetric (Lame) part plus one Fourier mode n >= 2 of Michell's general solution, whose
four constants follow from the four boundary conditions. SI units, tension positive (the
paper's convention).

Michell's Airy function for the mode, phi = (a r^{n+2} + b r^{2-n} + c r^n + d r^{-n}) cos n theta,
gives displacements that are powers r^k with k = n + 1, 1 - n, n - 1, -n - 1; they are written here
in the displacement form, which takes the clamped wall directly.
"""

from __future__ import annotations

import numpy as np

_ROUND = 1e-12  # relative slack on r0 <= r <= R for radii computed in floating point


def _check(*, r0: float, R: float, lam: float, G: float) -> None:
    if not (np.isfinite(r0) and r0 > 0.0):
        msg = f"r0 = {r0!r} m is not valid; the inner radius must be finite and > 0"
        raise ValueError(msg)
    if not (np.isfinite(R) and R > r0):
        msg = f"R = {R!r} m is not valid; the outer radius must be finite and > r0 = {r0!r} m"
        raise ValueError(msg)
    if not (np.isfinite(G) and G > 0.0):
        msg = f"G = {G!r} Pa is not valid; the shear modulus must be finite and > 0"
        raise ValueError(msg)
    if not (np.isfinite(lam) and lam > -2.0 * G / 3.0):
        msg = (f"lam = {lam!r} Pa is not valid; the Lame constant must be > -2 G / 3 = "
               f"{-2.0 * G / 3.0!r} Pa (positive bulk modulus)")
        raise ValueError(msg)


def _radii(r, *, r0: float, R: float) -> np.ndarray:
    r = np.asarray(r, dtype=float)
    if r.size and (np.min(r) < r0 * (1.0 - _ROUND) or np.max(r) > R * (1.0 + _ROUND)):
        msg = (f"r spans [{np.min(r)!r}, {np.max(r)!r}] m, which is not valid; "
               f"the radii must lie in [r0, R] = [{r0!r}, {R!r}] m")
        raise ValueError(msg)
    return r


def _mode_terms(n: int, lam: float, G: float):
    """The exponents k and shapes (alpha_k, beta_k) of the four power-law displacement solutions.

    With u_r = a r^k cos n theta, u_theta = b r^k sin n theta, the dilatation is
    e = E r^{k-1} cos n theta with E = a (k + 1) + n b, and the rotation is
    omega = W r^{k-1} sin n theta with W = b (k + 1) + n a. Navier's equations
    (lambda + 2G) grad e - G curl curl u = 0 reduce to (lambda + 2G)(k - 1) E = G n W and
    G (k - 1) W = (lambda + 2G) n E, so either E = W = 0 (k = -1 +- n) or (k - 1)^2 = n^2.
    The shapes (a, b) = (alpha, beta) are scaled to max(|alpha|, |beta|) = 1 rather than to
    alpha = 1, which would be infinite at nu = 0 and n = 2 (the k = 3 solution has no radial
    part there).
    """
    H = lam + 2.0 * G
    ks, alphas, betas = [], [], []
    for s in (1.0, -1.0):  # k = 1 + s n: (lambda + 2G) s E = G W
        k = 1.0 + s * n
        ks.append(k)
        alphas.append(G * (k + 1.0) - H * s * n)
        betas.append(H * s * (k + 1.0) - G * n)
    for k in (n - 1.0, -n - 1.0):  # E = W = 0: n a + (k + 1) b = 0
        ks.append(k)
        alphas.append(float(n))
        betas.append(-(k + 1.0))
    alphas, betas = np.array(alphas), np.array(betas)
    norm = np.maximum(np.abs(alphas), np.abs(betas))  # unit shapes: a balanced 4 x 4 system
    return np.array(ks), alphas / norm, betas / norm


def _mode_rows(r, n: int, ks, alphas, betas, lam: float, G: float, r0: float, R: float):
    """Coefficient rows (per unit c_k) of u_r, u_theta [m], sigma_rr, sigma_tt, sigma_rt [Pa].

    Solution k is u_r = c_k alpha_k a (r/a)^k cos n theta, u_theta = c_k beta_k a (r/a)^k
    sin n theta with a = R for the growing powers (k > 0) and a = r0 for the decaying ones, so
    that every power is at most one in the annulus and the 4 x 4 system stays well scaled.
    """
    ref = np.where(ks > 0.0, R, r0)
    rho = np.asarray(r, dtype=float)[..., None] / ref
    pw = rho**ks  # (r/a)^k
    pw1 = rho ** (ks - 1.0)  # (r/a)^{k-1}: strains per unit c_k
    e = (alphas * (ks + 1.0) + n * betas) * pw1
    eps_rr = alphas * ks * pw1
    eps_tt = (alphas + n * betas) * pw1
    gam_rt = ((ks - 1.0) * betas - n * alphas) * pw1
    return (ref * alphas * pw, ref * betas * pw, lam * e + 2.0 * G * eps_rr,
            lam * e + 2.0 * G * eps_tt, G * gam_rt)


def michell_mode(r, theta, n: int, *, r0: float, R: float, p_n: float, lam: float,
                 G: float, tau_n: float = 0.0) -> dict[str, np.ndarray]:
    """The Fourier mode n >= 2 of the clamped annulus with inner traction -p_n cos n theta.

    .. math::
        u_r = \\sum_k c_k \\alpha_k r^k \\cos n\\theta,\\qquad
        u_\\theta = \\sum_k c_k \\beta_k r^k \\sin n\\theta,
        \\qquad k \\in \\{n+1,\\ 1-n,\\ n-1,\\ -n-1\\},

        (\\alpha, \\beta)_{1\\pm n} = \\big(G(2\\pm n) \\mp (\\lambda+2G) n,\\
        \\pm(\\lambda+2G)(2\\pm n) - G n\\big),\\qquad
        (\\alpha, \\beta)_{\\pm n-1} = (n, \\mp n),

    with strains :math:`\\varepsilon_{rr} = \\partial_r u_r`,
    :math:`\\varepsilon_{\\theta\\theta} = (u_r + \\partial_\\theta u_\\theta)/r`,
    :math:`\\gamma_{r\\theta} = \\partial_\\theta u_r / r + \\partial_r u_\\theta - u_\\theta / r`,
    Hooke's law :math:`\\sigma = \\lambda\\,\\mathrm{tr}\\,\\varepsilon\\,I + 2G\\varepsilon`,
    and the four amplitudes :math:`c_k` solved from :math:`u_r(R) = u_\\theta(R) = 0`,
    :math:`\\sigma_{rr}(r_0) = -p_n \\cos n\\theta`,
    :math:`\\sigma_{r\\theta}(r_0) = -\\tau_n \\sin n\\theta` (0 by default).

    Args:
        r: radii [m] in [r0, R] (broadcast against ``theta``).
        theta: polar angles [rad].
        n: the Fourier mode, an integer >= 2 (n = 1 has a double root and log terms; n = 0 is
            :func:`lame_annulus`).
        r0: inner radius [m], > 0.
        R: outer radius [m], > r0.
        p_n: amplitude of the inner pressure mode [Pa] (positive: compression at theta = 0).
        tau_n: amplitude of a tangential traction tau_n sin n theta applied to the inner wall
            in the +theta direction [Pa] (default 0).
        lam: Lame's first constant [Pa], > -2G/3.
        G: shear modulus [Pa], > 0.

    Returns:
        ``u_r``, ``u_theta`` [m] and ``sigma_rr``, ``sigma_tt``, ``sigma_rt`` [Pa] on the
        broadcast shape of ``r`` and ``theta``.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
        msg = f"n = {n!r} is not valid; the Fourier mode must be an integer >= 2"
        raise ValueError(msg)
    _check(r0=r0, R=R, lam=lam, G=G)
    r, theta = np.broadcast_arrays(_radii(r, r0=r0, R=R), np.asarray(theta, dtype=float))
    terms = _mode_terms(int(n), lam, G)
    ur_R, ut_R, _, _, _ = _mode_rows(R, n, *terms, lam, G, r0, R)
    _, _, srr_0, _, srt_0 = _mode_rows(r0, n, *terms, lam, G, r0, R)
    A = np.array([ur_R / R, ut_R / R, srr_0 / G, srt_0 / G])  # rows of order one
    c = np.linalg.solve(A, np.array([0.0, 0.0, -p_n / G, -tau_n / G]))
    ur, ut, srr, stt, srt = (row @ c for row in _mode_rows(r, n, *terms, lam, G, r0, R))
    cos, sin = np.cos(n * theta), np.sin(n * theta)
    return {"u_r": ur * cos, "u_theta": ut * sin, "sigma_rr": srr * cos, "sigma_tt": stt * cos,
            "sigma_rt": srt * sin}


def lame_annulus(r, *, r0: float, R: float, p0: float, lam: float,
                 G: float) -> dict[str, np.ndarray]:
    """The axisymmetric part: inner pressure p0 and a clamped outer wall (Lame).

    .. math::
        u_r = A r + \\frac{B}{r},\\qquad B = -A R^2,\\qquad
        A = -\\frac{p_0}{2(\\lambda + G) + 2G R^2/r_0^2},

        \\sigma_{rr} = 2(\\lambda + G) A - \\frac{2 G B}{r^2},\\qquad
        \\sigma_{\\theta\\theta} = 2(\\lambda + G) A + \\frac{2 G B}{r^2}.

    Args:
        r: radii [m] in [r0, R]. r0, R: radii [m]. p0: inner pressure [Pa].
        lam: Lame's first constant [Pa]. G: shear modulus [Pa].

    Returns:
        The same keys as :func:`michell_mode` (``u_theta`` and ``sigma_rt`` are zero).
    """
    _check(r0=r0, R=R, lam=lam, G=G)
    r = _radii(r, r0=r0, R=R)
    A = -p0 / (2.0 * (lam + G) + 2.0 * G * (R / r0) ** 2)
    B = -A * R**2
    zero = np.zeros_like(r)
    return {"u_r": A * r + B / r, "u_theta": zero,
            "sigma_rr": 2.0 * (lam + G) * A - 2.0 * G * B / r**2,
            "sigma_tt": 2.0 * (lam + G) * A + 2.0 * G * B / r**2, "sigma_rt": zero.copy()}


def michell_annulus(r, theta, *, r0: float, R: float, p0: float, p2: float, lam: float,
                    G: float) -> dict[str, np.ndarray]:
    """Clamped plane-strain annulus with inner traction sigma_rr(r0) = -(p0 + p2 cos 2 theta).

    The sum of :func:`lame_annulus` (p0) and :func:`michell_mode` with n = 2 (p2):

    .. math::
        \\sigma_{rr}(r_0, \\theta) = -(p_0 + p_2 \\cos 2\\theta),\\quad
        \\sigma_{r\\theta}(r_0, \\theta) = 0,\\quad u_r(R, \\theta) = u_\\theta(R, \\theta) = 0.

    Args:
        r: radii [m] in [r0, R] (broadcast against ``theta``).
        theta: polar angles [rad].
        r0: inner radius [m], > 0.
        R: outer radius [m], > r0.
        p0: uniform inner pressure [Pa].
        p2: amplitude of the cos 2 theta inner pressure [Pa].
        lam: Lame's first constant [Pa], > -2G/3.
        G: shear modulus [Pa], > 0.

    Returns:
        ``u_r``, ``u_theta`` [m], ``sigma_rr``, ``sigma_tt``, ``sigma_rt`` [Pa] (total stresses,
        tension positive) on the broadcast shape of ``r`` and ``theta``.
    """
    mode = michell_mode(r, theta, 2, r0=r0, R=R, p_n=p2, lam=lam, G=G)
    axi = lame_annulus(np.broadcast_to(np.asarray(r, dtype=float), mode["u_r"].shape),
                       r0=r0, R=R, p0=p0, lam=lam, G=G)
    return {key: axi[key] + mode[key] for key in mode}


def lame_onset_pressure(sigma_c: float, *, r0: float, R: float, lam: float, G: float) -> float:
    """Inner pressure [Pa] at which the Lame hoop stress at the hole reaches ``sigma_c``.

    The hoop stress of :func:`lame_annulus` is largest at r0, where it is the largest principal
    stress (sigma_rr(r0) = -p0 < 0), and is proportional to p0:

    .. math::
        \\frac{\\sigma_{\\theta\\theta}(r_0)}{p_0}
        = \\frac{2 G R^2/r_0^2 - 2(\\lambda + G)}{2 G R^2/r_0^2 + 2(\\lambda + G)},
        \\qquad p_c = \\sigma_c \\frac{p_0}{\\sigma_{\\theta\\theta}(r_0)}.

    A damage law with strength sigma_c driven by the largest principal stress therefore starts
    to damage the clamped annulus at p_c (issue 18, item 2.4). If the clamped wall is so close
    (G R^2 / r0^2 <= lambda + G) that the hoop stress is never tensile, p_c is ``math.inf``.

    Args:
        sigma_c: tensile strength [Pa], > 0.
        r0, R: inner and outer radii [m]. lam: Lame's first constant [Pa]. G: shear modulus [Pa].
    """
    _check(r0=r0, R=R, lam=lam, G=G)
    if not (np.isfinite(sigma_c) and sigma_c > 0.0):
        msg = f"sigma_c = {sigma_c!r} Pa is not valid; the strength must be finite and > 0"
        raise ValueError(msg)
    a, b = 2.0 * G * (R / r0) ** 2, 2.0 * (lam + G)
    if a <= b:
        return float("inf")
    return sigma_c * (a + b) / (a - b)
