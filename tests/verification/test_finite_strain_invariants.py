"""Invariants of the finite-strain model through breakthrough (two-phase, paper case, KC k).

- water: Q t = c_sys V_sys P_inj + cavity pi h (r_port^2 - r0^2) + pore water + produced,
  to 1e-10 of the injected volume at every output (the Newton tolerance is 1e-12);
- oil: the oil lost by the pack equals the oil produced at R, to 1e-10;
- solid: with incompressible constituents (b = 1, 1/M -> 0) sum V0 J (1 - n) is the
  reference solid volume to round-off (1e-12);
- J > 1 - phi0 and 0 < n < 1 in every cell at every output.
"""

import math

import numpy as np
import pytest

from photoporo import ModelValidityError, Numerics, Parameters, simulate

NUM = Numerics(cells=50, t_end=3.0, output_interval=0.1, mechanics="finite-strain",
               permeability="kozeny-carman")


@pytest.fixture(scope="module")
def run():
    return simulate(Parameters.paper(), NUM)


def test_breaks_through(run):
    assert 1.0 < run.attrs["breakthrough_time_s"] < 3.0


def test_water_balance(run):
    assert np.max(np.abs(run.water_balance_error.values)) < 1e-10
    assert float(run.V_w_cavity[-1]) > 0.0


def test_oil_balance(run):
    prm = Parameters.paper()
    V0 = 0.5 * (run.r_node.values[1:] ** 2 - run.r_node.values[:-1] ** 2)
    oil = 2 * math.pi * prm.h * (V0 * run.phi_eff.values * (1.0 - run.S_w.values)).sum(axis=1)
    err = (oil[0] - oil) - run.V_o_produced.values
    assert np.max(np.abs(err[1:]) / run.V_w_injected.values[1:]) < 1e-10


def test_porosity_and_volume_ratio_stay_physical(run):
    phi = Parameters.paper().phi
    assert float(run.J.min()) > 1.0 - phi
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


def test_compaction_to_the_grains_is_refused_with_one_line():
    """Constant k on the paper case compacts the wall cell to J = 1 - phi0 (docs)."""
    with pytest.raises(ModelValidityError, match="the solid volume limit"):
        simulate(Parameters.paper(), NUM.replace(permeability="constant", cells=100))
