"""photoporo.plane.statistics: pattern metrics of a plane-run Dataset at a time."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from photoporo.plane.grid import PolarGrid
from photoporo.plane.statistics import grid_of, statistics_at, statistics_at_breakthrough


def _dataset(t_bt=0.15):
    """Three outputs of a disk of water growing ring by ring (rings 0..2k-1 at output k) and a
    broken band along sector 0 of rings 0..k; S_wc = 0.2."""
    g = PolarGrid(0.004, 0.053, 10, 8)
    t = np.array([0.0, 0.1, 0.2])
    S = np.zeros((3, g.N, g.M))
    d = np.zeros((3, g.N, g.M))
    for k in range(3):
        S[k, : 2 * k] = 0.7
        d[k, : k + 1, 0] = 1.0 if k else 0.0
    ds = xr.Dataset({"S_w": (("t", "r", "theta"), S), "damage": (("t", "r", "theta"), d)},
                    coords={"t": t, "r": g.radial.r, "r_node": g.radial.r_node,
                            "theta": g.theta})
    ds.attrs.update(S_wc=0.2, breakthrough_time_s=t_bt)
    return g, ds


def _disk(g, rings):
    rn = g.radial.r_node
    return math.pi * (rn[rings] ** 2 - rn[0] ** 2)


def test_grid_of_the_dataset():
    g, ds = _dataset()
    assert grid_of(ds) == g


def test_invaded_area_interpolated_and_counts_from_the_next_output():
    g, ds = _dataset()
    st = statistics_at(ds, 0.15)
    expect = 0.5 * (_disk(g, 2) + _disk(g, 4))
    assert st["invaded_area_m2"] == pytest.approx(expect, rel=1e-12)
    assert st["fracture_length_m"] == pytest.approx(g.radial.r_node[3] - g.r0, rel=1e-12)
    assert st["finger_count"] == 0  # compact disk
    at_output = statistics_at(ds, 0.1)
    assert at_output["invaded_area_m2"] == pytest.approx(_disk(g, 2), rel=1e-12)


def test_statistics_at_breakthrough_and_bad_times():
    _, ds = _dataset()
    st = statistics_at_breakthrough(ds)
    assert st["breakthrough_time_s"] == 0.15
    with pytest.raises(ValueError, match=r"t = 0\.3 s is out of range"):
        statistics_at(ds, 0.3)
    _, ds = _dataset(t_bt=math.nan)
    with pytest.raises(ValueError, match="breakthrough_time_s = nan"):
        statistics_at_breakthrough(ds)
