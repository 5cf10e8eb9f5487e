"""The tension-compression split of the damaged stiffness (``damage_split``).

Plane strain (eps_zz = 0), strain (eps_rr, eps_tt, gamma_rt = 2 eps_rt), degradation g [-].

- ``"spectral"`` (Miehe, Hofacker & Welschinger, CMAME 199, 2010): with the principal strains
  e_1 >= e_2 (closed form in 2-D) and tr = e_1 + e_2,

  .. math::
      \\psi = g\\,\\psi^+ + \\psi^-,\\qquad
      \\psi^\\pm = \\frac{\\lambda}{2}\\langle tr\\rangle_\\pm^2
                 + G\\,(\\langle e_1\\rangle_\\pm^2 + \\langle e_2\\rangle_\\pm^2),

  sigma' = d psi / d eps = lambda m_tr tr I + 2 G sum_i m_i e_i n_i n_i with m = g where the
  argument is positive and 1 otherwise: a crack opens in its principal direction of tension
  while the pack keeps its full stiffness in compression, shear included.
- ``"volumetric-deviatoric"`` (Amor, Marigo & Maurini, JMPS 57, 2009): K degraded only when
  eps_kk > 0, G always (:func:`.damage.degraded_moduli`).

The spectral stress is nonlinear in the strain. The mechanics stays linear as the damage
already is (staggered): each step uses :func:`spectral_moduli`, the stiffness of the split at
the strain of the last accepted step, in its principal frame secant in the normal components
(so C eps_old = sigma'(eps_old) exactly) and tangent in shear, G (f(e_1) - f(e_2))/(e_1 - e_2)
with f(e) = m(e) e (the derivative of the isotropic tensor function), rotated to (r, theta).
It is symmetric positive definite (every factor between g and 1 of the undamaged one).
"""

from __future__ import annotations

import numpy as np

DAMAGE_SPLITS = ("spectral", "volumetric-deviatoric")


def principal_strains(err, ett, gam):
    """(e_1, e_2, a): principal strains e_1 >= e_2 [-] and the angle a of e_1's direction
    from the r axis [rad] of the plane strain (eps_rr, eps_tt, gamma_rt)."""
    mean = 0.5 * (err + ett)
    rad = np.sqrt((0.5 * (err - ett)) ** 2 + (0.5 * gam) ** 2)
    a = 0.5 * np.arctan2(gam, err - ett)
    return mean + rad, mean - rad, a


def _m(x, g):
    return np.where(x > 0.0, g, 1.0)


def spectral_energy(lam, G, g, err, ett, gam):
    """psi = g psi+ + psi- [J/m^3] of the spectral split (Lame constants [Pa], g [-])."""
    e1, e2, _ = principal_strains(err, ett, gam)
    tr = err + ett
    pos = lambda x: np.maximum(x, 0.0)  # noqa: E731
    neg = lambda x: np.minimum(x, 0.0)  # noqa: E731
    psi_p = 0.5 * lam * pos(tr) ** 2 + G * (pos(e1) ** 2 + pos(e2) ** 2)
    psi_m = 0.5 * lam * neg(tr) ** 2 + G * (neg(e1) ** 2 + neg(e2) ** 2)
    return g * psi_p + psi_m


def spectral_stress(lam, G, g, err, ett, gam):
    """(sigma'_rr, sigma'_tt, sigma'_rt) [Pa] of the spectral split at the strain."""
    e1, e2, a = principal_strains(err, ett, gam)
    tr = err + ett
    s_v = lam * _m(tr, g) * tr
    s1 = s_v + 2.0 * G * _m(e1, g) * e1
    s2 = s_v + 2.0 * G * _m(e2, g) * e2
    c, s = np.cos(a), np.sin(a)
    return c * c * s1 + s * s * s2, s * s * s1 + c * c * s2, c * s * (s1 - s2)


def spectral_moduli(lam, G, g, err, ett, gam) -> np.ndarray:
    """The lagged stiffness of the spectral split at a strain, Voigt (r, theta, gamma) [Pa].

    Returns C (6, n) = (C11, C12, C13, C22, C23, C33) with sigma'_rr = C11 eps_rr + C12 eps_tt
    + C13 gamma, sigma'_tt = C12 eps_rr + C22 eps_tt + C23 gamma, sigma'_rt = C13 eps_rr +
    C23 eps_tt + C33 gamma.
    """
    err, ett, gam = (np.asarray(x, dtype=float) for x in (err, ett, gam))
    g = np.broadcast_to(np.asarray(g, dtype=float), err.shape)
    e1, e2, a = principal_strains(err, ett, gam)
    tr = err + ett
    Lt = lam * _m(tr, g)
    m1, m2 = _m(e1, g), _m(e2, g)
    A, B, D = Lt + 2.0 * G * m1, Lt, Lt + 2.0 * G * m2
    de = e1 - e2
    close = de <= 1e-12 * np.maximum(np.abs(e1) + np.abs(e2), 1e-300)
    S = G * np.where(close, 0.5 * (m1 + m2),
                     (m1 * e1 - m2 * e2) / np.where(close, 1.0, de))
    c, s = np.cos(a), np.sin(a)
    cc, ss, cs = c * c, s * s, c * s
    # T maps (eps_rr, eps_tt, gamma) to the principal (e_11, e_22, gamma_12); C = T^T C12 T
    T = np.array([[cc, ss, cs], [ss, cc, -cs], [-2.0 * cs, 2.0 * cs, cc - ss]])
    C12 = np.array([[A, B, np.zeros_like(A)], [B, D, np.zeros_like(A)],
                    [np.zeros_like(A), np.zeros_like(A), S]])
    C = np.einsum("ki...,kl...,lj...->ij...", T, C12, T)
    return np.stack([C[0, 0], C[0, 1], C[0, 2], C[1, 1], C[1, 2], C[2, 2]])


def isotropic_voigt(lam, G) -> np.ndarray:
    """Voigt coefficients (6, n) of isotropic Lame constants [Pa] (the same layout)."""
    lam, G = np.broadcast_arrays(np.asarray(lam, dtype=float), np.asarray(G, dtype=float))
    z = np.zeros_like(lam)
    return np.stack([lam + 2 * G, lam, z, lam + 2 * G, z, G])
