"""The Python side of the compiled finite-strain Newton (:mod:`.finite_strain_kernel`).

:class:`CompiledFiniteStrainNewton` is :class:`.finite_strain.FiniteStrainNewton` (the numpy
reference: same geometry, packing, static solve) with :meth:`solve` running the compiled
Newton iteration, residual, analytic Jacobian and banded LU in one call, on work arrays
allocated once with the solver. :func:`assemble` evaluates one iteration's residual and
Jacobian (for tests).
"""

from __future__ import annotations

import numpy as np

from . import finite_strain_kernel as fk
from . import kernel_numba as kn
from .band_numba import WIDTH
from .finite_strain import FiniteStrainNewton, FiniteStrainResult


def geometry(X, dX, sX, V0, log_left, log_right) -> np.ndarray:
    """The kernels' ``geo`` array (rows ``finite_strain_kernel.G_*``) of a grid [m, m^2, 1/m]."""
    geo = np.zeros((fk.N_GEO, dX.size + 1))
    for row, a in ((fk.G_X, X), (fk.G_DX, dX), (fk.G_SX, sX), (fk.G_V0, V0),
                   (fk.G_LL, log_left), (fk.G_LR, log_right), (fk.G_IDX, 1.0 / dX),
                   (fk.G_ISX, 1.0 / sX)):
        geo[row, :a.size] = a
    return geo


def assemble(x, P_old, r0_old, phiL_old, S_old, up, inj_in, out_in, dt, store, inj_scale,
             wscale, c, X, dX, sX, V0, log_left, log_right, R, ab, F, Fw, J):
    """The scaled residual R, its Jacobian ab (row-wise band), the face fluxes F, Fw and J per
    cell at x, by the passes of one Newton iteration (``wscale``: the rows' scales [m^2]).

    Returns (g_0 lambda_0 [m^2/(Pa s)], inj_scale) as ``finite_strain_kernel.residual``.
    """
    geo = geometry(X, dX, sX, V0, log_left, log_right)
    wk = np.zeros((fk.N_WORK, S_old.size + 1))
    wk[fk.W_PHIO, :-1], wk[fk.W_IWS, :-1] = phiL_old, 1.0 / wscale
    fk.cells(x, c, geo, wk, J)
    g0l, inj_scale = fk.residual(x, P_old, r0_old, S_old, up, inj_in, out_in, dt, store,
                                 inj_scale, c, geo, wk, R, F, Fw)
    fk.jacobian(x, up, dt, store, inj_scale, c, geo, wk, ab)
    return g0l, inj_scale


class CompiledFiniteStrainNewton(FiniteStrainNewton):
    """FiniteStrainNewton whose step solve is compiled (same arguments, same result)."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._c = self.constants()
        self._geometry = tuple(np.ascontiguousarray(a, dtype=float) for a in (
            self.X, self.dX, self.sX, self.V0, self.log_left, self.log_right))
        N, n = self.N, self.n
        self._geo = geometry(*self._geometry)
        self._work = (np.zeros((fk.N_WORK, N + 1)), np.zeros((n, WIDTH)), np.zeros((3, n)),
                      np.zeros(N + 1 + n, np.int64))

    def constants(self) -> np.ndarray:
        """The constants array of the kernels (the Corey entries in kernel_numba's layout)."""
        prm, num = self.prm, self.num
        c = np.zeros(fk.N_FCONST)
        c[kn.C_SWC], c[kn.C_SRO], c[kn.C_AW], c[kn.C_AO] = prm.S_wc, prm.S_ro, prm.a_w, prm.a_o
        c[kn.C_CW], c[kn.C_CO] = self._cw, self._co
        c[fk.F_B], c[fk.F_M], c[fk.F_PHI] = prm.b, prm.M, prm.phi
        c[fk.F_G], c[fk.F_LAM], c[fk.F_H], c[fk.F_SU] = prm.G, prm.lam, self.H, self.s_u
        c[fk.F_CHAT], c[fk.F_QHAT] = self.c_hat, self.Q_hat
        c[fk.F_LAMINJ] = -1.0 if self.lam_inj is None else self.lam_inj
        c[fk.F_LAMOUT], c[fk.F_CAV] = self.lam_t_outside, self.cavity
        c[fk.F_SINFL], c[fk.F_TOL] = self.kr.S_inflection, num.newton_tol
        c[fk.F_MAXIT] = num.max_newton_iterations
        c[fk.F_PERM] = 0.0 if self.law == "constant" else 1.0
        c[fk.F_KC] = (1.0 - prm.phi) ** 2 / prm.phi**3
        c[fk.F_SKEL] = 0.0 if self.J_c is None else 1.0
        c[fk.F_JC] = 0.0 if self.J_c is None else self.J_c
        return c

    def hoop_at_port(self, u0: float, u1: float, P_inj: float) -> float:
        """Cauchy hoop effective stress at the deformed port [Pa] (compiled scalar Newton)."""
        lt = 1.0 + u0 / self.X[0]
        return checked_hoop(fk.port_hoop(lt, float(P_inj), 1.0 + (u1 - u0) / self.dX[0],
                                         self._c))

    def solve(self, *, dt, P_old, u_old, p_old, S_old, guess=None, steady=False,
              fixed_S=False) -> FiniteStrainResult:
        """One backward-Euler step (``steady``: storage dropped, dt = 1), compiled; the result
        also holds the port's hoop stress and the current porosity's margin (``hoop``,
        ``porosity_margin``)."""
        N = self.N
        c = self._c
        c[fk.F_CAV] = self.cavity  # may be switched off after construction (tests)
        u, p, S = np.empty(N + 1), np.empty(N), np.empty(N)
        F, Fw, J = np.empty(N + 1), np.empty(N + 1), np.empty(N)
        f = np.ascontiguousarray
        u_old, p_old, S_old = f(u_old, dtype=float), f(p_old, dtype=float), f(S_old, dtype=float)
        if guess is None:
            gP, gu, gp, gS = P_old, u_old, p_old, S_old
        else:
            gP, gu, gp, gS = guess[0], f(guess[1], dtype=float), f(guess[2], dtype=float), f(
                guess[3], dtype=float)
        P, it, res, ok, hoop, margin = fk.solve_step(
            float(P_old), u_old, p_old, S_old, float(gP), gu, gp, gS, guess is not None,
            float(dt), bool(steady), bool(fixed_S), c, self._geo, *self._work, u, p, S, F, Fw,
            J)
        return FiniteStrainResult(P, u, p, S, J, F, Fw, int(it), float(res), bool(ok),
                                  hoop=float(hoop), porosity_margin=float(margin))


def checked_hoop(h: float) -> float:
    """``h`` [Pa], or ArithmeticError if the port's scalar Newton failed (NaN)."""
    if not np.isfinite(h):
        msg = "the port's radial stretch did not converge"
        raise ArithmeticError(msg)
    return float(h)
