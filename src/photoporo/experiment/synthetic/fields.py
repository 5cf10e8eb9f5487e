"""Known displacement fields for synthetic experiments: affine (uniform gradient) and the
pressurised cylinder, with their exact strain and delta sigma'."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...exact import pressurised_cylinder


@dataclass(frozen=True)
class AffineField:
    """A uniform displacement gradient: u = E X (X about the centre), so eps = sym(E) exactly.

    Args:
        E: 2x2 displacement gradient ``[[du_x/dX, du_x/dY], [du_y/dX, du_y/dY]]`` [-].
    """

    E: tuple[tuple[float, float], tuple[float, float]]

    def displacement(self, X_m, Y_m):
        """(u_x, u_y) [m] at reference positions [m]."""
        E = np.asarray(self.E, dtype=float)
        return E[0, 0] * X_m + E[0, 1] * Y_m, E[1, 0] * X_m + E[1, 1] * Y_m

    def strain(self, X_m, Y_m):
        """(eps_xx, eps_xy, eps_yy) [-] of the linearised strain sym(E)."""
        E = np.asarray(self.E, dtype=float)
        one = np.ones_like(np.asarray(X_m, dtype=float))
        return E[0, 0] * one, 0.5 * (E[0, 1] + E[1, 0]) * one, E[1, 1] * one

    def delta_sigma(self, X_m, Y_m):
        return np.full_like(np.asarray(X_m, dtype=float), np.nan)


def uniform_dilation(eps: float) -> AffineField:
    """Uniform isotropic dilation u = eps X: eps_xx = eps_yy = eps, eps_kk = 2 eps."""
    return AffineField(((eps, 0.0), (0.0, eps)))


@dataclass(frozen=True)
class CylinderField:
    """The drained pressurised cylinder with a fixed outer wall (exact.pressurised_cylinder).

    Inside the port (r < r0) the displacement is continued as the r0 value times r/r0.
    """

    P_pa: float
    r0_m: float
    R_m: float
    K_pa: float
    nu: float

    def _sol(self, r):
        r = np.clip(np.asarray(r, dtype=float), self.r0_m, None)
        return pressurised_cylinder(r, P=self.P_pa, r0=self.r0_m, R=self.R_m, K=self.K_pa,
                                    nu=self.nu)

    def displacement(self, X_m, Y_m):
        """(u_x, u_y) [m]: u_r(r) e_r, zero at the outer wall."""
        X_m, Y_m = np.asarray(X_m, dtype=float), np.asarray(Y_m, dtype=float)
        r = np.hypot(X_m, Y_m)
        u = self._sol(r).u_r * np.minimum(r / self.r0_m, 1.0)
        with np.errstate(invalid="ignore", divide="ignore"):
            ur_over_r = np.where(r > 0, u / np.where(r > 0, r, 1.0), 0.0)
        return ur_over_r * X_m, ur_over_r * Y_m

    def strain(self, X_m, Y_m):
        """(eps_xx, eps_xy, eps_yy) [-] from eps_rr, eps_tt rotated to x, y."""
        X_m, Y_m = np.asarray(X_m, dtype=float), np.asarray(Y_m, dtype=float)
        th = np.arctan2(Y_m, X_m)
        s = self._sol(np.hypot(X_m, Y_m))
        c2, s2, cs = np.cos(th) ** 2, np.sin(th) ** 2, np.sin(th) * np.cos(th)
        return (s.eps_rr * c2 + s.eps_tt * s2, (s.eps_rr - s.eps_tt) * cs,
                s.eps_rr * s2 + s.eps_tt * c2)

    def delta_sigma(self, X_m, Y_m):
        """Signed delta sigma' [Pa] (the paper's eq. 17)."""
        return self._sol(np.hypot(X_m, Y_m)).delta_sigma_eff
