"""The t and normal quantiles of the fits come from scipy.special: pinned against scipy.stats.

photoporo.phase.fits avoids importing scipy.stats (about 0.8 s of CPU, most of a phase
diagram's parent-side cost) by calling the special functions scipy.stats itself evaluates;
these tests check that nothing changed: the quantiles and p-values equal scipy.stats' to
1e-12 relative over small and large degrees of freedom, and an independent check (a Monte
Carlo-free one: the t CDF at the quantile returns the probability) holds.
"""

import numpy as np
import pytest
from scipy import stats

from photoporo.phase.fits import _normal_quantile, _t_quantile, _t_two_sided_p


@pytest.mark.parametrize("dof", [1, 2, 3, 5, 8, 13, 30, 200, 2.5])
@pytest.mark.parametrize("q", [0.5, 0.8, 0.9, 0.95, 0.975, 0.995])
def test_t_quantile_equals_scipy_stats(dof, q):
    got = _t_quantile(q, dof)
    assert got == pytest.approx(stats.t.ppf(q, dof), rel=1e-12, abs=1e-14)
    assert stats.t.cdf(got, dof) == pytest.approx(q, rel=1e-12)


def test_t_quantile_known_values():
    # printed tables (e.g. NIST/SEMATECH e-Handbook, Table 1.3.6.7.2): t_{0.975} at 1, 5, 10 dof
    assert _t_quantile(0.975, 1) == pytest.approx(12.706, abs=5e-4)
    assert _t_quantile(0.975, 5) == pytest.approx(2.571, abs=5e-4)
    assert _t_quantile(0.975, 10) == pytest.approx(2.228, abs=5e-4)
    assert np.isnan(_t_quantile(0.975, np.nan))


@pytest.mark.parametrize("dof", [1, 3, 7, 40])
@pytest.mark.parametrize("t", [0.0, 0.3, -1.2, 2.5, -6.0])
def test_two_sided_p_equals_scipy_stats(dof, t):
    assert _t_two_sided_p(t, dof) == pytest.approx(2 * stats.t.sf(abs(t), dof), rel=1e-12)


@pytest.mark.parametrize("q", [0.5, 0.84, 0.95, 0.975, 0.999])
def test_normal_quantile(q):
    assert _normal_quantile(q) == pytest.approx(stats.norm.ppf(q), rel=1e-13, abs=1e-15)
    assert _normal_quantile(0.975) == pytest.approx(1.959964, abs=1e-6)
