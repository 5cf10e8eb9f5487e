"""The radial staggered finite-volume grid on [r0, R].

Cells i = 0..N-1 span the nodes r_node[i]..r_node[i+1]; pressure and saturation live at the cell
centres (midpoints), the radial displacement at the nodes. Every area and volume carries the
factor r of cylindrical coordinates: a face at radius r has area 2 pi r h, a cell has volume
2 pi h (r_+^2 - r_-^2)/2. The arrays below are those quantities divided by 2 pi h.

The nodes are uniform (``grading = 1``) or graded geometrically toward both ends (the port and
the wall, where the finite-strain model's boundary layers are): cell k has the width
w_k ~ g^(s_k), s_k = min(k + 1/2, N - k - 1/2)/(N/2), so the middle cells are ``grading``
times wider than the end cells for every N, and the grids of one ``grading`` are a family
x(xi) of one smooth-per-half mapping of a uniform xi (refinement keeps its shape). Every
operator below uses the nodes only (volumes, centres, widths, the cell's exact volume change),
so it is exact for any spacing.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

MAX_GRADING = 1.0e3


@dataclass(frozen=True)
class RadialGrid:
    """A radial grid with ``cells`` cells between ``r0`` and ``R`` [m].

    ``grading`` [-] >= 1: the width of the middle cells over the end cells (1: uniform).
    """

    r0: float
    R: float
    cells: int
    grading: float = 1.0

    def __post_init__(self) -> None:
        if not (0.0 < self.r0 < self.R):
            msg = f"r0 = {self.r0:g} m is out of range; valid range is (0, R = {self.R:g}) m."
            raise ValueError(msg)
        if self.cells < 2:
            msg = f"cells = {self.cells} is out of range; valid range is >= 2."
            raise ValueError(msg)
        if not (1.0 <= self.grading <= MAX_GRADING):
            msg = (f"grading = {self.grading!r} is out of range; valid range is "
                   f"[1, {MAX_GRADING:g}] (the middle over the end cell width).")
            raise ValueError(msg)

    @cached_property
    def r_node(self) -> np.ndarray:
        """Node (face) radii [m], shape (N+1,)."""
        N = self.cells
        if self.grading == 1.0:
            return _frozen(np.linspace(self.r0, self.R, N + 1))
        k = np.arange(N)
        s = np.minimum(k + 0.5, N - k - 0.5) / (0.5 * N)
        w = self.grading ** s
        w = 0.5 * (w + w[::-1])  # exactly symmetric
        x = np.concatenate([[0.0], np.cumsum(w)])
        rn = self.r0 + (self.R - self.r0) * x / x[-1]
        rn[-1] = self.R
        return _frozen(rn)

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
