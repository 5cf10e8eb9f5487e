"""Grid convergence of the paper case under finite strain, Ehlers-Eipper skeleton, constant k.

With its compaction point the skeleton keeps 0 < n < 1 at the drained wall, so the run reaches
t_end on every grid and its results converge (the neo-Hookean skeleton with constant k stops
at a grid-dependent time instead; test_finite_strain_invariants.py). Measured quantities:

- the wall state J_wall(t = 3 s), the continuum volume ratio at the wall node from the total
  stress (results_finite_strain.wall_volume_ratio), not the last cell's mean;
- the breakthrough time (an event located to 1e-4 s);
- the peak port hoop stress over every accepted step.

The water transport is upwind (first order in space) and dS_max is fixed, so the observed
order of the breakthrough and of the wall state is about one (measured 0.75-0.93 for
100-800 cells on uniform and graded grids, docs/finite_strain.md); asserted > 0.6 for the
wall state and the breakthrough on 100-400 cells (fast, t_end = 3 s; 50 cells is still
pre-asymptotic, order 0.27) and > 0.7 on 100-800
cells (slow, t_end = 6 s). The peak hoop stress converges irregularly (the peak falls between
steps): its successive changes must stay below 0.5 %.
"""

import numpy as np
import pytest

from photoporo import Numerics, Parameters, simulate

PRM = Parameters.paper()


def _run(N, t_end, grading=None):
    ds = simulate(PRM, Numerics(cells=N, t_end=t_end, output_interval=0.5,
                                mechanics="finite-strain", permeability="constant",
                                skeleton="ehlers-eipper", grid_grading=grading))
    i3 = int(np.argmin(np.abs(ds.t.values - 3.0)))
    assert 0.0 < float(ds.n.min()) and float(ds.n.max()) < 1.0
    return (float(ds.J_wall[i3]), ds.attrs["breakthrough_time_s"],
            float(ds.sigma_tt_eff_port_series.max()))


def _orders(v):
    d = np.abs(np.diff(v))
    return np.log2(d[:-1] / d[1:])


def _check(rows, min_order):
    J_w, t_bt, hoop = np.array(rows).T
    assert np.all(_orders(J_w) > min_order), J_w
    assert np.all(_orders(t_bt) > min_order), t_bt
    assert np.all(np.abs(np.diff(hoop)) < 5e-3 * hoop[1:]), hoop
    assert np.all(J_w > 1.0 - PRM.phi / PRM.b)


def test_wall_state_breakthrough_and_hoop_stress_converge():
    _check([_run(N, 3.0) for N in (100, 200, 400)], 0.6)


@pytest.mark.slow
@pytest.mark.parametrize("grading", [1.0, 30.0])
def test_convergence_on_the_issue_grids(grading):
    _check([_run(N, 6.0, grading) for N in (100, 200, 400, 800)], 0.7)
