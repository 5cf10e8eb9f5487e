"""Sub-problem 1 of the plane model: p, u_r, u_theta and P_inj together, S_w and damage frozen.

One backward-Euler step of (paper eqs. 18, 20, 22 in two dimensions)

.. math::
    b\\,\\dot\\epsilon_{kk} + \\frac{\\dot p}{M} - \\nabla\\cdot(k\\lambda_t\\nabla p) = 0,
    \\qquad \\nabla\\cdot(\\sigma' - b p I) = 0,
    \\qquad \\oint_{r_0} q_t\\,h\\,r_0\\,d\\theta = Q - c_{sys}V_{sys}\\dot P_{inj},

with p(R) = 0, u(R) = 0 and the total traction sigma_rr(r0) = -P_inj. Two-point fluxes:
a radial face at node k of sector j has transmissibility r_k dtheta lambda / d_k (the radial
model's distances d_k), an angular face of ring i has dr_i lambda / (r_c,i dtheta); lambda is
the upwind total mobility times the face permeability (harmonic mean of the two cells'
k / k0; the injection face takes the injected water's mobility, as the radial model's default).
Unknowns x = [P_inj, u / s_u, p], rows equilibrated, solved with a reused sparse LU
(:mod:`.linear_solver`; the fixed-stress block preconditioner of :mod:`.block_solver` is a
measured, slower option: :meth:`FlowMechanics.use_solver`).
Everything is per unit height h.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..parameters import Parameters
from .block_solver import FixedStress
from .grid import PolarGrid
from .linear_solver import ReusedLU
from .mechanics import MechanicsOperators


@dataclass
class FlowSolution:
    """The unknowns after sub-problem 1 (SI units)."""

    P_inj: float  # [Pa]
    u: np.ndarray  # [u_r, u_theta] (2 N M,) [m]
    p: np.ndarray  # cell pressures, flat (N M,) [Pa]
    F_r: np.ndarray  # total flux per unit height through radial faces (N+1, M) [m^2/s]
    F_t: np.ndarray  # through angular faces j+1/2 (N, M), positive toward +theta [m^2/s]


class Transmissibility:
    """Face geometry factors of the two-point fluxes (area / distance) [-]."""

    def __init__(self, grid: PolarGrid) -> None:
        g, dth = grid.radial, grid.dtheta
        rn, rc = g.r_node, g.r
        self.dist = np.concatenate([[rc[0] - rn[0]], np.diff(rc), [rn[-1] - rc[-1]]])
        self.radial = (rn * dth / self.dist)[:, None] * np.ones(grid.M)  # (N+1, M)
        self.angular = (g.dr / (rc * dth))[:, None] * np.ones(grid.M)  # (N, M)
        self.area_r = (rn * dth)[:, None]  # radial face areas per unit height [m]
        self.area_t = g.dr[:, None]  # angular face areas per unit height [m]


def harmonic(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """2 a b / (a + b), the face value of a cell property in series [same unit]."""
    return 2.0 * a * b / (a + b)


class FlowMechanics:
    """Assembles and solves sub-problem 1 on a polar grid."""

    def __init__(self, grid: PolarGrid, params: Parameters, ops: MechanicsOperators,
                 solver: str = "lu") -> None:
        self.grid, self.params, self.ops = grid, params, ops
        self.tr = Transmissibility(grid)
        N, M = grid.N, grid.M
        self.n = 1 + ops.nu + N * M
        self.s_u = float(np.mean(grid.radial.dr)) / params.oedometric_modulus
        self.c_hat = params.c_sys * params.V_sys / params.h  # [m^2/Pa]
        self.Q_hat = params.Q / params.h  # [m^2/s]
        self.A = grid.area.ravel()
        self.Dvol = (sp.diags(self.A) @ (ops.Err + ops.Ett)).tocsr()  # area * eps_kk
        self._K = None
        self._beta = np.zeros(N * M)  # fixed-stress b^2 A_c / K_dr [m^2/Pa]
        self.use_solver(solver)

    def use_solver(self, solver: str) -> None:
        """``"lu"``: one LU reused over solves (:class:`.linear_solver.ReusedLU`);
        ``"fixed-stress"``: the block preconditioner of :mod:`.block_solver`."""
        if solver not in ("lu", "fixed-stress"):
            raise ValueError(f"unknown linear solver {solver!r}")
        self.solver = ReusedLU() if solver == "lu" else FixedStress(self.ops.nu)

    def set_moduli(self, lam: np.ndarray, G: np.ndarray | None = None) -> None:
        """(Re)build the static blocks for cell Lame constants [Pa] (flat arrays), or with
        ``G`` None for cell Voigt stiffnesses ``lam`` = C (6, N M) [Pa] (:mod:`.split`).

        The matrix pattern is fixed: the static entries (elastic block, Biot couplings, port
        traction) and the flow entries (injection row, pressure block) are put in one COO
        list once; :meth:`solve` only refills the values, summed into the CSC data by a
        precomputed map (no sparse construction per solve).
        """
        g, prm, ops = self.grid, self.params, self.ops
        nc, nu = g.size, ops.nu
        M = g.M
        E = ops.stiffness_voigt(lam) if G is None else ops.stiffness(lam, G)
        # drained 2-D bulk modulus of each cell [Pa]: (C11 + 2 C12 + C22) / 4, or lambda + G
        K_dr = 0.25 * (lam[0] + 2.0 * lam[1] + lam[3]) if G is None else lam + G
        self._beta = prm.b ** 2 * self.A / K_dr
        if isinstance(self.solver, FixedStress):
            self.solver.invalidate()
        K = (E * self.s_u).tocoo()
        Dp = ops.Dp.tocoo()
        Dv = self.Dvol.tocoo()
        s_rows = [1 + K.row, 1 + ops.port_rows, 1 + Dp.row, 1 + nu + Dv.row]
        s_cols = [1 + K.col, np.zeros(M, dtype=int), 1 + nu + Dp.col, 1 + Dv.col]
        self._static_vals = np.concatenate([K.data, np.full(M, ops.r0), -prm.b * Dp.data,
                                            prm.b * self.s_u * Dv.data])
        c = np.arange(nc).reshape(g.N, M)
        pr = 1 + nu + c
        pc = 1 + nu + c
        d_rows = [np.zeros(1, dtype=int), np.zeros(M, dtype=int), pr.ravel(), pr[1:].ravel(),
                  pr[:-1].ravel(), pr.ravel(), pr.ravel(), pr[0]]
        d_cols = [np.zeros(1, dtype=int), pc[0], pc.ravel(), pc[:-1].ravel(), pc[1:].ravel(),
                  np.roll(pc, -1, 1).ravel(), np.roll(pc, 1, 1).ravel(),
                  np.zeros(M, dtype=int)]
        rows = np.concatenate(s_rows + d_rows)
        cols = np.concatenate(s_cols + d_cols)
        key = cols.astype(np.int64) * self.n + rows
        uniq, inv = np.unique(key, return_inverse=True)
        self._inv = inv
        self._indices = (uniq % self.n).astype(np.int32)
        self._indptr = np.searchsorted(uniq // self.n, np.arange(self.n + 1)).astype(np.int32)
        self._rows_of_data = self._indices
        self._nnz = uniq.size
        self._K = K  # the old LU stays the preconditioner: GMRES decides when to refactorise

    def face_mobilities(self, lam_cell: np.ndarray, k_cell: np.ndarray, lam_inj: float,
                        sign_r: np.ndarray, sign_t: np.ndarray):
        """Upwind total mobility times face permeability [m^2/(Pa s)] on radial, angular faces.

        Args:
            lam_cell: total mobility / k of each cell (N, M) [1/(Pa s)] times k0, i.e.
                k0 (k_rw/eta_w + k_ro/eta_o) [m^2/(Pa s)].
            k_cell: k / k0 of each cell (heterogeneity and damage) (N, M) [-].
            lam_inj: mobility of the injected water k0/eta_w [m^2/(Pa s)].
            sign_r, sign_t: flow directions of the last solve (>= 0: outward / +theta).
        """
        N = lam_cell.shape[0]
        mr = np.empty((N + 1, lam_cell.shape[1]))
        kf = harmonic(k_cell[:-1], k_cell[1:])
        mr[1:N] = kf * np.where(sign_r[1:N] >= 0.0, lam_cell[:-1], lam_cell[1:])
        mr[0] = lam_inj * k_cell[0]
        mr[N] = lam_cell[-1] * k_cell[-1]
        kt = harmonic(k_cell, np.roll(k_cell, -1, axis=1))
        mt = kt * np.where(sign_t >= 0.0, lam_cell, np.roll(lam_cell, -1, axis=1))
        return mr, mt

    def assemble(self, *, dt: float, mob_r: np.ndarray, mob_t: np.ndarray, p_old: np.ndarray,
                 eps_old: np.ndarray, P_old: float):
        """(A, rhs, Tr, Tt): sub-problem 1's matrix (CSC, unknowns [P_inj, u / s_u, p], rows
        not equilibrated) and right-hand side for these face mobilities, and the face
        transmissibilities times mobility Tr (N+1, M), Tt (N, M) [m^2/(Pa s)]."""
        g, prm = self.grid, self.params
        N = g.N
        Tr = self.tr.radial * mob_r  # (N+1, M)
        Tt = self.tr.angular * mob_t  # (N, M)
        diag = self.A / prm.M + dt * (Tr[:-1] + Tr[1:] + Tt + np.roll(Tt, 1, axis=1)).ravel()
        dyn = np.concatenate([
            [dt * Tr[0].sum() + self.c_hat], -dt * Tr[0], diag, -dt * Tr[1:N].ravel(),
            -dt * Tr[1:N].ravel(), -dt * Tt.ravel(), -dt * np.roll(Tt, 1, axis=1).ravel(),
            -dt * Tr[0]])
        data = np.bincount(self._inv, np.concatenate([self._static_vals, dyn]),
                           minlength=self._nnz)
        Amat = sp.csc_matrix((data, self._indices, self._indptr), shape=(self.n, self.n))
        rhs = np.concatenate([[dt * self.Q_hat + self.c_hat * P_old], np.zeros(self.ops.nu),
                              self.A * (prm.b * eps_old + p_old / prm.M)])
        return Amat, rhs, Tr, Tt

    @staticmethod
    def fluxes(P: float, p: np.ndarray, Tr: np.ndarray, Tt: np.ndarray):
        """(F_r, F_t): total fluxes per unit height [m^2/s] of the pressures (P_inj [Pa], cell
        p (N, M) [Pa]) through the radial (N+1, M) and angular (N, M) faces."""
        N = p.shape[0]
        F_r = np.empty((N + 1, p.shape[1]))
        F_r[0] = Tr[0] * (P - p[0])
        F_r[1:N] = Tr[1:N] * (p[:-1] - p[1:])
        F_r[N] = Tr[N] * p[-1]
        return F_r, Tt * (p - np.roll(p, -1, axis=1))

    def solve(self, *, dt: float, mob_r: np.ndarray, mob_t: np.ndarray, p_old: np.ndarray,
              eps_old: np.ndarray, P_old: float) -> FlowSolution:
        """One backward-Euler step [SI]; eps_old, p_old flat (N M,)."""
        g = self.grid
        Amat, rhs, Tr, Tt = self.assemble(dt=dt, mob_r=mob_r, mob_t=mob_t, p_old=p_old,
                                          eps_old=eps_old, P_old=P_old)
        data = Amat.data
        # row equilibration (largest entry of each row = 1)
        rowmax = np.zeros(self.n)
        np.maximum.at(rowmax, self._rows_of_data, np.abs(data))
        scale = 1.0 / rowmax
        data *= scale[self._rows_of_data]
        if isinstance(self.solver, FixedStress):  # its stabilisation, in equilibrated units
            beta = np.zeros(self.n)
            beta[1 + self.ops.nu:] = self._beta * scale[1 + self.ops.nu:]
            x = self.solver.solve(Amat, rhs * scale, beta=beta)
        else:
            x = self.solver.solve(Amat, rhs * scale)
        P = float(x[0])
        u = x[1:1 + self.ops.nu] * self.s_u
        p = x[1 + self.ops.nu:]
        F_r, F_t = self.fluxes(P, p.reshape(g.N, g.M), Tr, Tt)
        return FlowSolution(P_inj=P, u=u, p=p, F_r=F_r, F_t=F_t)
