"""The Python side of the compiled finite-strain Newton (:mod:`.finite_strain_kernel`).

:class:`CompiledFiniteStrainNewton` is :class:`.finite_strain.FiniteStrainNewton` (the numpy
reference: same geometry, packing, static solve) with :meth:`solve` running the compiled
Newton iteration, residual, analytic Jacobian and banded LU in one call.
"""

from __future__ import annotations

import numpy as np

from . import finite_strain_kernel as fk
from . import kernel_numba as kn
from .finite_strain import FiniteStrainNewton, FiniteStrainResult


class CompiledFiniteStrainNewton(FiniteStrainNewton):
    """FiniteStrainNewton whose step solve is compiled (same arguments, same result)."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._c = self.constants()
        self._geometry = tuple(np.ascontiguousarray(a, dtype=float) for a in (
            self.X, self.dX, self.sX, self.V0, self.log_left, self.log_right))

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
        h = fk.port_hoop(lt, float(P_inj), 1.0 + (u1 - u0) / self.dX[0], self._c)
        if not np.isfinite(h):
            msg = "the port's radial stretch did not converge"
            raise ArithmeticError(msg)
        return float(h)

    def solve(self, *, dt, P_old, u_old, p_old, S_old, guess=None, steady=False,
              fixed_S=False) -> FiniteStrainResult:
        """One backward-Euler step (``steady``: storage dropped, dt = 1), compiled."""
        N = self.N
        c = self._c
        c[fk.F_CAV] = self.cavity  # may be switched off after construction (tests)
        X, dX, sX, V0, ll, lr_ = self._geometry
        u, p, S = np.empty(N + 1), np.empty(N), np.empty(N)
        F, Fw, J = np.empty(N + 1), np.empty(N + 1), np.empty(N)
        f = np.ascontiguousarray
        u_old, p_old, S_old = f(u_old, dtype=float), f(p_old, dtype=float), f(S_old, dtype=float)
        if guess is None:
            gP, gu, gp, gS = P_old, u_old, p_old, S_old
        else:
            gP, gu, gp, gS = guess[0], f(guess[1], dtype=float), f(guess[2], dtype=float), f(
                guess[3], dtype=float)
        P, it, res, ok = fk.solve_step(float(P_old), u_old, p_old, S_old, float(gP), gu, gp, gS,
                                       guess is not None, float(dt), bool(steady), bool(fixed_S),
                                       c, X, dX, sX, V0, ll, lr_, u, p, S, F, Fw, J)
        return FiniteStrainResult(P, u, p, S, J, F, Fw, int(it), float(res), bool(ok))
