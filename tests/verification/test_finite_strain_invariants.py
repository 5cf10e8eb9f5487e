"""Invariants of the finite-strain model through breakthrough (two-phase, paper case, KC k).

- water: Q t = c_sys V_sys P_inj + cavity pi h (r_port^2 - r0^2) + pore water + produced,
  to 1e-10 of the injected volume at every output (the Newton tolerance is 1e-12);
- oil: the oil lost by the pack equals the oil produced at R, to 1e-10;
- solid: with incompressible constituents (b = 1, 1/M -> 0) sum V0 J (1 - n) is the
  reference solid volume to round-off (1e-12);
- J > J_c = 1 - phi0/b (the Ehlers-Eipper compaction point) and 0 < n < 1 in every cell at
  every output.
"""

import math

import numpy as np
import pytest

from photoporo import ConvergenceError, ModelValidityError, Numerics, Parameters, simulate

NUM = Numerics(cells=50, t_end=3.0, output_interval=0.1, mechanics="finite-strain",
               permeability="kozeny-carman", grid_grading=1.0)


@pytest.fixture(scope="module")
def run():
    return simulate(Parameters.paper(), NUM)


def test_breaks_through(run):
    assert 1.0 < run.attrs["breakthrough_time_s"] < 3.0


def test_water_balance(run):
    assert np.max(np.abs(run.water_balance_error.values)) < 1e-10
    assert float(run.V_w_cavity[-1]) > 0.0


def test_water_balance_on_a_graded_grid():
    """Grading 30 worsens the conditioning: Newton then accepts
    more steps at its stagnation criterion, a residual <= 100 newton_tol of each cell's pore
    volume. Bound: steps x 100 tol x V_pore / V_injected at every output (measured 3e-10,
    against 1e-14 on the uniform grid)."""
    ds = simulate(Parameters.paper(), NUM.replace(grid_grading=30.0))
    assert ds.attrs["grid_grading"] == 30.0
    prm = Parameters.paper()
    V_pore = 2 * math.pi * prm.h * prm.phi * 0.5 * (prm.R**2 - prm.r0**2)
    V_inj = ds.V_w_injected.values[1:]
    bound = ds.attrs["steps"] * 100 * NUM.newton_tol * V_pore / V_inj
    assert np.all(np.abs(ds.water_balance_error.values[1:]) < bound)
    assert np.max(np.abs(ds.water_balance_error.values)) < 1e-8


def test_oil_balance(run):
    prm = Parameters.paper()
    V0 = 0.5 * (run.r_node.values[1:] ** 2 - run.r_node.values[:-1] ** 2)
    oil = 2 * math.pi * prm.h * (V0 * run.phi_eff.values * (1.0 - run.S_w.values)).sum(axis=1)
    err = (oil[0] - oil) - run.V_o_produced.values
    assert np.max(np.abs(err[1:]) / run.V_w_injected.values[1:]) < 1e-10


def test_porosity_and_volume_ratio_stay_physical(run):
    prm = Parameters.paper()
    assert float(run.J.min()) > 1.0 - prm.phi / prm.b
    assert 0.0 < float(run.n.min()) and float(run.n.max()) < 1.0
    for name in ("r_current", "J", "n", "k"):
        assert run[name].attrs["units"]


def test_solid_volume_is_conserved_with_incompressible_constituents():
    prm = Parameters.paper(b=1.0, M=1e30)
    ds = simulate(prm, NUM.replace(t_end=1.0))
    V0 = 0.5 * (ds.r_node.values[1:] ** 2 - ds.r_node.values[:-1] ** 2)
    solid = (V0 * ds.J.values * (1.0 - ds.n.values)).sum(axis=1)
    assert np.max(np.abs(solid / solid[0] - 1.0)) < 1e-12
    assert solid[0] == pytest.approx((1.0 - prm.phi) * V0.sum(), rel=1e-14)


def test_neo_hookean_compaction_to_the_grains_stops_the_run_with_one_line():
    """Constant k, neo-Hookean: nothing in the law resists closing the pores at the wall. At
    200 cells the wall cell reaches n -> 0 near t = 3.1 s (J = 1 - (phi0 + p/M)/b, below
    J_c = 0.545 as p > 0) and the run gives up; at 100 cells it reaches 6 s with n = 0.04
    (docs/finite_strain.md: the stop depends on the grid)."""
    with pytest.raises((ModelValidityError, ConvergenceError)) as info:
        simulate(Parameters.paper(), NUM.replace(permeability="constant", cells=200,
                                                 t_end=6.0, skeleton="neo-hookean"))
    assert "\n" not in str(info.value)
    assert 2.5 < float(str(info.value).split("t = ")[1].split(" s")[0]) < 4.0


def test_the_ehlers_eipper_skeleton_runs_the_paper_case_with_constant_permeability():
    """Its compaction point J_c = 1 - phi0/b keeps 0 < n < 1: the run reaches t_end."""
    ds = simulate(Parameters.paper(), NUM.replace(permeability="constant", t_end=6.0,
                                                  output_interval=0.5))
    prm = Parameters.paper()
    assert float(ds.t[-1]) == 6.0
    assert float(ds.J.min()) > 1.0 - prm.phi / prm.b
    assert 0.0 < float(ds.n.min()) and float(ds.n.max()) < 1.0
    assert np.max(np.abs(ds.water_balance_error.values)) < 1e-10
