"""Water balance with oil flowing back into the injection port (issue 12 s. 1 and s. 4).

At large Biot modulus (a nearly incompressible pore fluid) the skeleton's response pushes pack
fluid back through r0 early in the run; upwind, that backflow carries the first cell's oil
into the injection system. The system then holds c_sys V_sys P_inj of extra fluid of which
V_o_system is oil, so its water is c_sys V_sys P_inj - V_o_system. Counting all of it as water
(the old accounting) broke the balance by up to 1.35 %; now water injected = water in the
system + water gained by the pack + water produced, exactly in the discrete scheme (the
injection row and the water rows telescope), so the balance must hold to round-off and the
Newton tolerance: asserted to 1e-10 (measured ~1e-12), in both engines, in cases where the
oil that flowed back is 0.26 %, 0.8 % and 2.7 % of the water injected (each test also
asserts that much backflow, so that it exercises the port's two-phase accounting).
"""

from __future__ import annotations

import numpy as np
import pytest

from photoporo import Numerics, Parameters, simulate
from photoporo.results.dataset import BALANCE_WARNING, validity_warnings

CASES = {
    # name: (parameter changes, numerics changes, least backflow / injected)
    "M = 1e10": (dict(M=1e10), dict(t_end=0.5), 2e-3),
    "small c_sys V_sys": (dict(M=1e10, c_sys=2e-8), dict(t_end=0.5), 6e-3),
    # leaves the model's range (pore volume -6.9, strain 8): the bookkeeping must hold anyway
    "strong oil backflow": (dict(M=1e10, c_sys=6e-9),
                            dict(t_end=1.0, strain_limit=1e3, pore_volume_limit=-1e3), 2e-2),
}


@pytest.mark.parametrize("engine", ["numpy", "numba"])
@pytest.mark.parametrize("case", list(CASES))
def test_water_balance_holds_with_oil_backflow(case, engine):
    changes, numerics, least = CASES[case]
    prm = Parameters.paper(**changes)
    ds = simulate(prm, Numerics(engine=engine, output_interval=0.01, **numerics))
    V_inj = ds.V_w_injected.values[1:]
    backflow = ds.V_o_system.values[1:] / V_inj
    assert backflow.max() > least
    assert np.all(np.diff(ds.V_o_system.values) >= 0.0)  # oil only enters the system
    assert ds.attrs["water_balance_relative_error"] < 1e-10
    # the same volumes, taken apart: injected = system water + pack gain + produced
    gain = ds.V_w_pack.values - ds.V_w_pack.values[0]
    lhs = ds.V_w_system.values + gain + ds.V_w_produced.values
    assert np.max(np.abs(lhs[1:] - ds.V_w_injected.values[1:]) / V_inj) < 1e-10
    # and the old accounting (all of c_sys V_sys P_inj taken as water) fails here
    old = prm.c_sys * prm.V_sys * ds.P_inj.values + gain + ds.V_w_produced.values
    assert np.max(np.abs(old[1:] - V_inj) / V_inj) > 1e-3


def test_a_failing_balance_is_a_loud_warning():
    ds = simulate(Parameters.paper(), Numerics(t_end=0.2))
    assert not any("WATER BALANCE" in w for w in validity_warnings(ds))
    ds.attrs["water_balance_relative_error"] = 10 * BALANCE_WARNING
    warns = validity_warnings(ds)
    assert "WATER BALANCE FAILS" in warns[0] and "\n" not in warns[0]
