"""Plane model, mechanics off symmetry (issue 18, test 2): the Michell annulus.

The clamped plane-strain annulus r0 < r < R with the inner total traction
sigma_rr(r0) = -(p0 + p2 cos 2 theta), sigma_rtheta(r0) = 0, against the closed form of
:func:`photoporo.exact.michell.michell_annulus` (Lame part + Michell's n = 2 mode), at the
staggered points where the unknowns live (u_r on radial faces, u_theta on angular faces).
"""

from __future__ import annotations

import numpy as np
import pytest

from photoporo.exact.michell import michell_annulus
from photoporo.plane.grid import PolarGrid
from photoporo.plane.mechanics import MechanicsOperators, solve_static

R0, R, LAM, G = 4.0e-3, 5.3e-2, 2.0e5, 6.0e4  # the paper's annulus; lambda, G of Table 1-like K
P0, P2 = 1.0e4, 5.0e3


def _errors(n: int, *, p0=P0, p2=P2):
    g = PolarGrid(R0, R, n, n)
    ops = MechanicsOperators(g)
    size = g.size
    u = solve_static(ops, np.full(size, LAM), np.full(size, G),
                     P_theta=p0 + p2 * np.cos(2.0 * g.theta))
    ur, ut = u[:size].reshape(n, n), u[size:].reshape(n, n)
    rn, rc = g.radial.r_node[:-1], g.radial.r
    ex_r = michell_annulus(rn[:, None], g.theta[None, :], r0=R0, R=R, p0=p0, p2=p2, lam=LAM, G=G)
    ex_t = michell_annulus(rc[:, None], g.theta_face[None, :], r0=R0, R=R, p0=p0, p2=p2,
                           lam=LAM, G=G)
    scale = np.max(np.abs(ex_r["u_r"]))
    return (np.max(np.abs(ur - ex_r["u_r"])) / scale,
            np.max(np.abs(ut - ex_t["u_theta"])) / scale)


def test_michell_annulus_second_order():
    """Max-norm displacement errors (relative to max |u_r|) fall at second order.

    Measured (December 2026): u_r 1.70e-2, 4.79e-3, 1.24e-3 at 32^2, 64^2, 128^2 cells
    (orders 1.83, 1.95); u_theta 9.25e-3, 2.68e-3, 6.88e-4. The asymptotic order of the
    staggered stress-divergence scheme is 2; the assertion (>= 1.75 for each refinement,
    finest error < 2e-3) leaves room for the pre-asymptotic first refinement and would fail
    for a first-order error (a missing r in a face area, a misplaced staggered point).
    """
    errs = np.array([_errors(n) for n in (32, 64, 128)])
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all(orders >= 1.75), (errs, orders)
    assert errs[-1].max() < 2.0e-3, errs


@pytest.mark.parametrize("n", [8, 16])
def test_lame_cylinder_is_exact(n):
    """p2 = 0: the discrete solution is the Lame solution A r + B/r at the nodes to round-off,
    and u_theta vanishes, as in the radial model (the midpoint integration of
    d(r sigma_rr)/dr - sigma_tt is exact for it)."""
    err_r, err_t = _errors(n, p2=0.0)
    assert err_r < 1e-12 and err_t < 1e-12
