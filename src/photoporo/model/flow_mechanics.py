"""Sub-problem 1: pressure diffusion, force balance and injection pressure, solved together.

With the saturation frozen, one backward-Euler step of

.. math::
    b\\,\\dot\\epsilon_{kk} + \\frac{1}{M}\\dot p
    - \\frac{1}{r}\\partial_r(r\\lambda_t\\partial_r p) = 0,
    \\qquad \\partial_r[(\\lambda + 2G)\\epsilon_{kk} - b p] = 0,

(paper eqs. 18 and 20; the second is the radial plane-strain force balance, eq. 20, rewritten
exactly for uniform moduli) with the boundary conditions sigma_rr(r0) = -P_inj, p(R) = 0,
u_r(R) = 0 and the injection-system storage
2 pi r0 h q_t(r0) = Q - c_sys V_sys dP_inj/dt (eq. 22), is one linear system in
x = [P_inj, u_0, p_1, u_1, p_2, ..., u_{N-1}, p_N]. Interleaving the unknowns makes it
pentadiagonal; it is solved by LAPACK's banded LU (scipy.linalg.solve_banded) in O(N).

Everything here is per 2 pi h: volumes V_i = (r_+^2 - r_-^2)/2, face fluxes r q.
The volumetric strain of a cell is its exact volume change, eps_i = (r_+ u_+ - r_- u_-)/V_i,
so the storage term b eps is consistent with the displacement of the cell's faces.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import get_lapack_funcs

from ..grid import RadialGrid
from ..parameters import Parameters


@dataclass
class FlowMechanicsSolution:
    """The unknowns after one step (SI units)."""

    P_inj: float  # [Pa]
    u: np.ndarray  # nodal displacement [m], shape (N+1,), u[N] = 0
    p: np.ndarray  # cell pressure [Pa], shape (N,)
    face_flux: np.ndarray  # total volumetric flux / (2 pi h) through faces 0..N [m^2/s]


class FlowMechanics:
    """Assembles and solves the coupled flow-mechanics step on a grid."""

    def __init__(self, grid: RadialGrid, params: Parameters) -> None:
        self.grid = grid
        self.params = params
        N = grid.cells
        self.N = N
        rn = grid.r_node
        rc = grid.r
        V = grid.volume
        self.V = V
        self.rn = rn
        self.H = params.lam + 2.0 * params.G
        # distances between pressure points: r0 -> r_1, r_i -> r_{i+1}, r_N -> R
        self.dist = np.concatenate([[rc[0] - rn[0]], np.diff(rc), [rn[-1] - rc[-1]]])
        self.n = 2 * N + 1
        # column scaling of displacements (u = s_u * u'): makes the coefficients O(1)
        self.s_u = float(np.mean(grid.dr)) / self.H
        self.c_sys_hat = params.c_sys * params.V_sys / (2.0 * np.pi * params.h)  # [m^2/Pa]
        self.Q_hat = params.Q / (2.0 * np.pi * params.h)  # [m^2/s]
        band = self._mechanics_rows()
        # scale each mechanics row by its largest coefficient (rows are static)
        scale = np.ones(self.n)
        for k in range(5):
            cols = np.arange(self.n)
            rows_k = cols + k - 2
            ok = (rows_k >= 0) & (rows_k < self.n)
            np.maximum.at(scale, rows_k[ok], np.abs(band[k, cols[ok]]))
        scale[0::2] = 1.0
        for k in range(5):
            cols = np.arange(self.n)
            rows_k = cols + k - 2
            ok = (rows_k >= 0) & (rows_k < self.n)
            band[k, cols[ok]] /= scale[rows_k[ok]]
        self._mech_band_lapack = np.zeros((7, self.n))
        self._mech_band_lapack[2:] = band
        self._cells = np.arange(N)
        self._prow = 2 * (self._cells + 1)
        self._gbsv = get_lapack_funcs("gbsv", (band,))

    def _mechanics_rows(self) -> np.ndarray:
        """Band entries of the (time-independent) mechanics rows, scaled."""
        N, H, b, G = self.N, self.H, self.params.b, self.params.G
        rn, V, s = self.rn, self.V, self.s_u
        ab = np.zeros((5, self.n))

        def put(row, col, val):
            ab[2 + row - col, col] += val

        # M_0 (row 1): H eps_1 - b p_1 - 2G u_0/r0 + P = 0
        put(1, 0, 1.0)
        put(1, 1, (-H * rn[0] / V[0] - 2.0 * G / rn[0]) * s)
        if N > 1:
            put(1, 3, H * rn[1] / V[0] * s)
        put(1, 2, -b)
        # M_j (row 1+2j), j = 1..N-1: H (eps_{j+1} - eps_j) - b (p_{j+1} - p_j) = 0
        j = np.arange(1, N)
        row = 1 + 2 * j
        # cell j-1 (0-based) is eps_j, cell j is eps_{j+1}
        ab[2 + row - (row - 2), row - 2] += H * rn[j - 1] / V[j - 1] * s  # u_{j-1}
        ab[2, row] += -H * rn[j] * (1.0 / V[j] + 1.0 / V[j - 1]) * s  # u_j
        jj = j[j + 1 < N]
        rr = 1 + 2 * jj
        ab[2 + rr - (rr + 2), rr + 2] += H * rn[jj + 1] / V[jj] * s  # u_{j+1}
        ab[2 + row - (row - 1), row - 1] += b  # p_j (column 2j)
        ab[2 + row - (row + 1), row + 1] += -b  # p_{j+1} (column 2j+2)
        return ab

    def solve(
        self,
        *,
        dt: float,
        mobility_faces: np.ndarray,
        p_old: np.ndarray,
        eps_old: np.ndarray,
        P_old: float,
    ) -> FlowMechanicsSolution:
        """One backward-Euler step.

        Args:
            dt: time step [s].
            mobility_faces: total mobility k0 (k_rw/eta_w + k_ro/eta_o) at faces 0..N
                [m^2/(Pa s)] (face 0 is the injection face r0, face N the outer wall R).
            p_old: cell pressures at the start of the step [Pa].
            eps_old: cell volumetric strains at the start of the step [-].
            P_old: injection pressure at the start of the step [Pa].
        """
        N, V, rn, b, M = self.N, self.V, self.rn, self.params.b, self.params.M
        T = rn * mobility_faces / self.dist  # face transmissibilities / (2 pi h) [m^2/(Pa s)]
        # LAPACK gbsv layout: a[i, j] -> ab[2 + 2 + i - j, j]; rows 0-1 are LU workspace
        ab = np.array(self._mech_band_lapack, order="F")  # Fortran order: no copy in gbsv
        rhs = np.zeros(self.n)
        # injection row 0: dt T_0 (P - p_1) + c (P - P_old) = dt Q_hat, scaled by its diagonal
        d0 = dt * T[0] + self.c_sys_hat
        ab[4, 0] = 1.0
        ab[2, 2] = -dt * T[0] / d0
        rhs[0] = (dt * self.Q_hat + self.c_sys_hat * P_old) / d0
        # pressure rows 2(i+1) for cells i = 0..N-1, scaled by their diagonal
        row = self._prow
        diag = V / M + dt * (T[:-1] + T[1:])
        ab[4, row] = 1.0
        ab[6, row - 2] = -dt * T[:-1] / diag  # p_{i-1} or P_inj
        ab[2, row[:-1] + 2] = -dt * T[1:N] / diag[:-1]  # p_{i+1}
        ab[5, row - 1] = -b * rn[:-1] * self.s_u / diag  # u_{i-1}
        ab[3, row[:-1] + 1] = b * rn[1:N] * self.s_u / diag[:-1]  # u_i (u_N = 0)
        rhs[row] = V * (b * eps_old + p_old / M) / diag
        _, _, x, info = self._gbsv(2, 2, ab, rhs[:, None], overwrite_ab=1, overwrite_b=1)
        if info != 0:
            msg = f"the flow-mechanics matrix is singular (LAPACK gbsv info = {info})"
            raise np.linalg.LinAlgError(msg)
        x = x[:, 0]
        P = float(x[0])
        u = np.zeros(N + 1)
        u[:N] = x[1::2] * self.s_u
        p = x[2::2].copy()
        flux = np.empty(N + 1)
        flux[0] = self.Q_hat - self.c_sys_hat * (P - P_old) / dt
        flux[1:N] = T[1:N] * (p[:-1] - p[1:])
        flux[N] = T[N] * p[-1]
        return FlowMechanicsSolution(P_inj=P, u=u, p=p, face_flux=flux)

    # ---- derived quantities -----------------------------------------------------------------
    def volumetric_strain(self, u: np.ndarray) -> np.ndarray:
        """Cell-averaged volumetric strain (r_+ u_+ - r_- u_-)/V_i [-]."""
        return self.grid.volumetric_strain(u)

    def solve_static(self, p: np.ndarray, P_traction: float) -> np.ndarray:
        """Displacement [m] at the nodes for a given pressure field, no flow.

        Solves only the force balance with the total traction sigma_rr(r0) = -P_traction and
        pore pressure ``p`` [Pa] in the cells. With p = 0 this is the drained pressurised
        cylinder of the paper's appendix (the fluid pressure at r0 does not enter: the
        traction sigma_rr(r0) = C - 2 G u0 / r0 involves only the uniform C).
        """
        N, H, b, G, rn, V = self.N, self.H, self.params.b, self.params.G, self.rn, self.V
        p = np.asarray(p, dtype=float)
        # H eps_i - b p_i = C for all cells and C - 2G u0/r0 = -P_traction.
        # r_+ u_+ = r_- u_- + V (C + b p)/H, u_N = 0 -> r0 u0 = -sum V (C + b p)/H
        sV = V.sum()
        sVp = (V * p).sum()
        # r0 u0 = -(C sV + b sVp)/H  and  C = 2G u0/r0 - P_traction
        # -> u0 (r0 + 2G sV/(H r0)) = (P_traction sV - b sVp)/H
        u0 = (P_traction * sV - b * sVp) / H / (rn[0] + 2.0 * G * sV / (H * rn[0]))
        C = 2.0 * G * u0 / rn[0] - P_traction
        ru = rn[0] * u0 + np.concatenate([[0.0], np.cumsum(V * (C + b * p) / H)])
        u = ru / rn
        u[N] = 0.0
        return u
