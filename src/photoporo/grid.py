"""The radial staggered finite-volume grid on [r0, R].

Cells i = 0..N-1 span the nodes r_node[i]..r_node[i+1]; pressure and saturation live at the cell
centres (midpoints), the radial displacement at the nodes. Every area and volume carries the
factor r of cylindrical coordinates: a face at radius r has area 2 pi r h, a cell has volume
2 pi h (r_+^2 - r_-^2)/2. The arrays below are those quantities divided by 2 pi h.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np


@dataclass(frozen=True)
class RadialGrid:
    """A uniform radial grid with ``cells`` cells between ``r0`` and ``R`` [m]."""

    r0: float
    R: float
    cells: int

    def __post_init__(self) -> None:
        if not (0.0 < self.r0 < self.R):
            msg = f"r0 = {self.r0:g} m is out of range; valid range is (0, R = {self.R:g}) m."
            raise ValueError(msg)
        if self.cells < 2:
            msg = f"cells = {self.cells} is out of range; valid range is >= 2."
            raise ValueError(msg)

    @cached_property
    def r_node(self) -> np.ndarray:
        """Node (face) radii [m], shape (N+1,)."""
        return _frozen(np.linspace(self.r0, self.R, self.cells + 1))

    @cached_property
    def r(self) -> np.ndarray:
        """Cell-centre radii (midpoints of the nodes) [m], shape (N,)."""
        rn = self.r_node
        return _frozen(0.5 * (rn[1:] + rn[:-1]))

    @cached_property
    def dr(self) -> np.ndarray:
        """Cell widths [m], shape (N,)."""
        return _frozen(np.diff(self.r_node))

    @cached_property
    def volume(self) -> np.ndarray:
        """Cell volumes divided by 2 pi h: (r_+^2 - r_-^2) / 2 [m^2], shape (N,)."""
        rn = self.r_node
        return _frozen(0.5 * (rn[1:] ** 2 - rn[:-1] ** 2))

    def volumetric_strain(self, u: np.ndarray) -> np.ndarray:
        """Cell-averaged volumetric strain, the cell's exact volume change [-].

        eps_kk,i = (r_+ u_+ - r_- u_-) / V_i for nodal displacements ``u`` [m] (last axis
        over the N+1 nodes; leading axes, e.g. time, are kept).
        """
        rn = self.r_node
        return (rn[1:] * u[..., 1:] - rn[:-1] * u[..., :-1]) / self.volume

    def strains(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(eps_kk, eps_rr, eps_tt) at the cell centres [-] from nodal displacements [m].

        eps_rr = (u_+ - u_-)/dr and eps_tt = (u_+ + u_-)/(2 r_c); their sum is exactly the
        cell-averaged eps_kk.
        """
        eps_rr = (u[..., 1:] - u[..., :-1]) / self.dr
        eps_tt = 0.5 * (u[..., 1:] + u[..., :-1]) / self.r
        return self.volumetric_strain(u), eps_rr, eps_tt

    @property
    def total_volume(self) -> float:
        """Volume of the annulus divided by 2 pi h [m^2]."""
        return 0.5 * (self.R**2 - self.r0**2)


def _frozen(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a
