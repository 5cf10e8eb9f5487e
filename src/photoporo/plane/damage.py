"""Wu's phase-field cohesive zone model (PF-CZM, J. Mech. Phys. Solids 103, 2017, 72-99).

The damage d in [0, 1] minimises, with the strain frozen (the staggered scheme),

.. math::
    \\int g(d)\\,\\mathcal{H} + \\frac{G_f}{\\pi\\ell}\\left(2d - d^2 + \\ell^2|\\nabla d|^2\\right)
    dA, \\qquad
    g(d) = \\frac{(1-d)^2}{(1-d)^2 + a_1 d (1 + a_2 d)},\\quad
    a_1 = \\frac{4 E_0 G_f}{\\pi \\ell \\sigma_c^2},\\ a_2 = -\\frac12,

(linear softening), with the history field H = max(sigma_c^2 / (2 E_0), max over past times of
<sigma'_1>^2 / (2 E_0)), the Rankine-type tensile driving force of the largest principal
effective stress of the undamaged skeleton. By construction the homogeneous response peaks at
the strength sigma_c whatever the regularisation length ell (tests/verification/
test_plane_damage.py), and damage starts where sigma'_1 first reaches sigma_c. Irreversible:
H never decreases and d is bounded below by its previous value.

The stiffness is degraded in tension only (Amor's volumetric-deviatoric split, the sign of
eps_kk taken from the last accepted step): K_eff = K (g chi + 1 - chi), G_eff = g G with
chi = [eps_kk > 0]. The permeability rises where damaged:
k = k_het (1 + (k_d / k0 - 1) d^2) with k_d / k0 = ``damaged_permeability_ratio``.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

A2 = -0.5  # linear softening (Wu 2017, Table 1)
D_MAX = 1.0 - 1e-9  # d stays below 1, so the degraded stiffness stays positive


class CohesiveDamage:
    """The PF-CZM constants of a parameter set."""

    def __init__(self, *, E0: float, sigma_c: float, G_f: float, ell: float) -> None:
        self.E0, self.sigma_c, self.G_f, self.ell = E0, sigma_c, G_f, ell
        self.a1 = 4.0 * E0 * G_f / (math.pi * ell * sigma_c**2)
        self.c1 = G_f / (math.pi * ell)  # [J/m^3]
        self.c2 = 2.0 * G_f * ell / math.pi  # [J/m]
        self.H0 = sigma_c**2 / (2.0 * E0)  # the threshold [J/m^3]

    def g(self, d):
        """Energetic degradation g(d) [-]."""
        d = np.asarray(d, dtype=float)
        q = (1.0 - d) ** 2
        return q / (q + self.a1 * d * (1.0 + A2 * d))

    def dg(self, d):
        """g'(d) and g''(d) [-]."""
        d = np.asarray(d, dtype=float)
        a1 = self.a1
        q, dq, ddq = (1.0 - d) ** 2, -2.0 * (1.0 - d), 2.0
        s, ds, dds = a1 * d * (1.0 + A2 * d), a1 * (1.0 + 2.0 * A2 * d), 2.0 * a1 * A2
        den = q + s
        dden = dq + ds
        g1 = (dq * den - q * dden) / den**2
        # g = q / den: g'' = (ddq den - q dd_den)/den^2 - 2 g' dden / den
        g2 = (ddq * den - q * (ddq + dds)) / den**2 - 2.0 * g1 * dden / den
        return g1, g2

    def driving_force(self, sigma1) -> np.ndarray:
        """<sigma'_1>^2 / (2 E0) [J/m^3] of the largest principal effective stress [Pa]."""
        s = np.maximum(np.asarray(sigma1, dtype=float), 0.0)
        return s * s / (2.0 * self.E0)

    def history(self, H_old, sigma1) -> np.ndarray:
        """max(H_old, driving force, threshold) [J/m^3]."""
        return np.maximum(np.maximum(H_old, self.driving_force(sigma1)), self.H0)

    def local_damage(self, H, *, tol: float = 1e-13, iterations: int = 200) -> np.ndarray:
        """The homogeneous solution g'(d) H + 2 c1 (1 - d) = 0 in [0, 1) (bisection) [-]."""
        H = np.asarray(H, dtype=float)
        out = np.zeros_like(H)
        driven = H > self.H0 * (1.0 + 1e-14)  # elsewhere d = 0
        if not driven.any():
            return out
        Hd = H[driven]  # every interval halves at each pass: the passes are the same for all
        lo, hi = np.zeros_like(Hd), np.full_like(Hd, D_MAX)
        for _ in range(iterations):
            mid = 0.5 * (lo + hi)
            f = self.dg(mid)[0] * Hd + 2.0 * self.c1 * (1.0 - mid)
            lo = np.where(f < 0.0, mid, lo)  # still driven: d is larger
            hi = np.where(f < 0.0, hi, mid)
            if np.max(hi - lo) < tol:
                break
        out[driven] = 0.5 * (lo + hi)
        return out

    def solve(self, H, d_old, area, laplacian: sp.csr_matrix, *, tol: float = 1e-9,
              max_iterations: int = 50):
        """The damage field [-] for the history H (flat) by projected Newton.

        Residual per cell: A (g'(d) H + 2 c1 (1 - d)) + c2 L d = 0, L the FV Laplacian
        (positive semi-definite, zero flux at the port and the wall), d in [d_old, 1).
        Returns (d, iterations, residual, converged); the residual is scaled by 2 A c1.
        Converged when that residual is below ``tol`` or the Newton update below 1e-13 (the
        round-off floor of the residual).
        """
        active = H > self.H0 * (1.0 + 1e-12)
        if not active.any() and not np.any(d_old > 0.0):
            return np.array(d_old, dtype=float), 0, 0.0, True
        d = np.maximum(d_old, np.minimum(self.local_damage(H), D_MAX))
        scale = area * 2.0 * self.c1
        res = math.inf
        for it in range(1, max_iterations + 1):
            g1, g2 = self.dg(d)
            R = area * (g1 * H + 2.0 * self.c1 * (1.0 - d)) + self.c2 * (laplacian @ d)
            free = (d > d_old) | (R < 0.0)  # at the lower bound with R >= 0: d stays
            free &= d < D_MAX
            res = float(np.max(np.abs(R[free]) / scale[free])) if free.any() else 0.0
            if res <= tol:
                return d, it - 1, res, True
            J = sp.diags(area * (g2 * H - 2.0 * self.c1)) + self.c2 * laplacian
            Jf = J[free][:, free]
            dd = spsolve(Jf.tocsc(), -R[free])
            d_new = d.copy()
            d_new[free] = np.clip(d[free] + np.clip(dd, -0.25, 0.25), d_old[free], D_MAX)
            change = float(np.max(np.abs(d_new - d)))
            d = d_new
            if change < 1e-13:
                return d, it, res, True
        return d, max_iterations, res, False


def laplacian_matrix(radial_T: np.ndarray, angular_T: np.ndarray) -> sp.csr_matrix:
    """FV matrix of -div grad (sum over faces of T (d_c - d_nb)) with zero flux at r0 and R.

    Args:
        radial_T: area / distance of the radial faces (N+1, M) [-]; faces 0 and N unused.
        angular_T: area / distance of the angular faces (N, M) [-].
    """
    N, M = angular_T.shape
    c = np.arange(N * M).reshape(N, M)
    a = np.concatenate([c[:-1].ravel(), c.ravel()])
    b = np.concatenate([c[1:].ravel(), np.roll(c, -1, axis=1).ravel()])
    T = np.concatenate([radial_T[1:N].ravel(), angular_T.ravel()])
    rows = np.concatenate([a, b, a, b])
    cols = np.concatenate([a, b, b, a])
    vals = np.concatenate([T, T, -T, -T])
    return sp.csr_matrix((vals, (rows, cols)), shape=(N * M, N * M))


def principal_max(s_rr, s_tt, s_rt):
    """Largest principal value of the 2-D stress (s_rr, s_tt, s_rt) [Pa]."""
    mean = 0.5 * (s_rr + s_tt)
    rad = np.sqrt((0.5 * (s_rr - s_tt)) ** 2 + s_rt**2)
    return mean + rad


def damaged_permeability(k_het, d, ratio: float) -> np.ndarray:
    """k / k0 = k_het (1 + (ratio - 1) d^2) [-]."""
    return k_het * (1.0 + (ratio - 1.0) * np.asarray(d) ** 2)


def degraded_moduli(K: float, G: float, g, tension) -> tuple[np.ndarray, np.ndarray]:
    """Amor-split Lame constants (lambda_eff, G_eff) [Pa] of cells with degradation g and
    tension mask ``tension`` (eps_kk > 0)."""
    chi = np.asarray(tension, dtype=float)
    K_eff = K * (g * chi + 1.0 - chi)
    G_eff = g * G
    return K_eff - 2.0 * G_eff / 3.0, G_eff


def sigma_c_from_polymer(C: float, K: float) -> float:
    """Tensile strength sigma_c = K (28.23 C + 0.37) [Pa] from the polymer content C [-].

    The paper's empirical fit of its experiments, sigma~'_c = P_inj^frac / K = 28.23 C + 0.37
    (Fig. 9c; C as a mass fraction, e.g. 0.044 for 4.4 %): the injection pressure at the onset
    of fracturing over the bulk modulus, used here as the strength of the cohesive law.
    Not a measured material strength.

    Args:
        C: polymer content (mass of polyurethane over mass of particles) [-], in [0, 0.1].
        K: drained bulk modulus [Pa].
    """
    if not 0.0 <= C <= 0.1:
        msg = (f"C = {C!r} is out of range; valid range is [0, 0.1] "
               "(a mass fraction: 4.4 % is 0.044).")
        raise ValueError(msg)
    return K * (28.23 * C + 0.37)
