"""Plane-strain linear (Biot) elasticity on the polar staggered grid: stress-divergence FV.

Small-strain kinematics at the staggered points (:mod:`.grid`):

.. math::
    \\epsilon_{rr} = \\partial_r u_r,\\quad
    \\epsilon_{\\theta\\theta} = \\frac{u_r + \\partial_\\theta u_\\theta}{r},\\quad
    \\gamma_{r\\theta} = r\\,\\partial_r\\!\\left(\\frac{u_\\theta}{r}\\right)
        + \\frac{1}{r}\\partial_\\theta u_r

(eps_rr, eps_tt at the cell centres, where their sum is exactly the cell's volume change
(r_+ u_+ - r_- u_-)/V_i + (u_theta+ - u_theta-)/(r_c dtheta); gamma at the corners), effective
stresses sigma' = lambda eps_kk I + 2 G eps (tension positive, paper eq. 12) with cell moduli
(degraded by damage: :mod:`.damage`), total stress sigma = sigma' - b p I (eq. 11). The balance
div sigma = 0 is integrated over the dual cell of each displacement unknown:

.. math::
    \\partial_r(r\\sigma_{rr}) + \\partial_\\theta\\sigma_{r\\theta} - \\sigma_{\\theta\\theta} = 0,
    \\qquad
    \\frac{1}{r}\\partial_r(r^2\\sigma_{r\\theta}) + \\partial_\\theta\\sigma_{\\theta\\theta} = 0,

with the traction sigma_rr(r0) = -P(theta), sigma_rtheta(r0) = 0 at the port and
u_r = u_theta = 0 at the wall R. Every row is the integral over the dual cell divided by
dtheta [N/m per unit height and radian]. The Biot term of a radial row is exactly the radial
model's b r_i (p_i - p_{i-1}); the elastic terms are a different, also second-order,
discretisation of the same operator (the radial model uses the identity
div sigma' = grad((lambda + 2G) eps_kk) for theta-independent, uniform moduli).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .grid import PolarGrid


def _coo(rows, cols, vals, shape):
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=shape)


class MechanicsOperators:
    """The sparse strain and divergence operators of a grid (built once).

    Displacement vector u = [u_r(i, j) for i < N, u_theta(i, j)] (2 N M; u_r(N, .) = 0).
    Corner k = 1..N (k = 0 is the traction-free port) has flat index (k - 1) M + j.
    """

    def __init__(self, grid: PolarGrid) -> None:
        self.grid = grid
        N, M, g = grid.N, grid.M, grid.radial
        self.nu = 2 * N * M
        dth = grid.dtheta
        rn, rc, dr = g.r_node, g.r, g.dr
        i, j = np.meshgrid(np.arange(N), np.arange(M), indexing="ij")
        i, j = i.ravel(), j.ravel()
        c = i * M + j
        ur = c  # u_r(i, j)
        ut = N * M + c  # u_theta(i, j)
        jm = (j - 1) % M
        jp = (j + 1) % M
        inner = i + 1 < N
        shape_c = (N * M, self.nu)
        # eps_rr = (u_r(i+1) - u_r(i)) / dr_i
        self.Err = _coo([c, c[inner]], [ur, (c + M)[inner]],
                        [-1.0 / dr[i], 1.0 / dr[i][inner]], shape_c)
        # eps_tt = ((u_r(i+1) + u_r(i))/2 + (u_t(j) - u_t(j-1))/dth) / r_c
        self.Ett = _coo([c, c[inner], c, c], [ur, (c + M)[inner], ut, N * M + i * M + jm],
                        [0.5 / rc[i], 0.5 / rc[i][inner], 1.0 / (dth * rc[i]),
                         -1.0 / (dth * rc[i])], shape_c)
        # gamma at corners k = 1..N: index (k-1) M + j
        k = i + 1
        q = c  # corner (k, j) -> flat (k-1) M + j = c
        kin = k < N
        dk = np.where(kin, rc[np.minimum(k, N - 1)] - rc[k - 1], rn[N] - rc[N - 1])
        self.Gam = _coo(
            [q[kin], q, q[kin], q[kin]],
            [(ut + M)[kin], ut, (ur + M)[kin], (k * M + jp)[kin]],
            [rn[k][kin] / (rc[np.minimum(k, N - 1)][kin] * dk[kin]), -rn[k] / (rc[k - 1] * dk),
             -1.0 / (rn[k][kin] * dth), 1.0 / (rn[k][kin] * dth)],
            (N * M, self.nu))
        # divergence rows: radial rows r = c (u_r(i, j)), angular rows N M + c
        shape_d = (self.nu, N * M)
        ip = i >= 1
        # radial: r_c,i srr(i) - r_c,i-1 srr(i-1)
        self.Dsrr = _coo([ur, ur[ip]], [c, (c - M)[ip]], [rc[i], -rc[i - 1][ip]], shape_d)
        # radial: -(dr_{i-1} stt(i-1) + dr_i stt(i)) / 2 ; angular: (stt(j+1) - stt(j)) dr/dth
        self.Dstt = _coo([ur, ur[ip], ut, ut], [c, (c - M)[ip], i * M + jp, c],
                         [-0.5 * dr[i], -0.5 * dr[i - 1][ip], dr[i] / dth, -dr[i] / dth],
                         shape_d)
        # radial: (srt(k=i, j) - srt(k=i, j-1)) Delta_i / dth for i >= 1 (srt(r0) = 0)
        # angular: (r_{i+1}^2 srt(i+1, j) - r_i^2 srt(i, j)) / r_c,i
        Delta = np.concatenate([[np.nan], np.diff(rc)])
        corner_i = (i - 1) * M + j  # corner k = i
        corner_im = (i - 1) * M + jm
        self.Dsrt = _coo(
            [ur[ip], ur[ip], ut, ut[ip]],
            [corner_i[ip], corner_im[ip], c, corner_i[ip]],
            [Delta[i][ip] / dth, -Delta[i][ip] / dth, rn[i + 1] ** 2 / rc[i],
             -rn[i][ip] ** 2 / rc[i][ip]], (self.nu, N * M))
        # the port rows carry + r0 P(theta): the total traction sigma_rr(r0) = -P
        self.port_rows = np.arange(M)
        self.r0 = float(rn[0])
        # the Biot term of the balance: sigma_total = sigma' - b p I
        self.Dp = (self.Dsrr + self.Dstt).tocsr()
        self._corner_cells = self._corner_average()
        self._cell_from_corners = self._corner_to_cell()

    def _corner_average(self) -> sp.csr_matrix:
        """Mean of the (two or four) cells touching each corner k = 1..N."""
        g = self.grid
        N, M = g.N, g.M
        k, j = np.meshgrid(np.arange(1, N + 1), np.arange(M), indexing="ij")
        k, j = k.ravel(), j.ravel()
        q = (k - 1) * M + j
        jp = (j + 1) % M
        rows, cols, vals = [], [], []
        for kk in (k - 1, k):
            ok = kk < N
            for jj in (j, jp):
                rows.append(q[ok])
                cols.append((kk * M + jj)[ok])
        n = np.zeros(N * M)
        for rr in rows:
            np.add.at(n, rr, 1.0)
        vals = [1.0 / n[rr] for rr in rows]
        return _coo(rows, cols, vals, (N * M, N * M))

    def corner_modulus(self, G_cell: np.ndarray) -> np.ndarray:
        """Shear modulus at the corners: the mean of the touching cells [Pa]."""
        return self._corner_cells @ G_cell

    def stiffness(self, lam_cell: np.ndarray, G_cell: np.ndarray) -> sp.csr_matrix:
        """The elastic part of the balance rows, -div sigma'(u) as a matrix [N/m^2 per m].

        Args:
            lam_cell, G_cell: Lame constants of each cell, flat (N M,) [Pa].
        """
        H = lam_cell + 2.0 * G_cell
        srr = sp.diags(H) @ self.Err + sp.diags(lam_cell) @ self.Ett
        stt = sp.diags(lam_cell) @ self.Err + sp.diags(H) @ self.Ett
        srt = sp.diags(self.corner_modulus(G_cell)) @ self.Gam
        return (self.Dsrr @ srr + self.Dstt @ stt + self.Dsrt @ srt).tocsr()

    def stiffness_voigt(self, C: np.ndarray) -> sp.csr_matrix:
        """-div sigma'(u) for anisotropic cell stiffnesses C (6, N M) [Pa] (layout of
        :func:`.split.spectral_moduli`): sigma'_rr, sigma'_tt at the cells take gamma averaged
        from the cell's corners, sigma'_rt at a corner takes C33 and C13 eps_rr + C23 eps_tt
        averaged from the touching cells. With C13 = C23 = 0 this is :meth:`stiffness`."""
        C11, C12, C13, C22, C23, C33 = C
        D = sp.diags
        gam_c = self._cell_from_corners @ self.Gam
        srr = D(C11) @ self.Err + D(C12) @ self.Ett
        stt = D(C12) @ self.Err + D(C22) @ self.Ett
        srt = D(self._corner_cells @ C33) @ self.Gam
        if np.any(C13) or np.any(C23):
            srr = srr + D(C13) @ gam_c
            stt = stt + D(C23) @ gam_c
            srt = srt + self._corner_cells @ (D(C13) @ self.Err + D(C23) @ self.Ett)
        return (self.Dsrr @ srr + self.Dstt @ stt + self.Dsrt @ srt).tocsr()

    def _corner_to_cell(self) -> sp.csr_matrix:
        """The cell average of its four corners (port corners k = 0 carry gamma = 0)."""
        N, M = self.grid.N, self.grid.M
        i, j = np.meshgrid(np.arange(N), np.arange(M), indexing="ij")
        i, j = i.ravel(), j.ravel()
        c = i * M + j
        jm = (j - 1) % M
        rows, cols = [], []
        for k in (i, i + 1):  # corner k has flat index (k - 1) M + j, k >= 1
            for jj in (j, jm):
                ok = k >= 1
                rows.append(c[ok])
                cols.append(((k - 1) * M + jj)[ok])
        vals = [np.full(r.size, 0.25) for r in rows]
        return _coo(rows, cols, vals, (N * M, N * M))

    def strains(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(eps_rr, eps_tt) at the cells and gamma_rtheta averaged to the cells [-], flat."""
        g = self.grid
        gam = self.Gam @ u
        # cell average of its four corners; the port corners (k = 0) carry gamma = 0
        N, M = g.N, g.M
        G2 = np.zeros((N + 1, M))
        G2[1:] = gam.reshape(N, M)
        cell = 0.25 * (G2[:-1] + G2[1:] + np.roll(G2[:-1], 1, axis=1) + np.roll(G2[1:], 1, axis=1))
        return self.Err @ u, self.Ett @ u, cell.ravel()

    def volumetric_strain(self, u: np.ndarray) -> np.ndarray:
        """eps_kk of each cell, its exact area change divided by its area [-], flat (N M,)."""
        return self.Err @ u + self.Ett @ u


def solve_static(ops: MechanicsOperators, lam: np.ndarray, G: np.ndarray, *,
                 P_theta: np.ndarray, p: np.ndarray | None = None, b: float = 0.0) -> np.ndarray:
    """Displacement [m] for a port pressure P(theta) [Pa] (per sector) and pore pressure p [Pa].

    Solves K u = -(r0 P(theta) at the port rows) + b Dp p (a sparse LU).
    """
    from scipy.sparse.linalg import spsolve

    K = ops.stiffness(lam, G)
    rhs = np.zeros(ops.nu)
    rhs[ops.port_rows] = -ops.r0 * np.asarray(P_theta, dtype=float)
    if p is not None:
        rhs += b * (ops.Dp @ p)
    return spsolve(K.tocsc(), rhs)
