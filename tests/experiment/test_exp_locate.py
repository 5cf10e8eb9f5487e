"""Locating and tracking particles of any look, size and motion, against known positions.

Tolerances (issue 8): at least 99 % of the particles located (within d/4 of a true centre) and
tracked (the same track as in frame 0) in every frame, median position error below 0.1 px, size
classes right for at least 99 %. Frames come from photoporo's renderer (every look, sizes from
12 to 40 px, noise, blur, a translation of 0.45 d per frame on top of the cylinder's
expansion) and from an independent scikit-image route (tests/experiment/independent_frames.py).
"""

import numpy as np
import pytest
from independent_frames import LOOKS, draw, random_pack
from scipy.spatial import cKDTree

from photoporo.experiment import link_particles, locate_particles, synthetic
from photoporo.experiment.plausibility import check_features, pixel_locking

PX = 1e-4  # [m/px]


def _match(feats, truth, d_px):
    """Located fraction, median error [px] and the matched feature index per true particle."""
    got = feats[["x_px", "y_px"]].to_numpy(float)
    dist, idx = cKDTree(got).query(truth[["x_px", "y_px"]].to_numpy(float))
    ok = dist < 0.25 * d_px
    return ok.mean(), float(np.median(dist[ok])) if ok.any() else np.inf, idx, ok


CASES = [  # (look, d [px], blur [px], noise [counts])
    ("lens", 20, 1.0, 2.0), ("flat", 20, 1.0, 2.0), ("rim", 20, 1.0, 2.0),
    ("dark", 20, 1.0, 2.0), ("flat", 12, 0.7, 3.0), ("dark", 12, 1.0, 2.0),
    ("rim", 40, 1.5, 4.0), ("lens", 14, 0.5, 1.0),
]


@pytest.mark.parametrize(("look", "d_px", "blur", "noise"), CASES)
def test_every_look_located_and_tracked_with_large_motion(look, d_px, blur, noise):
    d = d_px * PX
    R = max(0.012, 6 * d)
    field = synthetic.CylinderField(P_pa=5e3, r0_m=3 * d, R_m=R, K_pa=200e3, nu=0.4)
    step = 0.45 * d  # translation per frame, on top of the expansion
    exp = synthetic.synthetic_experiment(
        field, amplitudes=[0.0, 0.5, 1.0], pixel_size_m=PX, cell_radius_m=R,
        particle_diameter_m=d, appearance=look, blur_sigma_px=blur, noise_std=noise,
        translation_m=[[0, 0], [step, 0], [2 * step, 0.3 * step]],
        margin_px=int(2.5 * d_px), rng=np.random.default_rng(d_px))
    feats = locate_particles(exp.brightfield, particle_diameter_m=d, pixel_size_m=PX,
                             invert=(look == "dark"))
    tracks = link_particles(feats, particle_diameter_px=d_px)
    truth = exp.truth
    ids0 = None
    for k in range(3):
        t = truth[truth["frame"] == k]
        frac, med, idx, ok = _match(tracks[tracks["frame"] == k], t, d_px)
        assert frac >= 0.99, (k, frac)
        assert med < 0.1, (k, med)
        pid = tracks[tracks["frame"] == k]["particle"].to_numpy()[idx]
        if ids0 is None:
            ids0 = pid
        assert np.mean((pid == ids0) & ok) >= 0.99, k


@pytest.mark.parametrize("look", LOOKS)
@pytest.mark.parametrize("d_px", [12, 30])
def test_independent_frames(look, d_px):
    """Frames from scikit-image (another edge model, other profiles, random positions)."""
    rng = np.random.default_rng(d_px + len(look))
    size = int(12 * d_px)
    xy = random_pack(200, d_px, size, rng)
    img = draw(xy, d_px, size, look, rng)
    feats = locate_particles(img[None], particle_diameter_m=d_px * PX, pixel_size_m=PX,
                             invert=(look == "dark"))
    import pandas as pd

    frac, med, _, _ = _match(feats, pd.DataFrame({"x_px": xy[:, 0], "y_px": xy[:, 1]}), d_px)
    assert frac >= 0.99
    assert med < 0.1
    assert pixel_locking(feats["x_px"]) < 0.35  # ~0.12 +- 0.07 for uniform fractions, n ~ 60


@pytest.mark.parametrize("look", ["flat", "dark"])
def test_polydisperse_size_classes(look):
    sizes = [1.4e-3, 2.0e-3]
    field = synthetic.uniform_dilation(0.0)
    exp = synthetic.synthetic_experiment(
        field, amplitudes=[0.0], pixel_size_m=PX, cell_radius_m=0.014,
        particle_diameter_m=sizes, appearance=look, rng=np.random.default_rng(4))
    feats = locate_particles(exp.brightfield, particle_diameter_m="0.0014,0.002",
                             pixel_size_m=PX, invert=(look == "dark"))
    frac, med, idx, ok = _match(feats, exp.truth, 14)
    assert frac >= 0.99 and med < 0.1
    right = feats["d_m"].to_numpy()[idx] == exp.truth["d_m"].to_numpy()
    assert np.mean(right & ok) >= 0.99


def test_plausibility_warns_on_wrong_pixel_size_and_rim_locked_features():
    d_px = 20
    exp = synthetic.synthetic_experiment(
        synthetic.uniform_dilation(0.0), amplitudes=[0.0], pixel_size_m=PX,
        cell_radius_m=0.012, appearance="flat", rng=np.random.default_rng(2))
    good = locate_particles(exp.brightfield, particle_diameter_m=2e-3, pixel_size_m=PX)
    ok = check_features(good, pixel_size_m=PX, frame_shape=exp.brightfield.shape[1:],
                        cell_radius_m=0.012, port_radius_m=4e-3)
    assert ok["warnings"] == []
    # the pixel size given twice too large: the cell would not fit the frame
    wrong = check_features(good.assign(d_m=2e-3), pixel_size_m=2 * PX,
                           frame_shape=exp.brightfield.shape[1:], cell_radius_m=0.012)
    assert any(w.startswith("scale") for w in wrong["warnings"])
    # trackpy's small mask on evenly lit disks: features on the rims
    rim = locate_particles(exp.brightfield, particle_diameter_m=2e-3, pixel_size_m=PX,
                           detector="trackpy")
    frac, _, _, _ = _match(rim, exp.truth, d_px)
    res = check_features(rim, pixel_size_m=PX, frame_shape=exp.brightfield.shape[1:],
                         cell_radius_m=0.012)
    names = {w.split(":")[0] for w in res["warnings"]}
    assert frac < 0.9  # the failure is real ...
    assert names & {"centring", "close pairs", "count"}  # ... and it is reported


def test_auto_detector_prefers_template_on_flat_disks():
    exp = synthetic.synthetic_experiment(
        synthetic.uniform_dilation(0.0), amplitudes=[0.0], pixel_size_m=PX,
        cell_radius_m=0.01, appearance="flat", rng=np.random.default_rng(8))
    info = {}
    locate_particles(exp.brightfield, particle_diameter_m=2e-3, pixel_size_m=PX, info=info)
    assert info["detector"] == "template"
    q = info["quality"]
    assert q["template"]["f_symmetric"] > q["trackpy"]["f_symmetric"]


@pytest.mark.parametrize("bad", ["0.002,abc", "0.002,-1", "", "0"])
def test_bad_diameter_lists(bad):
    with pytest.raises(ValueError, match="particle_diameter_m"):
        locate_particles(np.zeros((1, 20, 20)), particle_diameter_m=bad, pixel_size_m=PX)


@pytest.mark.parametrize("look", ["flat", "dark"])
def test_independent_large_sharp_disks(look):
    """d = 120 px, sharp edges (blur 1 px): the regime where a blurred learned profile used to
    leave 0.7 px errors (the refinement re-learns it from d = 40 px on)."""
    d_px = 120
    rng = np.random.default_rng(5)
    xy = random_pack(30, d_px, 10 * d_px, rng)
    img = draw(xy, d_px, 10 * d_px, look, rng, ss=2)
    feats = locate_particles(img[None], particle_diameter_m=d_px * PX, pixel_size_m=PX,
                             invert=(look == "dark"))
    import pandas as pd

    frac, med, _, _ = _match(feats, pd.DataFrame({"x_px": xy[:, 0], "y_px": xy[:, 1]}), d_px)
    assert frac >= 0.99
    assert med < 0.1
