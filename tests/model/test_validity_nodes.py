"""The linear model's validity checks at the nodes (port, drained wall), not only cells.

The fast case in a stiffer pack (the middle oil, 97.1 Pa s, at 220 mL/min, K = 300 kPa,
nu = 0.3): sampled at cell centres the Biot pore volume stays positive at the default 200
cells (+0.019), while the node value at the drained wall is negative (-0.051). The node value
must not depend on the grid (it is the uniform (lambda + 2G) eps_kk - b p evaluated at p(R) = 0):
asserted to agree within 2 % of phi between 100 and 200 cells, and the run must warn naming
the option that stays valid.
"""

import warnings

import pytest

from photoporo import ModelValidityWarning, Numerics, Parameters, simulate
from photoporo.parameters import ML_PER_MIN

FAST = dict(Q=220.0 * ML_PER_MIN, eta_o=97.1, K=300e3, nu=0.3)


@pytest.fixture(scope="module")
def runs():
    out = {}
    for N in (100, 200):
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            ds = simulate(Parameters.paper(**FAST), Numerics(cells=N, t_end=3.0))
        out[N] = (ds, [str(x.message) for x in w if issubclass(x.category,
                                                               ModelValidityWarning)])
    return out


def test_cells_alone_would_miss_it(runs):
    ds, _ = runs[200]
    assert float(ds.phi_eff.min()) > 0.0


def test_wall_node_warns_at_the_default_resolution(runs):
    ds, msgs = runs[200]
    assert ds.attrs["min_phi_eff"] < 0.0
    assert ds.attrs["min_phi_eff_r_m"] == pytest.approx(Parameters.paper().R)
    assert any("Biot pore volume" in m and "mechanics='finite-strain'" in m for m in msgs)


def test_node_value_does_not_depend_on_the_grid(runs):
    a, b = runs[100][0].attrs["min_phi_eff"], runs[200][0].attrs["min_phi_eff"]
    assert abs(a - b) < 0.02 * Parameters.paper().phi
