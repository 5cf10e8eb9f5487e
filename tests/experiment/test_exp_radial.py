"""Azimuthal averages in radial bins, against fields whose averages are known."""

import numpy as np
import pandas as pd
import pytest

from photoporo.experiment import (
    annulus_mean,
    radial_average,
    radial_average_image,
    radial_bin_edges,
)


def test_bin_edges():
    np.testing.assert_allclose(radial_bin_edges(r_max_m=0.01, bin_width_m=0.004),
                               [0.0, 0.004, 0.008, 0.012])
    with pytest.raises(ValueError, match="bin_width_m = 0"):
        radial_bin_edges(r_max_m=0.01, bin_width_m=0)


def test_particle_average_matches_a_direct_computation(rng):
    """Random particles with value = r^2 + noise: mean/std/count per bin and frame equal a
    plain loop over the bins, and the means approach the annulus mean of r^2."""
    n = 20000
    r = 0.05 * np.sqrt(rng.uniform(0, 1, n))  # uniform in area
    df = pd.DataFrame({"frame": rng.integers(0, 2, n), "r_m": r, "t_s": 0.0,
                       "v": r**2 + rng.normal(0, 1e-5, n)})
    df["t_s"] = df["frame"] * 0.5
    edges = radial_bin_edges(r_max_m=0.05, bin_width_m=0.01)
    out = radial_average(df, ["v"], bin_edges_m=edges)
    assert list(out.columns[:5]) == ["frame", "t_s", "r_m", "r_lo_m", "r_hi_m"]
    for _, row in out.iterrows():
        sel = df[(df["frame"] == row["frame"]) & (df["r_m"] >= row["r_lo_m"])
                 & (df["r_m"] < row["r_hi_m"])]["v"]
        assert row["v_count"] == len(sel)
        assert row["v_mean"] == pytest.approx(sel.mean(), rel=1e-12)
        assert row["v_std"] == pytest.approx(sel.std(ddof=1), rel=1e-10)
        assert row["t_s"] == 0.5 * row["frame"]
    exact = annulus_mean(lambda x: x**2, out["r_lo_m"], out["r_hi_m"])
    np.testing.assert_allclose(out["v_mean"], exact, rtol=0.03)


def test_annulus_mean_is_exact_for_polynomials():
    lo, hi = 0.01, 0.03
    # mean of r^2 over the annulus: (hi^4 - lo^4) / (2 (hi^2 - lo^2))
    assert annulus_mean(lambda r: r**2, lo, hi) == pytest.approx(
        (hi**4 - lo**4) / (2 * (hi**2 - lo**2)), rel=1e-14)


def test_image_average_of_known_fields():
    """f = r on a pixel grid: bin means within half a pixel of the annulus mean of r (the
    pixel-centre sampling error), a constant field exactly, counts close to the annulus area."""
    px, n = 1e-4, 401
    c = (200.0, 200.0)
    rows, cols = np.indices((n, n))
    r = np.hypot(cols - c[0], rows - c[1]) * px
    edges = radial_bin_edges(r_max_m=0.019, bin_width_m=1e-3, r_min_m=1e-3)
    out = radial_average_image(r, centre_px=c, pixel_size_m=px, bin_edges_m=edges, name="f")
    np.testing.assert_allclose(out["f_mean"], annulus_mean(lambda x: x, out["r_lo_m"],
                                                           out["r_hi_m"]), atol=0.5 * px)
    const = radial_average_image(np.full((n, n), 7.0), centre_px=c, pixel_size_m=px,
                                 bin_edges_m=edges, mask=r > 5e-3)
    kept = const["r_lo_m"] >= 5e-3
    np.testing.assert_allclose(const.loc[kept, "value_mean"], 7.0)
    np.testing.assert_allclose(const.loc[kept, "value_std"], 0.0, atol=1e-12)
    area = np.pi * (const["r_hi_m"] ** 2 - const["r_lo_m"] ** 2) / px**2
    np.testing.assert_allclose(const.loc[kept, "value_count"], area[kept], rtol=0.03)
    assert const.loc[const["r_hi_m"] <= 5e-3, "value_count"].eq(0).all()
