"""The plane model's fully implicit step: p, u, P_inj and S_w by one Newton solve.

``PlaneStepper(coupling="implicit")`` (the radial model's ``coupling = "implicit"`` in two
dimensions). The split (:mod:`.stepper`) freezes S_w in sub-problem 1 and the total fluxes in
the transport; after breakthrough its error, in the wall ring's cells whose S_w has just
passed S_wc, holds the steps at ~2 ms and does not contract when the split is iterated
(docs/performance.md, "Third pass"). Here the same discrete equations are solved together:
unknowns x = [P_inj, u / s_u, p, S_w], residuals

- the injection system and the mechanics (linear: :meth:`.flow.FlowMechanics.assemble`'s rows);
- the total volume balance of each cell, A_c (b eps_kk + p / M) |^n + dt sum_f F_f with
  F_f = T_f k_f lambda_t(S_up) (p_a - p_b), the upwind cell chosen by the sign of p_a - p_b of
  the current iterate;
- the water balance of each cell, :mod:`.transport`'s residual with the water fluxes
  T_f k_f lambda_w(S_up) (p_a - p_b) + D_f (S_a - S_b) of the current iterate.

The Jacobian is exact. The dispersion coefficients D_f = alpha |q| a_f / d_f are taken from
the fluxes at the start of the step (the split takes them from its sub-problem 1 of the same
step: both are first order in dt). Taken from the current iterate without their derivative
they made Newton converge only linearly, at a rate of ~0.1 per iteration below 1e-6 (14
iterations for an 8 ms step at t = 0.2 s of the README case at 32 x 64, against 8 with
alpha = 0); their exact derivative would widen the Jacobian's stencil to the neighbours'
neighbours. The saturation part of each Newton update has the transport's safeguards (changes
capped at ``max_change``, never crossing the inflection of f_w, S in [0, 1]). Converged when the
water and total balances' residuals, as saturations |R_c| / (A_c phi*_c), and the norm-wise
backward error of the linear rows (injection system, mechanics) are below ``newton_tol``.
The linear systems are solved by :class:`.linear_solver.ReusedLU` (an older factorisation
preconditions GMRES), with their rows equilibrated, to a relative residual of the current
Newton residual (at most ``FORCING_MAX``): an inexact Newton that stays quadratic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .flow import FlowSolution, harmonic
from .linear_solver import RTOL, ReusedLU

# a balance is converged when |R_c| <= max(tol A_c phi*_c, ROUNDOFF terms_c), terms_c the sum of
# the absolute sizes of its terms (fluxes as T lambda (|p_a| + |p_b|), the round-off of p_a - p_b):
# where fluxes are large (a broken, permeable band) the residual stagnates at 1-3e-16 of them,
# above 1e-12 of the cell's pore volume (measured at t = 0.33 s of the README case, 32 x 64)
ROUNDOFF = 16.0 * np.finfo(float).eps
FORCING_MAX = 1e-2  # loosest relative residual of a Newton step's linear solve [-]


@dataclass
class ImplicitResult:
    sol: FlowSolution
    S: np.ndarray  # (N, M)
    Fw_in: np.ndarray  # water flux per unit height through the port faces (M,) [m^2/s]
    Fw_out: np.ndarray  # through the wall faces (M,) [m^2/s]
    sign_r: np.ndarray  # flow directions of the solution's faces
    sign_t: np.ndarray
    iterations: int
    residual: float
    converged: bool


class ImplicitCoupling:
    """Newton on all the plane model's unknowns of a step (``stepper`` a :class:`PlaneStepper`).

    Args:
        tol: residual of the water and total balances, as a saturation [-].
        max_iterations: Newton iterations before the step fails.
        max_change: largest saturation change of a Newton update [-].
        guess: Newton's first iterate: ``"extrapolate"``, ``"state"`` or ``"split"``
            (:meth:`_guess`).
    """

    def __init__(self, stepper, *, tol: float, max_iterations: int,
                 max_change: float = 0.2, guess: str = "extrapolate") -> None:
        self.stp, self.guess = stepper, guess
        self.tol, self.max_iterations, self.max_change = tol, max_iterations, max_change
        fm, g = stepper.fm, stepper.grid
        self.nc, self.nu, self.nf = g.size, fm.ops.nu, fm.n
        self.n = fm.n + g.size
        # no row exchanges: with SuperLU's default threshold (0.1, as sub-problem 1's) the
        # Jacobian's factors fill 3 times more (5.9e6 against 1.9e6 entries at 32 x 64, 0.74
        # against 0.14 s) for the same residual of the solve (2e-11 relative)
        self.solver = ReusedLU(pivot_threshold=0.0)
        tp = stepper.transport
        self.fa, self.fb, self.port, self.wall = tp.fa, tp.fb, tp.port, tp.wall
        Dv = fm.Dvol.tocoo()
        self._dv = (Dv.row, Dv.col, Dv.data)
        self._abs_dv = abs(fm.Dvol).tocsr()
        self._kc_key = None

    def _faces(self, kc: np.ndarray):
        """Geometric transmissibility times face k / k0 of the internal faces (transport's
        order), the wall faces and the port faces (with the injected water's mobility)."""
        if self._kc_key is not kc:
            tr = self.stp.trans
            kr = harmonic(kc[:-1], kc[1:])
            kt = harmonic(kc, np.roll(kc, -1, axis=1))
            self._T = (np.concatenate([(tr.radial[1:-1] * kr).ravel(), (tr.angular * kt).ravel()]),
                       tr.radial[-1] * kc[-1], tr.radial[0] * kc[0] * self.stp.lam_inj)
            self._kc_key = kc
        return self._T

    def _dispersion(self, st, kc: np.ndarray) -> np.ndarray:
        """D_f of the internal faces (transport's order) from the fluxes of the state at the
        start of the step [m^2/s]."""
        stp = self.stp
        if stp.params.dispersion_length == 0.0:
            return np.zeros(self.fa.size)
        lt = stp.kr.mobility_total(st.S)
        mr, mt = stp.fm.face_mobilities(lt, kc, stp.lam_inj, st.sign_r, st.sign_t)
        F_r, F_t = stp.fm.fluxes(st.P, st.p, stp.trans.radial * mr, stp.trans.angular * mt)
        Dr, Dt = stp.transport.dispersion(F_r, F_t, stp.trans, stp.params.dispersion_length)
        return np.concatenate([Dr.ravel(), Dt.ravel()])

    def _guess(self, st, dt: float, phi_star: np.ndarray):
        """Newton's first iterate, as (x, S flat, radial and angular signs): the state at the
        start of the step extrapolated linearly in time from the one before
        (``guess = "extrapolate"``; the state itself on the first step), the state
        (``"state"``), or one pass of the split (``"split"``)."""
        stp, fm = self.stp, self.stp.fm
        if self.guess in ("state", "extrapolate"):
            x = np.concatenate([[st.P], st.u / fm.s_u, st.p.ravel()])
            S = st.S.ravel().copy()
            if self.guess == "extrapolate" and st.prev is not None and st.t > st.prev[0]:
                t0, P0, u0, p0, S0 = st.prev
                w = dt / (st.t - t0)
                x += w * (x - np.concatenate([[P0], u0 / fm.s_u, p0.ravel()]))
                S = np.clip(S + w * (S - S0.ravel()), 0.0, 1.0)
            return x, S, st.sign_r.copy(), st.sign_t.copy()
        sol, sign_r, sign_t = stp._pressure(st, dt, st.S, st.sign_r, st.sign_t)
        _, tr = stp.transport_pass(st, dt, sol, phi_star)
        S = tr.S.ravel().copy() if tr.converged else st.S.ravel().copy()
        x = np.concatenate([[sol.P_inj], sol.u / fm.s_u, sol.p])
        return x, S, sign_r.copy(), sign_t.copy()

    def solve(self, st, dt: float, phi_star: np.ndarray, kc: np.ndarray,
              start: ImplicitResult | None = None) -> ImplicitResult:
        """One backward-Euler step from the state ``st`` over ``dt`` [s] (cell arrays (N, M):
        phi* the water storage coefficient [-], kc = k / k0 [-]); Newton starts from the
        solution ``start`` of the same step (another damage), else from :meth:`_guess`."""
        stp = self.stp
        fm, prm, g, kr = stp.fm, stp.params, stp.grid, stp.kr
        N, M = g.N, g.M
        nc, nu, nf = self.nc, self.nu, self.nf
        iS = nf
        fa, fb, port, wall = self.fa, self.fb, self.port, self.wall
        T_int, T_wall, T_port = self._faces(kc)
        A = fm.A
        Vphi = A * phi_star.ravel()
        scale_S = A * np.maximum(phi_star.ravel(), 1e-300)
        S_old, p_old, eps_old = st.S.ravel(), st.p.ravel(), st.eps.ravel()
        if start is None:
            x, S, sgn_r, sgn_t = self._guess(st, dt, phi_star)
        else:
            sol0 = start.sol
            x = np.concatenate([[sol0.P_inj], sol0.u / fm.s_u, sol0.p])
            S, sgn_r, sgn_t = start.S.ravel().copy(), start.sign_r.copy(), start.sign_t.copy()
        S_infl = kr.S_inflection
        dv_r, dv_c, dv_v = self._dv
        Dc = self._dispersion(st, kc)
        rows_w = iS + np.arange(nc)
        it, res, ok = 0, np.inf, False
        self.history = []  # the residual of each iterate (read by benchmarks/diagnostics)
        while True:
            p = x[1 + nu:]
            p2 = p.reshape(N, M)
            # upwind directions of the current iterate (the last ones where p_a = p_b)
            dpr = p2[:-1] - p2[1:]
            dpt = p2 - np.roll(p2, -1, axis=1)
            sgn_r[1:N] = np.where(dpr != 0.0, np.sign(dpr), sgn_r[1:N])
            sgn_t = np.where(dpt != 0.0, np.sign(dpt), sgn_t)
            lw, lo, dlw, dlo = kr.mobilities_and_derivatives(S)
            lt, dlt = lw + lo, dlw + dlo
            mr, mt = fm.face_mobilities(lt.reshape(N, M), kc, stp.lam_inj, sgn_r, sgn_t)
            Amat, rhs, Tr, Tt = fm.assemble(dt=dt, mob_r=mr, mob_t=mt, p_old=p_old,
                                            eps_old=eps_old, P_old=st.P)
            F_r, F_t = fm.fluxes(float(x[0]), p2, Tr, Tt)
            R_flow = Amat @ x - rhs
            # water fluxes of the same faces
            up = np.where(np.concatenate([sgn_r[1:N].ravel(), sgn_t.ravel()]) >= 0.0, fa, fb)
            G_int = T_int * np.concatenate([dpr.ravel(), dpt.ravel()])  # F = G lambda_t(S_up)
            Fw_int = G_int * lw[up] + Dc * (S[fa] - S[fb])
            F0, FN = F_r[0], F_r[-1]
            f_port = lw[port] / lt[port]
            Fw0 = np.where(F0 >= 0.0, F0, F0 * f_port)
            out = FN >= 0.0
            G_N = T_wall * p2[-1]
            FwN = np.where(out, G_N * lw[wall], 0.0)
            u = x[1:1 + nu] * fm.s_u
            Adz = prm.b * (fm.Dvol @ u - A * eps_old) + A * (p - p_old) / prm.M
            div = np.bincount(fa, Fw_int, nc) - np.bincount(fb, Fw_int, nc)
            div[port] -= Fw0
            div[wall] += FwN
            R_w = Vphi * (S - S_old) + S * Adz + dt * div
            R_t = R_flow[1 + nu:]
            # each balance as a saturation, |R_c| / (A_c phi*_c), or against its round-off
            terms = abs(Amat) @ np.abs(x) + np.abs(rhs)
            aF = T_int * lw[up] * (np.abs(p[fa]) + np.abs(p[fb])) + Dc * (S[fa] + S[fb])
            dz_terms = (prm.b * (self._abs_dv @ np.abs(u) + A * np.abs(eps_old))
                        + A * (np.abs(p) + np.abs(p_old)) / prm.M)
            terms_w = (Vphi * (S + S_old) + S * dz_terms
                       + dt * (np.bincount(fa, aF, nc) + np.bincount(fb, aF, nc)))
            terms_w[port] += dt * T_port * (abs(float(x[0])) + np.abs(p2[0]))
            terms_w[wall] += dt * T_wall * lw[wall] * np.abs(p2[-1])
            rw = float(np.max(np.abs(R_w) / np.maximum(scale_S, ROUNDOFF / self.tol * terms_w)))
            rt = float(np.max(np.abs(R_t) / np.maximum(
                scale_S, ROUNDOFF / self.tol * terms[1 + nu:])))
            # the linear rows (injection system, mechanics): their norm-wise backward error
            lin = R_flow[:1 + nu]
            rl = float(np.max(np.abs(lin)) / max(np.max(terms[:1 + nu]), 1e-300))
            res = max(rw, rt, rl)
            self.history.append(res)
            if it >= 1 and res <= self.tol:
                ok = True
                break
            if it >= self.max_iterations:
                break
            it += 1
            # Jacobian: the flow rows' matrix (S frozen) and the S columns and water rows
            dF = dt * G_int * dlt[up]
            dFN = dt * G_N * dlt[wall]
            B_rows = np.concatenate([1 + nu + fa, 1 + nu + fb, 1 + nu + wall])
            B_cols = np.concatenate([iS + up, iS + up, iS + wall])
            B_vals = np.concatenate([dF, -dF, dFN])
            tw = dt * T_int * lw[up]
            P_port = np.where(F0 >= 0.0, 1.0, f_port) * dt * T_port
            pa, pb = 1 + nu + fa, 1 + nu + fb
            C_rows = np.concatenate([iS + fa, iS + fa, iS + fb, iS + fb, rows_w,
                                     iS + port, iS + port, iS + wall, iS + dv_r])
            C_cols = np.concatenate([pa, pb, pa, pb, 1 + nu + np.arange(nc),
                                     np.zeros(M, dtype=int), 1 + nu + port, 1 + nu + wall,
                                     1 + dv_c])
            C_vals = np.concatenate([tw, -tw, -tw, tw, S * A / prm.M, -P_port, P_port,
                                     np.where(out, dt * T_wall * lw[wall], 0.0),
                                     S[dv_r] * prm.b * fm.s_u * dv_v])
            dW = dt * G_int * dlw[up]
            e = dt * Dc
            diag = Vphi + Adz
            diag[port] -= np.where(F0 >= 0.0, 0.0,
                                   dt * F0 * (dlw[port] * lo[port] - lw[port] * dlo[port])
                                   / lt[port] ** 2)
            diag[wall] += np.where(out, dt * G_N * dlw[wall], 0.0)
            D_rows = np.concatenate([rows_w, iS + fa, iS + fb, iS + fa, iS + fa, iS + fb,
                                     iS + fb])
            D_cols = np.concatenate([rows_w, iS + up, iS + up, iS + fa, iS + fb, iS + fa,
                                     iS + fb])
            D_vals = np.concatenate([diag, dW, -dW, e, -e, -e, e])
            Af = Amat.tocoo()
            J = sp.csr_matrix((np.concatenate([Af.data, B_vals, C_vals, D_vals]),
                               (np.concatenate([Af.row, B_rows, C_rows, D_rows]),
                                np.concatenate([Af.col, B_cols, C_cols, D_cols]))),
                              shape=(self.n, self.n))
            rowmax = abs(J).max(axis=1).toarray().ravel()
            scale = 1.0 / np.where(rowmax > 0.0, rowmax, 1.0)
            J = sp.diags(scale) @ J
            # inexact Newton: the linear solve to the residual's size (quadratic convergence)
            dx = self.solver.solve(J.tocsc(), -scale * np.concatenate([R_flow, R_w]),
                                   rtol=min(max(res, RTOL), FORCING_MAX))
            if not np.all(np.isfinite(dx)):
                break
            x = x + dx[:nf]
            dS = np.clip(dx[nf:], -self.max_change, self.max_change)
            S_new = S + dS
            cross = (S - S_infl) * (S_new - S_infl) < 0.0
            S_new[cross] = S_infl
            S = np.clip(S_new, 0.0, 1.0)
        sol = FlowSolution(P_inj=float(x[0]), u=x[1:1 + nu] * fm.s_u, p=x[1 + nu:].copy(),
                           F_r=F_r, F_t=F_t)
        return ImplicitResult(sol=sol, S=S.reshape(N, M), Fw_in=Fw0, Fw_out=FwN,
                              sign_r=sgn_r, sign_t=sgn_t, iterations=it, residual=res,
                              converged=ok)
