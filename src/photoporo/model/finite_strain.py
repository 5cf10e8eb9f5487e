"""Finite-strain step: residual and Newton solve of the large-deformation two-phase model.

Lagrangian finite volumes on the reference grid X (the nodes of :class:`RadialGrid`), current
radii r = X + u. Per cell i (all quantities per 2 pi h):

- stretches lambda_r = (r_+ - r_-)/(X_+ - X_-), lambda_t = (r_+ + r_-)/(X_+ + X_-), so that
  J = lambda_r lambda_t = (r_+^2 - r_-^2)/(X_+^2 - X_-^2) exactly;
- fluid content phi_L = phi0 + b (J - 1) + p/M and current porosity n = phi_L/J
  (:mod:`.porosity`);
- water and total fluid in conservative form, backward Euler,
  V0 (phi_L S - phi_L^n S^n) + dt (F_w,i+1 - F_w,i) = 0 and V0 (phi_L - phi_L^n) + dt
  (F_i+1 - F_i) = 0, with Darcy fluxes through the material faces in the current
  configuration F = r_f k(n_f) lambda_r / (r_c,right - r_c,left) (p_left - p_right), upwind
  Corey mobilities (as the linear model) and the harmonic mean of the cells' k(n);
- the force balance d(X P_rR)/dX = P_tT of the skeleton (:mod:`.hyperelastic`: Ehlers-Eipper
  with its compaction point J_c = 1 - phi0/b, or neo-Hookean; ``Numerics.skeleton``)
  rewritten as d/dX [P_rR + 2G u/X] + N/X = 0 with N = P_rR - P_tT - 2G (lambda_r - lambda_t)
  = O(strain^2): between cell centres, A_j - A_{j-1} + N_{j-1} ln(X_j/X_c,j-1) +
  N_j ln(X_c,j/X_j) = 0 with A = P_rR + 2G (lambda_t - 1). Its linearisation is exactly the
  linear model's discrete force balance (:mod:`.coupled`), so the two models agree to first
  order in the load on the same grid;
- the port: P_rR(X0) = -(r_port/X0) P_inj (the total radial stress at the deformed port
  balances P_inj), u_N = 0, p(R) = 0; the injection system
  dt F_0 + c_sys V_sys (P - P^n)/(2 pi h) + (r_port^2 - r_port^n^2)/2 = dt Q/(2 pi h).

The unknowns are interleaved as in :mod:`.coupled`, x = [P, u_0, p_0, S_0, ..., S_{N-1}]; the
Jacobian is banded with 5 sub- and 5 super-diagonals and is built by forward differences of
the residual with 11 column colours, all evaluated in one vectorised (batched) call.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import get_lapack_funcs, solve_banded

from ..constitutive import relperm_oil, relperm_water
from ..grid import RadialGrid
from ..parameters import Numerics, Parameters
from .hyperelastic import piola_total
from .porosity import compaction_point, lagrangian_porosity, permeability_factor
from .transport import RelativePermeability

KL = KU = 5
BAND = KL + KU + 1  # number of column colours
FD_REL = 1.0e-7  # relative forward-difference step


@dataclass
class FiniteStrainResult:
    P_inj: float
    u: np.ndarray
    p: np.ndarray
    S: np.ndarray
    J: np.ndarray
    face_flux: np.ndarray  # total flux / (2 pi h) through faces 0..N [m^2/s]
    water_flux: np.ndarray
    iterations: int
    residual: float
    converged: bool
    hoop: float | None = None  # the port's hoop effective stress [Pa], if the solver gives it
    porosity_margin: float | None = None  # min_i min(n_i, 1 - n_i) [-], if the solver gives it


def skeleton_compaction(skeleton: str, params: Parameters) -> float | None:
    """The J_c [-] of the Ehlers-Eipper law (:mod:`.hyperelastic`), None for neo-Hookean.

    J_c is the drained compaction point of the porosity law, 1 - phi0/b
    (:func:`.porosity.compaction_point` at p = 0).
    """
    if skeleton == "neo-hookean":
        return None
    return float(compaction_point(params.phi, params.b))


class FiniteStrainNewton:
    """Newton's method on one backward-Euler step (or the steady state) of the model."""

    def __init__(self, grid: RadialGrid, params: Parameters, numerics: Numerics,
                 relperm: RelativePermeability, lam_inj: float | None,
                 permeability: str = "constant", cavity: bool = True) -> None:
        self.grid, self.prm, self.num, self.kr = grid, params, numerics, relperm
        self.cavity = 1.0 if cavity else 0.0  # the water filling the enlarged port (tests: 0)
        self.law = permeability
        self.J_c = skeleton_compaction(numerics.skeleton, params)
        permeability_factor(np.array([params.phi]), params.phi, permeability)  # validates
        N = self.N = grid.cells
        self.n = 3 * N + 1
        X = self.X = np.asarray(grid.r_node)
        self.Xc = np.asarray(grid.r)
        self.dX = np.asarray(grid.dr)
        self.V0 = np.asarray(grid.volume)
        self.sX = X[1:] + X[:-1]
        self.log_left = np.log(X[1:-1] / self.Xc[:-1])  # ln(X_j / X_c,j-1), j = 1..N-1
        self.log_right = np.log(self.Xc / X[:-1])  # ln(X_c,i / X_i), i = 0..N-1
        self.H = params.lam + 2.0 * params.G
        self.s_u = float(np.mean(grid.dr)) / self.H
        self.c_hat = params.c_sys * params.V_sys / (2.0 * np.pi * params.h)
        self.Q_hat = params.Q / (2.0 * np.pi * params.h)
        self.lam_inj = lam_inj
        self.lam_t_outside = float(relperm.mobility_total(0.0))
        self.iu = 1 + 3 * np.arange(N)
        self.ip = 2 + 3 * np.arange(N)
        self.iS = 3 + 3 * np.arange(N)
        self._gbsv = get_lapack_funcs("gbsv", (self.V0,))
        cols = np.arange(self.n)
        self._perturb = np.zeros((BAND, self.n))
        self._perturb[cols % BAND, cols] = 1.0
        # band positions of the Jacobian: row i, column j = i - d, colour j mod BAND
        rows, cols_ = [], []
        for d in range(-KU, KL + 1):
            i = cols[(cols - d >= 0) & (cols - d < self.n)]
            rows.append(i)
            cols_.append(i - d)
        self._bi = np.concatenate(rows)
        self._bj = np.concatenate(cols_)
        self._bc = self._bj % BAND
        self._brow = KL + KU + self._bi - self._bj
        p = params
        self._cw, self._co = p.k0 / p.eta_w, p.k0 / p.eta_o

    # ---- packing ---------------------------------------------------------------------------
    def pack(self, P, u, p, S) -> np.ndarray:
        x = np.empty(self.n)
        x[0] = P
        x[self.iu] = u[:self.N] / self.s_u
        x[self.ip] = p
        x[self.iS] = S
        return x

    def unpack(self, x):
        """(P, u [nodes], p, S) from (a batch of) scaled unknown vectors."""
        x = np.atleast_2d(x)
        u = np.zeros((x.shape[0], self.N + 1))
        u[:, :self.N] = x[:, self.iu] * self.s_u
        return x[:, 0], u, x[:, self.ip], x[:, self.iS]

    # ---- kinematics --------------------------------------------------------------------------
    def stretches(self, u):
        """(r, lambda_r, lambda_t, J) for nodal displacements u (last axis over nodes)."""
        r = self.X + u
        lr = (r[..., 1:] - r[..., :-1]) / self.dX
        lt = (r[..., 1:] + r[..., :-1]) / self.sX
        return r, lr, lt, lr * lt

    def admissible(self, u, p) -> bool:
        """True if every cell has lambda_r, lambda_t > 0, J > J_c (the Ehlers-Eipper law's
        compaction point) and a current porosity in (0, 1)."""
        _, lr, lt, J = self.stretches(u)
        if not (np.all(lr > 0.0) and np.all(lt > 0.0)):
            return False
        if self.J_c is not None and not np.all(J > self.J_c):
            return False
        phiL = lagrangian_porosity(J, p, self.prm.phi, self.prm.b, self.prm.M)
        return bool(np.all(phiL > 0.0) and np.all(phiL < J))

    # ---- residual --------------------------------------------------------------------------
    def residual(self, x, *, dt, P_old, r0_old, phiL_old, S_old, up, inj_in, out_in,
                 steady=False):
        """Scaled-free residual rows (inj, mech [Pa], total fluid, water) of a batch x."""
        prm, N = self.prm, self.N
        P, u, p, S = self.unpack(x)
        r, lr, lt, J = self.stretches(u)
        phiL = lagrangian_porosity(J, p, prm.phi, prm.b, prm.M)
        kf, _ = permeability_factor(phiL / J, prm.phi, self.law)
        # faces: current geometry and permeability
        rc = 0.5 * (r[:, 1:] + r[:, :-1])
        dist = np.empty((x.shape[0], N + 1))
        dist[:, 0] = rc[:, 0] - r[:, 0]
        dist[:, 1:N] = rc[:, 1:] - rc[:, :-1]
        dist[:, N] = r[:, N] - rc[:, -1]
        kface = np.empty_like(dist)
        kface[:, 0] = kf[:, 0]
        kface[:, 1:N] = 2.0 * kf[:, 1:] * kf[:, :-1] / (kf[:, 1:] + kf[:, :-1])
        kface[:, N] = kf[:, -1]
        g = r / dist * kface
        dp = np.empty_like(dist)
        dp[:, 0] = P - p[:, 0]
        dp[:, 1:N] = p[:, :-1] - p[:, 1:]
        dp[:, N] = p[:, -1]
        Su = S[:, up]
        prm_ = self.prm
        lw = self._cw * relperm_water(Su, prm_.S_wc, prm_.a_w)
        lo = self._co * relperm_oil(Su, prm_.S_ro, prm_.a_o)
        lt_m = lw + lo
        if self.lam_inj is not None:
            lt_m[:, 0] = self.lam_inj
            if inj_in:
                lw[:, 0] = self.lam_inj
            else:
                lw[:, 0] = self.lam_inj * self.kr.fractional_flow(S[:, 0])
        elif inj_in:
            lw[:, 0] = lt_m[:, 0]
        if not out_in:
            lt_m[:, N], lw[:, N] = self.lam_t_outside, 0.0
        F = g * lt_m * dp
        Fw = g * lw * dp
        store = 0.0 if steady else 1.0
        R_inj = (dt * F[:, 0] - dt * self.Q_hat
                 + store * (self.c_hat * (P - P_old)
                             + self.cavity * 0.5 * (r[:, 0] ** 2 - r0_old**2)))
        R_p = store * self.V0 * (phiL - phiL_old) + dt * (F[:, 1:] - F[:, :-1])
        R_w = store * self.V0 * (phiL * S - phiL_old * S_old) + dt * (Fw[:, 1:] - Fw[:, :-1])
        # force balance
        G = prm.G
        PrR, PtT = piola_total(lr, lt, p, prm.lam, G, prm.b, self.J_c)
        A = PrR + 2.0 * G * (lt - 1.0)
        Nn = PrR - PtT - 2.0 * G * (lr - lt)
        R_m = np.empty((x.shape[0], N))
        R_m[:, 0] = (A[:, 0] - 2.0 * G * u[:, 0] / self.X[0] + Nn[:, 0] * self.log_right[0]
                     + r[:, 0] / self.X[0] * P)
        R_m[:, 1:] = (A[:, 1:] - A[:, :-1] + Nn[:, :-1] * self.log_left
                      + Nn[:, 1:] * self.log_right[1:])
        return R_inj, R_m, R_p, R_w, F, Fw, J, g[:, 0] * lt_m[:, 0]

    def _flat(self, R_inj, R_m, R_p, R_w, inj_scale, wscale):
        out = np.empty((R_m.shape[0], self.n))
        out[:, 0] = R_inj / inj_scale
        out[:, self.iu] = R_m / self.H
        out[:, self.ip] = R_p / wscale
        out[:, self.iS] = R_w / wscale
        return out

    # ---- the solve -------------------------------------------------------------------------
    def solve(self, *, dt, P_old, u_old, p_old, S_old, guess=None, steady=False,
              fixed_S=False) -> FiniteStrainResult:
        """One backward-Euler step (``steady``: the steady state, storage dropped, dt = 1).

        ``fixed_S`` keeps the saturation at ``S_old`` (single-phase or frozen-S problems).
        """
        prm, num, N = self.prm, self.num, self.N
        _, _, _, J_old = self.stretches(u_old)
        phiL_old = lagrangian_porosity(J_old, p_old, prm.phi, prm.b, prm.M)
        r0_old = self.X[0] + u_old[0]
        x = self.pack(*(guess if guess is not None else (P_old, u_old, p_old, S_old)))
        if not self.admissible(self.unpack(x)[1][0], x[self.ip]):
            x = self.pack(P_old, u_old, p_old, S_old)
        wscale = self.V0 * np.maximum(phiL_old, 1e-3)
        S_infl = self.kr.S_inflection
        res = res_prev = np.inf
        cells = np.arange(N)
        for it in range(num.max_newton_iterations + 1):
            P, u, p, S = (a[0] for a in self.unpack(x))
            dpf = np.concatenate([[P - p[0]], p[:-1] - p[1:], [p[-1]]])
            up = np.concatenate([[0], np.where(dpf[1:N] >= 0.0, cells[:-1], cells[1:]), [N - 1]])
            kw = dict(dt=dt, P_old=P_old, r0_old=r0_old, phiL_old=phiL_old, S_old=S_old, up=up,
                      inj_in=bool(dpf[0] >= 0.0), out_in=bool(dpf[N] >= 0.0), steady=steady)
            R_inj, R_m, R_p, R_w, F, Fw, J, cond0 = self.residual(x[None, :], **kw)
            inj_scale = dt * float(cond0[0]) + (0.0 if steady else self.c_hat)
            R0 = self._flat(R_inj, R_m, R_p, R_w, inj_scale, wscale)[0]
            Rw = np.zeros(N) if fixed_S else R_w[0]
            res = max(float(np.max(np.abs(R_p[0]) / wscale)), float(np.max(np.abs(Rw) / wscale)),
                      float(np.max(np.abs(R_m[0]))) / self.H,
                      abs(float(R_inj[0])) / wscale[0])
            p_abs = np.concatenate([[abs(P) + abs(p[0])], np.abs(p[:-1]) + np.abs(p[1:]),
                                    [abs(p[-1])]])
            with np.errstate(invalid="ignore", divide="ignore"):
                fl_abs = np.where(dpf == 0.0, 0.0, np.abs(F[0] / np.where(dpf == 0.0, 1.0, dpf)))
            fl_abs = fl_abs * p_abs
            floor = 16 * np.finfo(float).eps * float(
                np.max(dt * (fl_abs[1:] + fl_abs[:-1]) / wscale))
            if it > 0 and (res <= max(num.newton_tol, floor)
                           or (res <= max(100.0 * num.newton_tol, 10 * floor)
                               and res > 0.5 * res_prev)):
                return FiniteStrainResult(P, u, p, S, J[0], F[0], Fw[0], it, res, True)
            res_prev = res
            if it == num.max_newton_iterations or not np.isfinite(res):
                break
            ab = self._jacobian(x, R0, kw, inj_scale, wscale, fixed_S)
            rhs = -R0
            if fixed_S:
                rhs[self.iS] = 0.0
            _, _, sol, info = self._gbsv(KL, KU, ab, rhs[:, None], overwrite_ab=1,
                                         overwrite_b=1)
            if info != 0:
                break
            dx = sol[:, 0]
            dS = np.clip(dx[self.iS], -0.2, 0.2)
            S_new = S + dS
            cross = (S - S_infl) * (S_new - S_infl) < 0.0
            S_new[cross] = S_infl
            dx[self.iS] = np.clip(S_new, 0.0, 1.0) - S
            for _ in range(30):  # backtrack into the admissible set (J > 0, 0 < n < 1)
                x_new = x + dx
                if self.admissible(self.unpack(x_new)[1][0], x_new[self.ip]):
                    break
                dx *= 0.5
            else:
                break
            x = x_new
        P, u, p, S = (a[0] for a in self.unpack(x))
        return FiniteStrainResult(P, u, p, S, self.stretches(u)[3], np.zeros(N + 1),
                                  np.zeros(N + 1), it, res, False)

    def _jacobian(self, x, R0, kw, inj_scale, wscale, fixed_S):
        """Banded Jacobian of the scaled residual by coloured forward differences."""
        h = FD_REL * (np.abs(x) + self._typical(x))
        X = x[None, :] + self._perturb * h[None, :]
        Rb = self._flat(*self.residual(X, **kw)[:4], inj_scale, wscale)
        D = Rb - R0[None, :]
        ab = np.zeros((2 * KL + KU + 1, self.n))
        ab[self._brow, self._bj] = D[self._bc, self._bi] / h[self._bj]
        if fixed_S:  # S rows become S = S_old: identity, no coupling
            for d in range(-KU, KL + 1):
                j = self.iS - d
                ok = (j >= 0) & (j < self.n)
                ab[KL + KU + d, j[ok]] = 0.0
            ab[KL + KU, self.iS] = 1.0
            for d in range(-KL, KU + 1):  # and no other row depends on S
                i = self.iS + d
                ok = (i >= 0) & (i < self.n)
                ab[KL + KU + d, self.iS[ok]] = np.where(d == 0, 1.0, 0.0)
        return ab

    def static_displacement(self, p, P_traction: float, *, u_guess=None, tol: float = 1e-12,
                            max_iterations: int = 60) -> np.ndarray:
        """Nodal displacement [m] of the force balance alone, for given cell pressures p [Pa].

        The port's total radial stress balances ``P_traction`` [Pa]; with p = 0 this is the
        drained pressurised annulus (:func:`photoporo.exact.finite_strain.drained_annulus`).
        Newton's method on the tridiagonal mechanics rows (3-colour forward differences), with
        load continuation if a full step leaves the admissible set.
        """
        N = self.N
        p = np.asarray(p, dtype=float)
        u = np.zeros(N + 1) if u_guess is None else np.array(u_guess, dtype=float)
        dummy = dict(dt=1.0, P_old=P_traction, r0_old=self.X[0], phiL_old=np.ones(N),
                     S_old=np.ones(N), up=np.concatenate([[0], np.arange(N - 1), [N - 1]]),
                     inj_in=True, out_in=True)
        cols = np.arange(N)
        E = np.zeros((3, N))
        E[cols % 3, cols] = 1.0

        def mech(U):  # U: batch of scaled displacements (m, N)
            x = np.empty((U.shape[0], self.n))
            x[:, 0] = P_traction
            x[:, self.iu] = U
            x[:, self.ip] = p
            x[:, self.iS] = 1.0
            return self.residual(x, **dummy)[1] / self.H

        y = u[:N] / self.s_u
        for _ in range(max_iterations):
            R0 = mech(y[None, :])[0]
            if np.max(np.abs(R0)) <= tol:
                break
            h = FD_REL * (np.abs(y) + max(float(np.max(np.abs(y))), 1.0))
            D = (mech(y[None, :] + E * h[None, :]) - R0[None, :])
            ab = np.zeros((3, N))  # solve_banded layout (1, 1)
            ab[1] = D[cols % 3, cols] / h
            ab[0, 1:] = D[cols[1:] % 3, cols[:-1]] / h[1:]  # a[j-1, j]
            ab[2, :-1] = D[cols[:-1] % 3, cols[1:]] / h[:-1]  # a[j+1, j]
            dy = solve_banded((1, 1), ab, -R0)
            for _ in range(40):
                u_try = np.zeros(N + 1)
                u_try[:N] = (y + dy) * self.s_u
                if self.admissible(u_try, p):
                    break
                dy *= 0.5
            y = y + dy
        else:
            msg = f"static finite-strain solve did not converge (residual {np.max(np.abs(R0)):.3g})"
            raise ArithmeticError(msg)
        out = np.zeros(N + 1)
        out[:N] = y * self.s_u
        return out

    def _typical(self, x):
        """The size below which a forward-difference step stops shrinking, per unknown."""
        t = np.empty(self.n)
        P_scale = max(abs(x[0]), float(np.max(np.abs(x[self.ip]))), 1.0)
        t[0] = P_scale
        t[self.ip] = P_scale
        # scaled u = H u / mean(dr): at least H, a strain perturbation of FD_REL
        t[self.iu] = max(float(np.max(np.abs(x[self.iu]))), P_scale, self.H)
        t[self.iS] = 1.0
        return t
