"""The graded radial grid: its nodes, and the staggered operators exact for any spacing.

- grading = 1 is the uniform grid, bit for bit (the linear model's published numbers);
- graded grids are symmetric, monotone, end on r0 and R, and cluster cells at both ends;
- the operators use the nodes only: the cell volumes sum to the annulus, the cell's
  volumetric strain of u = A r + B/r is 2A in every cell and a uniform expansion u = c r has
  eps_rr = eps_tt = c, all to round-off (1e-13, a few ulps of the sums involved);
- the linear model's force balance reproduces the pressurised cylinder at the nodes to
  round-off (1e-12, as on the uniform grid) on graded grids too.
"""

import numpy as np
import pytest

from photoporo import Parameters, pressurised_cylinder
from photoporo.grid import RadialGrid
from photoporo.model.flow_mechanics import FlowMechanics

PRM = Parameters.paper()


def test_grading_one_is_the_uniform_grid():
    g = RadialGrid(PRM.r0, PRM.R, 37, grading=1.0)
    assert np.array_equal(g.r_node, np.linspace(PRM.r0, PRM.R, 38))
    assert np.array_equal(g.r_node, RadialGrid(PRM.r0, PRM.R, 37).r_node)


@pytest.mark.parametrize(("N", "grading"), [(10, 8.0), (101, 30.0), (400, 3.0)])
def test_graded_nodes(N, grading):
    g = RadialGrid(PRM.r0, PRM.R, N, grading=grading)
    dr = g.dr
    assert g.r_node[0] == PRM.r0 and g.r_node[-1] == PRM.R
    assert np.all(dr > 0)
    assert np.allclose(dr, dr[::-1], rtol=1e-12, atol=0)
    assert dr[0] < (PRM.R - PRM.r0) / N < dr[N // 2]
    # widths g^s, s = 1/N at the ends and 1 - 1/N (N even) or 1 (N odd) in the middle
    expected = grading ** (1 - 2 / N) if N % 2 == 0 else grading ** (1 - 1 / N)
    assert dr.max() / dr.min() == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("grading", [1.0, 5.0, 50.0])
def test_operators_are_exact_for_any_spacing(grading):
    g = RadialGrid(PRM.r0, PRM.R, 23, grading=grading)
    assert g.volume.sum() == pytest.approx(g.total_volume, rel=1e-14)
    A, B = 3e-3, -2e-7
    u = A * g.r_node + B / g.r_node
    assert np.max(np.abs(g.volumetric_strain(u) - 2 * A)) <= 1e-13 * A
    c = 1e-3
    eps_kk, eps_rr, eps_tt = g.strains(c * g.r_node)
    assert np.max(np.abs(eps_rr - c)) <= 1e-13 * c
    assert np.max(np.abs(eps_tt - c)) <= 1e-13 * c
    assert np.max(np.abs(eps_kk - 2 * c)) <= 1e-13 * c


@pytest.mark.parametrize(("N", "grading"), [(7, 10.0), (64, 30.0), (200, 8.0)])
def test_linear_model_reproduces_the_pressurised_cylinder_on_graded_grids(N, grading):
    g = RadialGrid(PRM.r0, PRM.R, N, grading=grading)
    u = FlowMechanics(g, PRM).solve_static(np.zeros(N), 1e4)
    ex = pressurised_cylinder(g.r_node, P=1e4, r0=PRM.r0, R=PRM.R, K=PRM.K, nu=PRM.nu)
    assert np.max(np.abs(u - ex.u_r)) <= 1e-12 * np.max(np.abs(ex.u_r))


@pytest.mark.parametrize("grading", [0.5, 2000.0, float("nan")])
def test_bad_grading_is_a_one_line_value_error(grading):
    with pytest.raises(ValueError, match="grading = .* is out of range; valid range is"):
        RadialGrid(PRM.r0, PRM.R, 10, grading=grading)
