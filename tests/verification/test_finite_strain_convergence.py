"""Grid convergence of the breakthrough on the slow low-viscosity case (issue 10).

The paper's least viscous oil (29.13 Pa s) at 20 mL/min: the linear model's paper-form water
equation drifts under refinement there (7.572, 7.466, 7.345, 7.245 s at 200-1600 cells); the
finite-strain option's conservative balance must converge. Breakthrough is an event located
to 1e-4 s; at a fixed dS_max the time error per front crossing of a cell is O(dt) and the
refinement halves both, so the observed order is about one. Asserted: on the issue's grids
(slow: 100-800 cells, dS_max = 0.025) successive differences shrink with an observed order
> 0.7 (measured 1.07 for 100-400 cells) and the last change is < 0.2 %; on coarse grids
(fast: 25-100 cells, dS_max = 0.05, pre-asymptotic, measured order 0.50) with order > 0.3.
"""

import numpy as np
import pytest

from photoporo import Numerics, Parameters, simulate
from photoporo.parameters import ML_PER_MIN

SLOW = Parameters.paper(Q=20.0 * ML_PER_MIN, eta_o=29.13)


def _bt(N, dS, t_end):
    ds = simulate(SLOW, Numerics(cells=N, t_end=t_end, dS_max=dS, output_interval=0.5,
                                 mechanics="finite-strain"))
    assert float(ds.J.min()) > 1.0 - SLOW.phi
    return ds.attrs["breakthrough_time_s"]


def _orders(bts):
    d = np.abs(np.diff(bts))
    return np.log2(d[:-1] / d[1:])


def test_breakthrough_converges_on_coarse_grids():
    bts = [_bt(N, 0.05, 10.0) for N in (25, 50, 100)]
    assert np.all(np.isfinite(bts))
    assert _orders(bts)[-1] > 0.3, bts
    assert bts[0] < bts[1] < bts[2]


@pytest.mark.slow
def test_breakthrough_converges_on_the_issue_grids():
    bts = [_bt(N, 0.025, 12.0) for N in (100, 200, 400, 800)]
    orders = _orders(bts)
    assert np.all(orders > 0.7), (bts, orders)
    assert abs(bts[-1] - bts[-2]) < 2e-3 * bts[-1]
