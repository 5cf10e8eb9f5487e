"""Sub-problem 2 of the plane model: implicit upwind water transport with dispersion.

With the total fluxes F of sub-problem 1 fixed, backward Euler of the water equation in each
cell c (paper eq. 19, the radial model's storage forms):

.. math::
    A_c\\left[\\phi^{*}_c (S_c - S_c^n) + S_c\\,\\Delta\\zeta_c\\right]
    + \\Delta t \\sum_{faces} \\left[F f_w(S_{up}) + D_f (S_c - S_{nb})\\right] = 0,

where D_f = alpha |q|_f a_f / d_f is the mechanical dispersion of a face (dispersivity alpha
= ``dispersion_length`` [m], |q| the Darcy speed averaged to the face, a_f / d_f its area over
the distance between the centres): the regularisation that gives fingers a physical width
(docs/plane_model.md). With alpha = 0 and theta-independent data each ring is exactly the
radial model's transport. The residual is monotone in each S_c (an M-matrix Jacobian), so the
solution stays in [0, 1]. Newton on the sparse Jacobian with the radial model's safeguards:
changes capped at 0.2 and never crossing the inflection point of f_w.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..model.transport import RelativePermeability
from .linear_solver import solve_transport


@dataclass
class PlaneTransportResult:
    S: np.ndarray  # (N, M)
    Fw_in: np.ndarray  # water flux per unit height through the port faces (M,) [m^2/s]
    Fw_out: np.ndarray  # through the wall faces (M,) [m^2/s]
    iterations: int
    residual: float
    converged: bool


class PlaneTransport:
    """Implicit upwind transport on a polar grid (cell areas ``A`` (N, M) per unit height)."""

    def __init__(self, A: np.ndarray, relperm: RelativePermeability, *, tol: float,
                 max_iterations: int, max_change: float = 0.2) -> None:
        self.A = A
        self.kr = relperm
        self.tol, self.max_iterations, self.max_change = tol, max_iterations, max_change
        N, M = A.shape
        c = np.arange(N * M).reshape(N, M)
        # internal faces as (a, b) pairs: radial (ring i-1 -> i), then angular (j -> j+1)
        self.fa = np.concatenate([c[:-1].ravel(), c.ravel()])
        self.fb = np.concatenate([c[1:].ravel(), np.roll(c, -1, axis=1).ravel()])
        self.port, self.wall = c[0], c[-1]

    @staticmethod
    def dispersion(F_r, F_t, tr, alpha: float):
        """D_f = alpha |q|_f a_f / d_f on the internal faces (radial (N-1, M), angular (N, M))."""
        if alpha == 0.0:
            return None, None
        qr = F_r / tr.area_r  # Darcy speeds per face [m/s]
        qt = F_t / tr.area_t
        qr_c = 0.5 * (qr[:-1] + qr[1:])
        qt_c = 0.5 * (qt + np.roll(qt, 1, axis=1))
        speed = np.hypot(qr_c, qt_c)
        Dr = alpha * 0.5 * (speed[:-1] + speed[1:]) * tr.radial[1:-1]
        Dt = alpha * 0.5 * (speed + np.roll(speed, -1, axis=1)) * tr.angular
        return Dr, Dt

    def _fluxes(self, S, Fi, Dc, F0, FN):
        f, df = self.kr.fractional_flow_and_derivative(S)
        up = np.where(Fi >= 0.0, self.fa, self.fb)
        Fw = Fi * f[up] + Dc * (S[self.fa] - S[self.fb])
        dFw = Fi * df[up]
        Fw0 = np.where(F0 >= 0.0, F0, F0 * f[self.port])
        dFw0 = np.where(F0 >= 0.0, 0.0, F0 * df[self.port])
        FwN = np.where(FN >= 0.0, FN * f[self.wall], 0.0)
        dFwN = np.where(FN >= 0.0, FN * df[self.wall], 0.0)
        return Fw, dFw, up, Fw0, dFw0, FwN, dFwN

    def _residual(self, S, S_old, Vphi, Vdz, dt, Fw, Fw0, FwN):
        n = S.size
        div = (np.bincount(self.fa, Fw, n) - np.bincount(self.fb, Fw, n))
        div[self.port] -= Fw0
        div[self.wall] += FwN
        return Vphi * (S - S_old) + S * Vdz + dt * div

    @staticmethod
    def _faces(F_r, F_t, Dr, Dt):
        Fi = np.concatenate([F_r[1:-1].ravel(), F_t.ravel()])
        Dc = (np.zeros_like(Fi) if Dr is None or Dt is None
              else np.concatenate([Dr.ravel(), Dt.ravel()]))
        return Fi, Dc, F_r[0], F_r[-1]

    def saturation_error(self, *, S, S_old, F_r, F_t, Dr, Dt, dt, phi_star, dzeta):
        """|R_c| / (A_c phi*_c) [-], flat: the water balance's residual at the saturation ``S``
        (the solution for other fluxes) with these fluxes F, dispersion D and storage change
        dzeta, as a saturation: the explicit estimate of the change of S_c that solving the
        transport with them would make (all cell arrays (N, M))."""
        A = self.A.ravel()
        Fi, Dc, F0, FN = self._faces(F_r, F_t, Dr, Dt)
        S = S.ravel()
        Fw, _, _, Fw0, _, FwN, _ = self._fluxes(S, Fi, Dc, F0, FN)
        R = self._residual(S, S_old.ravel(), A * phi_star.ravel(), A * dzeta.ravel(), dt,
                           Fw, Fw0, FwN)
        return np.abs(R) / (A * np.maximum(phi_star.ravel(), 1e-300))

    def solve(self, *, S_old, F_r, F_t, Dr, Dt, dt, phi_star, dzeta, S_guess=None):
        """One implicit step; all cell arrays (N, M). Returns :class:`PlaneTransportResult`."""
        shape = S_old.shape
        n = S_old.size
        A = self.A.ravel()
        Vphi = A * phi_star.ravel()
        Vdz = A * dzeta.ravel()
        scale = A * np.maximum(phi_star.ravel(), 1e-300)
        S_old = S_old.ravel()
        S = (S_old if S_guess is None else S_guess.ravel()).copy()
        Fi, Dc, F0, FN = self._faces(F_r, F_t, Dr, Dt)
        S_infl = self.kr.S_inflection
        fa, fb = self.fa, self.fb
        res = np.inf
        for it in range(1, self.max_iterations + 2):
            Fw, dFw, up, Fw0, dFw0, FwN, dFwN = self._fluxes(S, Fi, Dc, F0, FN)
            R = self._residual(S, S_old, Vphi, Vdz, dt, Fw, Fw0, FwN)
            res = float(np.max(np.abs(R) / scale))
            if res <= self.tol or it > self.max_iterations:
                break
            diag = Vphi + Vdz
            diag[self.port] -= dt * dFw0
            diag[self.wall] += dt * dFwN
            d = dt * dFw
            e = dt * Dc
            # face (a -> b): R_a += Fw, R_b -= Fw; Fw depends on S_up and on S_a - S_b
            rows = np.concatenate([np.arange(n), fa, fb, fa, fa, fb, fb])
            cols = np.concatenate([np.arange(n), up, up, fa, fb, fa, fb])
            vals = np.concatenate([diag, d, -d, e, -e, -e, e])
            J = sp.csc_matrix((vals, (rows, cols)), shape=(n, n))
            dS = solve_transport(J, -R)
            if not np.all(np.isfinite(dS)):
                break
            dS = np.clip(dS, -self.max_change, self.max_change)
            S_new = S + dS
            cross = (S - S_infl) * (S_new - S_infl) < 0.0
            S_new[cross] = S_infl
            S = np.clip(S_new, 0.0, 1.0)
        Fw, _, _, Fw0, _, FwN, _ = self._fluxes(S, Fi, Dc, F0, FN)
        R = self._residual(S, S_old, Vphi, Vdz, dt, Fw, Fw0, FwN)
        res = float(np.max(np.abs(R) / scale))
        return PlaneTransportResult(S.reshape(shape), Fw0, FwN, it - 1, res, res <= self.tol)
