"""Particle location, linking, centre and displacements on synthetic brightfield frames."""

import numpy as np
import pandas as pd
import pytest
from scipy.spatial import cKDTree

from photoporo.experiment import (
    displacements,
    find_centre,
    link_particles,
    locate_particles,
    read_positions,
    synthetic,
)

PX = 1.0e-4  # pixel size [m]: d = 20 px
D = 2.0e-3


@pytest.fixture(scope="module")
def experiment():
    rng = np.random.default_rng(7)
    field = synthetic.CylinderField(P_pa=20e3, r0_m=4e-3, R_m=0.015, K_pa=200e3, nu=0.4)
    return synthetic.synthetic_experiment(field, amplitudes=[0.0, 0.5, 1.0], pixel_size_m=PX,
                                          cell_radius_m=0.015, rng=rng)


@pytest.fixture(scope="module")
def tracked(experiment):
    feats = locate_particles(experiment.brightfield, particle_diameter_m=D, pixel_size_m=PX)
    return feats, link_particles(feats, search_range_px=0.4 * D / PX)


def test_locate_is_sub_pixel(experiment, tracked):
    """trackpy's centroid on the ball-lens spots: rms error below 0.1 px and max below 0.3 px
    (measured ~0.03 / 0.1 px with noise 2 counts and 1 px blur)."""
    feats, _ = tracked
    truth = experiment.truth
    for f in range(3):
        t = truth[truth["frame"] == f][["x_px", "y_px"]].to_numpy()
        got = feats[feats["frame"] == f][["x_px", "y_px"]].to_numpy()
        dist, idx = cKDTree(t).query(got)
        assert len(got) == len(t) and len(np.unique(idx)) == len(t)
        err = got - t[idx]
        assert np.sqrt((err**2).mean()) < 0.1
        assert np.abs(err).max() < 0.3


def test_displacements_recover_the_field(experiment, tracked):
    """u_r from tracks equals the cylinder's to the location error (rms < 0.1 px)."""
    _, tracks = tracked
    disp = displacements(tracks, centre_px=experiment.centre_px, pixel_size_m=PX,
                         frame_rate_hz=experiment.frame_rate_hz)
    truth = experiment.truth
    t0 = truth[truth["frame"] == 0]
    d0 = disp[disp["frame"] == 0]
    _, idx = cKDTree(t0[["x_px", "y_px"]].to_numpy()).query(d0[["x_px", "y_px"]].to_numpy())
    ids = dict(zip(d0["particle"], t0["particle"].to_numpy()[idx], strict=True))
    last = disp[disp["frame"] == 2]
    tl = truth[truth["frame"] == 2].set_index("particle").loc[last["particle"].map(ids)]
    assert np.abs(tl["u_r_m"]).max() > 4 * PX  # a real, several-pixel expansion
    err = last["u_r_m"].to_numpy() - tl["u_r_m"].to_numpy()
    assert np.sqrt(np.mean(err**2)) < 0.1 * PX
    np.testing.assert_allclose(last["t_s"], 2 / experiment.frame_rate_hz)
    # the paper's definitions
    np.testing.assert_allclose(last["u_r_m"], np.hypot(last["x_m"], last["y_m"])
                               - np.hypot(last["X_m"], last["Y_m"]))
    np.testing.assert_allclose(last["u_m"], np.hypot(last["u_x_m"], last["u_y_m"]))


def test_find_centre(experiment, tracked):
    _, tracks = tracked
    cx, cy = experiment.centre_px
    # the expansion radiates from the port: sub-pixel
    c = find_centre(tracks, method="displacement")
    assert np.hypot(c[0] - cx, c[1] - cy) < 1.0
    # the pack's outline: within a quarter diameter (a lattice cut by the wall is ragged)
    c = find_centre(tracks, method="pack")
    assert np.hypot(c[0] - cx, c[1] - cy) < 0.25 * D / PX
    with pytest.raises(ValueError, match="method = 'x'"):
        find_centre(tracks, method="x")


def test_no_particles_is_a_value_error():
    blank = np.zeros((2, 64, 64), np.uint8)
    with pytest.raises(ValueError, match="no particles found in frame 0"):
        locate_particles(blank, particle_diameter_m=D, pixel_size_m=PX)


def test_read_positions_links_a_users_table(experiment, tmp_path):
    t = experiment.truth[["frame", "x_px", "y_px"]]
    path = tmp_path / "pos.csv"
    t.to_csv(path, index=False)
    tracks = read_positions(path, search_range_px=8.0)
    assert tracks.groupby("particle").size().eq(3).all()
    disp = displacements(tracks, centre_px=experiment.centre_px, pixel_size_m=PX,
                         frame_rate_hz=10.0)
    truth = experiment.truth.sort_values(["frame", "x_px"])
    np.testing.assert_allclose(np.sort(disp[disp["frame"] == 2]["u_r_m"]),
                               np.sort(truth[truth["frame"] == 2]["u_r_m"]), atol=1e-12)


def test_metric_positions_are_accepted():
    df = pd.DataFrame({"frame": [0, 1], "particle": [3, 3], "x_m": [0.01, 0.011],
                       "y_m": [0.0, 0.0]})
    d = displacements(df, frame_rate_hz=2.0)
    assert d["u_r_m"].iloc[1] == pytest.approx(1e-3)
    assert d["t_s"].iloc[1] == pytest.approx(0.5)


@pytest.mark.parametrize("kwargs, match", [
    ({"particle_diameter_m": -1.0, "pixel_size_m": PX}, "particle_diameter_m = -1.0"),
    ({"particle_diameter_m": D, "pixel_size_m": 0.0}, "pixel_size_m = 0.0"),
    ({"particle_diameter_m": D, "pixel_size_m": 1e-3}, "too small"),
    ({"particle_diameter_m": D, "pixel_size_m": PX, "diameter_px": 8}, "diameter_px = 8"),
])
def test_bad_locate_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        locate_particles(np.zeros((1, 32, 32)), **kwargs)
