"""Plane model, invariants (issue 18, test 5): water and total balances to 1e-10 relative,
0 <= S_w <= 1, damage never decreasing, on a heterogeneous, dispersive, fracturing run.

The balances are discrete identities of the split (the water residual telescopes over the
steps; the total volume is sub-problem 1's flux form), so their error is the Newton tolerance
(1e-12, pore-volume scaled) plus round-off: measured 1e-14 to 4e-12 on this case.
"""

from __future__ import annotations

import numpy as np
import pytest

from photoporo import simulate
from photoporo.parameters import Numerics, Parameters


@pytest.fixture(scope="module")
def run():
    prm = Parameters.paper(k0_heterogeneity=0.3, heterogeneity_seed=7, fracture="phase-field",
                           sigma_c=30.0e3)
    num = Numerics(cells=12, cells_theta=16, t_end=0.15, output_interval=0.05,
                   geometry="plane")
    return simulate(prm, num)


def test_balances_to_1e_10(run):
    assert float(np.max(np.abs(run.water_balance_error))) < 1e-10
    assert float(np.max(np.abs(run.volume_balance_error))) < 1e-10


def test_saturation_bounded_and_damage_irreversible(run):
    S = run.S_w.values
    assert S.min() >= 0.0 and S.max() <= 1.0
    d = run.damage.values
    assert np.all(np.diff(d, axis=0) >= 0.0)
    assert run.attrs["damage_decreased"] == 0
    assert d.max() > 0.5  # the case does damage: the check is not vacuous
