"""photoporo.results.saturation_shape: the one definition of the non-monotonic S_w(r), on
made-up profiles."""

import numpy as np
import xarray as xr

from photoporo.results.saturation_shape import describe_saturation_shape, saturation_maxima


def _run(profiles, bt=0.25):
    r = np.linspace(0.004, 0.053, profiles.shape[1])
    t = np.arange(profiles.shape[0]) * 0.5
    return xr.Dataset({"S_w": (("t", "r"), profiles)}, coords={"t": t, "r": r},
                      attrs={"breakthrough_time_s": bt})


def test_a_profile_with_an_interior_maximum_is_the_papers_shape():
    r = np.linspace(0, 1, 50)
    bump = 0.4 + 0.2 * np.exp(-((r - 0.5) / 0.1) ** 2) - 0.1 * r  # peaks near r = 0.5
    m = saturation_maxima(_run(np.vstack([bump, bump, bump])))
    assert len(m) == 2  # the times after breakthrough (t = 0.5, 1.0 s) only
    assert m.interior_maximum.all() and not m.peak_in_first_cell.any()
    assert np.allclose(m.r_max, 0.004 + 0.049 * 24 / 49, atol=0.049 / 49 + 1e-12)


def test_a_monotone_profile_with_a_grid_dip_is_not():
    s = np.linspace(0.53, 0.21, 40)
    s[1] -= 0.012  # one cell lower than its neighbours: a rise from cell 1 to cell 2
    m = saturation_maxima(_run(np.vstack([s, s, s])))
    assert len(m) == 2
    assert not m.interior_maximum.any() and m.peak_in_first_cell.all()
    assert (m.rises == 1).all() and (m.rise_cells == "1").all()
    assert np.allclose(m.largest_rise, 0.012 - 0.32 / 39)
    text = describe_saturation_shape(_run(np.vstack([s, s, s])))
    assert "interior maximum" in text and "at 0 of 2 output times" in text
    assert "only at cell index 1" in text


def test_a_small_bump_below_tol_is_not_an_interior_maximum():
    s = np.linspace(0.5, 0.2, 30)
    s[5] = s[0] + 5e-4  # the largest value, but only 5e-4 above the first cell's
    m = saturation_maxima(_run(np.vstack([s, s])))
    assert not m.interior_maximum.any()
    assert saturation_maxima(_run(np.vstack([s, s])), tol=1e-4).interior_maximum.all()
