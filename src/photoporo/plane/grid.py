"""The polar staggered finite-volume grid on r0 < r < R, 0 <= theta < 2 pi (periodic).

The radial discretisation is :class:`photoporo.grid.RadialGrid`'s; each of its cells is cut
into ``cells_theta`` sectors of width dtheta = 2 pi / M. Unknowns (MAC staggering):

- p, S_w, damage at the cell centres (r_c[i], theta_c[j]), theta_c[j] = (j + 1/2) dtheta;
- u_r on the radial faces (r_node[i], theta_c[j]), i = 0..N (u_r = 0 on the wall i = N);
- u_theta on the angular faces (r_c[i], theta_f[j]), theta_f[j] = (j + 1) dtheta, between
  sectors j and j + 1 (mod M);
- the shear stress at the corners (r_node[k], theta_f[j]).

All areas and volumes are per unit height h: a cell has area V_i dtheta with the radial
grid's V_i = (r_+^2 - r_-^2)/2 (so for theta-independent data the sums over a ring are the
radial model's quantities times 2 pi). Flat index of cell (i, j): i * M + j.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..grid import RadialGrid


@dataclass(frozen=True)
class PolarGrid:
    """``cells`` radial by ``cells_theta`` angular cells on the annulus r0 < r < R [m]."""

    r0: float
    R: float
    cells: int
    cells_theta: int

    def __post_init__(self) -> None:
        if self.cells_theta < 4:
            msg = f"cells_theta = {self.cells_theta} is out of range; valid range is >= 4."
            raise ValueError(msg)

    @cached_property
    def radial(self) -> RadialGrid:
        """The radial grid (nodes, centres, widths, volumes per 2 pi h)."""
        return RadialGrid(self.r0, self.R, self.cells)

    @property
    def N(self) -> int:
        return self.cells

    @property
    def M(self) -> int:
        return self.cells_theta

    @property
    def size(self) -> int:
        """Number of cells N M."""
        return self.cells * self.cells_theta

    @cached_property
    def dtheta(self) -> float:
        """Angular width of a sector [rad]."""
        return 2.0 * math.pi / self.cells_theta

    @cached_property
    def theta(self) -> np.ndarray:
        """Cell-centre angles (j + 1/2) dtheta [rad], shape (M,)."""
        return (np.arange(self.M) + 0.5) * self.dtheta

    @cached_property
    def theta_face(self) -> np.ndarray:
        """Angles of the angular faces (j + 1) dtheta [rad], shape (M,)."""
        return (np.arange(self.M) + 1.0) * self.dtheta

    @cached_property
    def area(self) -> np.ndarray:
        """Cell areas V_i dtheta [m^2] (volume per unit height), shape (N, M)."""
        return np.repeat(self.radial.volume[:, None] * self.dtheta, self.M, axis=1)

    @property
    def total_area(self) -> float:
        """pi (R^2 - r0^2) [m^2]."""
        return math.pi * (self.R**2 - self.r0**2)

    @cached_property
    def centres_xy(self) -> tuple[np.ndarray, np.ndarray]:
        """Cartesian coordinates (x, y) of the cell centres [m], each shape (N, M)."""
        r = self.radial.r[:, None]
        return r * np.cos(self.theta)[None, :], r * np.sin(self.theta)[None, :]

    def ring(self, a: np.ndarray) -> np.ndarray:
        """Angular mean of a cell field of shape (..., N, M) -> (..., N)."""
        return np.asarray(a).mean(axis=-1)
