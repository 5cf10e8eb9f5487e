"""Fully implicit step: pressure, displacement, injection pressure and saturation at once.

The same discrete equations as the sequential split (:mod:`.flow_mechanics` for the total
fluid and the force balance, :mod:`.transport` for water), but solved simultaneously by
Newton's method, so the mobilities are taken at the end of the step instead of lagging one
split pass behind. The split is kept as ``Numerics.coupling = "sequential"``; after water
breaks through it must take steps of ~1e-3 s to keep its splitting error (the flip-flop of
near-critical saturations at the outlet) below tolerance, which this solver does not need.

Unknowns are interleaved as x = [P_inj, u_0, p_0, S_0, u_1, p_1, S_1, ..., p_{N-1}, S_{N-1}]
(u_N = 0), which makes the Jacobian banded with 4 sub- and 4 super-diagonals; each Newton
iteration is one LAPACK banded LU solve, O(N) (the band is assembled in Fortran order, so
LAPACK takes it without a copy).

Phase fluxes at a face k are F_alpha = (r_k / d_k) lambda_alpha(S_up) (p_left - p_right), with
the upwind cell S_up chosen by the sign of the pressure difference (the total and water fluxes
have one direction in 1-D without gravity or capillarity).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import get_lapack_funcs

from ..grid import RadialGrid
from ..parameters import Numerics, Parameters
from .transport import RelativePermeability

KL = KU = 4
DIAG_ROW = KL + KU  # a[i, j] -> ab[DIAG_ROW + i - j, j]
NB = 2 * KL + KU + 1  # rows of LAPACK's band storage (KL of them for the LU's fill-in)


@dataclass
class CoupledResult:
    P_inj: float
    u: np.ndarray
    p: np.ndarray
    S: np.ndarray
    face_flux: np.ndarray  # total flux / (2 pi h), faces 0..N [m^2/s]
    water_flux: np.ndarray  # water flux / (2 pi h), faces 0..N [m^2/s]
    iterations: int
    residual: float
    converged: bool
    eps: np.ndarray | None = None  # volumetric strain of the cells at the solution [-]
    dzeta: np.ndarray | None = None  # change of fluid content b d eps + dp/M over the step [-]


class CoupledNewton:
    """Newton's method on the fully coupled step."""

    def __init__(self, grid: RadialGrid, params: Parameters, numerics: Numerics,
                 relperm: RelativePermeability, lam_inj: float | None) -> None:
        self.grid, self.prm, self.num, self.kr = grid, params, numerics, relperm
        N = grid.cells
        self.N = N
        self.n = 3 * N + 1
        self.rn = grid.r_node
        self.V = grid.volume
        rc = grid.r
        self.dist = np.concatenate([[rc[0] - self.rn[0]], np.diff(rc), [self.rn[-1] - rc[-1]]])
        self.Gf = self.rn / self.dist  # face geometry r_k / d_k [-]
        self.H = params.lam + 2.0 * params.G
        self.s_u = float(np.mean(grid.dr)) / self.H  # displacement column scale [m/Pa]
        self.c_hat = params.c_sys * params.V_sys / (2.0 * np.pi * params.h)
        self.Q_hat = params.Q / (2.0 * np.pi * params.h)
        self.lam_inj = lam_inj  # None: the first cell's total mobility ('cell' option)
        self.lam_t_outside = float(relperm.mobility_total(0.0))  # oil entering at R
        cells = np.arange(N)
        self.iu = 1 + 3 * np.arange(N)  # u_0..u_{N-1}
        self.ip = 2 + 3 * cells
        self.iS = 3 + 3 * cells
        self._gbsv = get_lapack_funcs("gbsv", (self.V,))
        self._mech = self._mechanics_entries()
        self._pattern()

    # ---- mechanics (linear, static) --------------------------------------------------------
    def _mechanics_entries(self):
        N, H, b, G, rn, V, s = self.N, self.H, self.prm.b, self.prm.G, self.rn, self.V, self.s_u
        rows, cols, vals = [], [], []

        def put(r, c, v):
            rows.append(np.atleast_1d(r))
            cols.append(np.atleast_1d(c))
            vals.append(np.atleast_1d(np.asarray(v, dtype=float)))

        put(1, 0, 1.0)
        put(1, 1, (-H * rn[0] / V[0] - 2.0 * G / rn[0]) * s)
        if N > 1:
            put(1, self.iu[1], H * rn[1] / V[0] * s)
        put(1, self.ip[0], -b)
        j = np.arange(1, N)
        r = self.iu[j]
        put(r, self.iu[j - 1], H * rn[j - 1] / V[j - 1] * s)
        put(r, self.iu[j], -H * rn[j] * (1.0 / V[j] + 1.0 / V[j - 1]) * s)
        jj = j[j + 1 < N]
        put(self.iu[jj], self.iu[jj + 1], H * rn[jj + 1] / V[jj] * s)
        put(r, self.ip[j - 1], b * np.ones_like(j, dtype=float))
        put(r, self.ip[j], -b * np.ones_like(j, dtype=float))
        rows, cols, vals = (np.concatenate(a) for a in (rows, cols, vals))
        # row scale: the largest coefficient of each mechanics row
        scale = np.zeros(self.n)
        np.maximum.at(scale, rows, np.abs(vals))
        self.mech_scale = scale
        return rows, cols, vals / scale[rows]

    def _mechanics_residual(self, P, u, p, eps):
        H, b, G, rn = self.H, self.prm.b, self.prm.G, self.rn
        R = np.empty(self.N)
        R[0] = H * eps[0] - b * p[0] - 2.0 * G * u[0] / rn[0] + P
        R[1:] = H * (eps[1:] - eps[:-1]) - b * (p[1:] - p[:-1])
        return R / self.mech_scale[self.iu]

    # ---- the step --------------------------------------------------------------------------
    def solve(self, *, dt: float, P_old: float, u_old: np.ndarray, p_old: np.ndarray,
              S_old: np.ndarray, eps_old: np.ndarray, phi_star: np.ndarray,
              guess=None) -> CoupledResult:
        """One backward-Euler step of the coupled equations (SI units, see module doc)."""
        prm, num, N, V = self.prm, self.num, self.N, self.V
        b, M = prm.b, prm.M
        P, u, p, S = (P_old, u_old.copy(), p_old.copy(), S_old.copy()) if guess is None else (
            guess[0], guess[1].copy(), guess[2].copy(), guess[3].copy())
        S_infl = self.kr.S_inflection
        wscale = V * np.maximum(phi_star, 1e-3)
        res = res_prev = np.inf
        for it in range(num.max_newton_iterations + 1):
            eps = self.grid.volumetric_strain(u)
            dzeta = b * (eps - eps_old) + (p - p_old) / M
            fl = self._faces(P, p, S)
            F, Fw = fl["F"], fl["Fw"]
            R_inj = dt * F[0] + self.c_hat * (P - P_old) - dt * self.Q_hat
            R_p = V * dzeta + dt * (F[1:] - F[:-1])
            R_w = V * (phi_star * (S - S_old) + S * dzeta) + dt * (Fw[1:] - Fw[:-1])
            R_m = self._mechanics_residual(P, u, p, eps)
            inj_scale = dt * self.Gf[0] * fl["lt"][0] + self.c_hat
            res = max(float(np.max(np.abs(R_p) / wscale)), float(np.max(np.abs(R_w) / wscale)))
            # the round-off floor of the residual: the flux terms are differences of large
            # pressures (P_inj reaches GPa in the rigid limit), so they carry ~eps relative error
            fl_abs = self.Gf * fl["lt"] * fl["p_abs"]  # size of the terms of each flux
            floor = 16 * np.finfo(float).eps * float(
                np.max(dt * (fl_abs[1:] + fl_abs[:-1]) / wscale))
            # converged, or stagnated at the round-off floor just above the tolerance
            if it > 0 and (res <= max(num.newton_tol, floor)
                           or (res <= max(100.0 * num.newton_tol, 10 * floor)
                               and res > 0.5 * res_prev)):
                return CoupledResult(P, u, p, S, F, Fw, it, res, True, eps, dzeta)
            res_prev = res
            if it == num.max_newton_iterations or not np.isfinite(res):
                break
            rhs = np.empty(self.n)
            rhs[0] = R_inj / inj_scale
            rhs[self.iu] = R_m
            rhs[self.ip] = R_p / wscale
            rhs[self.iS] = R_w / wscale
            ab = self._jacobian(dt, S, eps, dzeta, phi_star, fl, inj_scale, wscale)
            _, _, x, info = self._gbsv(KL, KU, ab, -rhs[:, None], overwrite_ab=1, overwrite_b=1)
            if info != 0:
                break
            dx = x[:, 0]
            P = P + dx[0]
            u[:N] += dx[self.iu] * self.s_u
            p = p + dx[self.ip]
            dS = np.clip(dx[self.iS], -0.2, 0.2)
            S_new = S + dS
            cross = (S - S_infl) * (S_new - S_infl) < 0.0
            S_new[cross] = S_infl
            S = np.clip(S_new, 0.0, 1.0)
        fl = self._faces(P, p, S)
        return CoupledResult(P, u, p, S, fl["F"], fl["Fw"], it, res, False)

    def jacobian(self, *, dt: float, P: float, u: np.ndarray, p: np.ndarray, S: np.ndarray,
                 p_old: np.ndarray, eps_old: np.ndarray, phi_star: np.ndarray) -> np.ndarray:
        """The scaled Jacobian that Newton's method solves at the iterate (P, u, p, S), dense.

        For diagnostics: its condition number bounds how far two correct linear solvers'
        answers may differ (tests/model/test_engines.py).
        """
        eps = self.grid.volumetric_strain(u)
        dzeta = self.prm.b * (eps - eps_old) + (p - p_old) / self.prm.M
        fl = self._faces(P, p, S)
        inj_scale = dt * self.Gf[0] * fl["lt"][0] + self.c_hat
        wscale = self.V * np.maximum(phi_star, 1e-3)
        ab = self._jacobian(dt, S, eps, dzeta, phi_star, fl, inj_scale, wscale)
        A = np.zeros((self.n, self.n))
        j = np.arange(self.n)
        for k in range(NB):  # band row k = DIAG_ROW + i - j holds a[i, j]
            i = j + k - DIAG_ROW
            ok = (i >= 0) & (i < self.n)
            A[i[ok], j[ok]] = ab[k, j[ok]]
        return A

    def _faces(self, P, p, S):
        """Face fluxes, mobilities and their derivatives for the current iterate."""
        N, kr = self.N, self.kr
        dp = np.empty(N + 1)
        dp[0] = P - p[0]
        dp[1:N] = p[:-1] - p[1:]
        dp[N] = p[-1]
        up = np.empty(N + 1, dtype=np.int64)
        up[1:N] = np.where(dp[1:N] >= 0.0, np.arange(N - 1), np.arange(1, N))
        up[0] = 0
        up[N] = N - 1
        Su = S[up]
        lw, lo, dlw, dlo = kr.mobilities_and_derivatives(Su)
        lt, dlt = lw + lo, dlw + dlo
        # injection face
        if self.lam_inj is not None:
            lt[0], dlt[0] = self.lam_inj, 0.0
            if dp[0] >= 0.0:
                lw[0], dlw[0] = self.lam_inj, 0.0
            else:  # backflow into the port carries the first cell's water fraction
                f, df = kr.fractional_flow_and_derivative(S[:1])
                lw[0], dlw[0] = self.lam_inj * f[0], self.lam_inj * df[0]
        elif dp[0] >= 0.0:
            lw[0], dlw[0] = lt[0], dlt[0]
        # outer face: backflow brings oil from outside
        if dp[N] < 0.0:
            lt[N], dlt[N], lw[N], dlw[N], up[N] = self.lam_t_outside, 0.0, 0.0, 0.0, -1
        F = self.Gf * lt * dp
        p_abs = np.empty(N + 1)  # |p_left| + |p_right| of each face, for round-off estimates
        p_abs[0] = abs(P) + abs(p[0])
        p_abs[1:N] = np.abs(p[:-1]) + np.abs(p[1:])
        p_abs[N] = abs(p[-1])
        Fw = self.Gf * lw * dp
        return {"dp": dp, "up": up, "lt": lt, "dlt": dlt, "lw": lw, "dlw": dlw, "F": F, "Fw": Fw,
                "p_abs": p_abs}

    def _pattern(self):
        """The static sparsity pattern of the dynamic Jacobian entries, in a fixed order.

        Face k adds +dt F_k to the cell on its left (k - 1) and -dt F_k to the one on its right
        (k); F_k depends on the pressures on both sides and on the upwind saturation, which is
        either neighbour: both options are in the pattern, the inactive one gets a zero.
        """
        N = self.N
        iu, ip, iS = self.iu, self.ip, self.iS
        c = np.arange(N)
        inner = c[c + 1 < N]
        rows = [np.array([0, 0, 0]), ip, ip, ip[inner], iS, iS, iS, iS[inner]]
        cols = [np.array([0, ip[0], iS[0]]), ip, iu, iu[inner + 1], iS, ip, iu, iu[inner + 1]]
        left_p_of_right = np.concatenate([[0], ip[:-1]])  # P_inj for the first cell
        for r in (ip, iS):
            # left-cell contributions (faces 1..N, cells 0..N-1)
            rows += [r, r[:-1], r, r[:-1]]
            cols += [ip, ip[1:], iS, iS[1:]]
            # right-cell contributions (faces 0..N-1, cells 0..N-1)
            rows += [r, r, r[1:], r]
            cols += [left_p_of_right, ip, iS[:-1], iS]
        rows = np.concatenate(rows)
        cols = np.concatenate(cols)
        # flat index into the Fortran-ordered band (the layout LAPACK takes without a copy)
        self._flat = cols * NB + (DIAG_ROW + rows - cols)
        self._inner = inner
        self._cells = np.arange(N)
        # the static mechanics rows as a band
        mr, mc, mv = self._mech
        ab = np.zeros((NB, self.n), order="F")
        np.add.at(ab, (DIAG_ROW + mr - mc, mc), mv)
        self.ab_static = ab

    def _jacobian(self, dt, S, eps, dzeta, phi_star, fl, inj_scale, wscale):
        N, V, rn, b, M, s_u = self.N, self.V, self.rn, self.prm.b, self.prm.M, self.s_u
        inner = self._inner
        G0 = self.Gf[0]
        d_inj = dt * G0 * fl["dlt"][0] * fl["dp"][0] if self.lam_inj is None else 0.0
        w = 1.0 / wscale
        w_in = w[inner]
        vals = [np.array([dt * G0 * fl["lt"][0] + self.c_hat, -dt * G0 * fl["lt"][0],
                          d_inj]) / inj_scale,
                V / M * w, -b * rn[:-1] * s_u * w, b * rn[inner + 1] * s_u * w_in,
                V * (phi_star + dzeta) * w, V * S / M * w,
                -S * b * rn[:-1] * s_u * w, S[inner] * b * rn[inner + 1] * s_u * w_in]
        g = dt * self.Gf
        up = fl["up"]
        up_is_left = up[1:] == self._cells  # face k's upwind cell is k - 1 (faces 1..N)
        up_is_right = up[:N] == self._cells  # face k's upwind cell is k (faces 0..N-1)
        for lam, dlam in ((fl["lt"], fl["dlt"]), (fl["lw"], fl["dlw"])):
            coef = g * lam
            der = g * dlam * fl["dp"]
            dl = np.where(up_is_left, der[1:], 0.0)
            dr = np.where(up_is_right, der[:N], 0.0)
            vals += [coef[1:] * w, -coef[1:N] * w[:-1], dl * w, dr[1:] * w[:-1],
                     -coef[:N] * w, coef[:N] * w, -dl[:-1] * w[1:], -dr * w]
        vals = np.concatenate(vals)
        ab = np.bincount(self._flat, weights=vals, minlength=self.ab_static.size)
        return ab.reshape(self.n, NB).T + self.ab_static  # Fortran order: no copy in gbsv
