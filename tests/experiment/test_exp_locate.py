"""Locating and tracking particles of any look, size and motion, against known positions.

Tolerances (issue 8): at least 99 % of the particles located (within d/4 of a true centre) and
tracked (the same track as in frame 0) in every frame, median position error below 0.1 px, size
classes right for at least 99 %. Frames come from photoporo's renderer (every look, sizes from
12 to 40 px, noise, blur, a translation of 0.45 d per frame on top of the cylinder's
expansion) and from an independent scikit-image route (tests/experiment/independent_frames.py).
"""

import numpy as np
import pytest
from independent_frames import LOOKS, draw, random_pack, random_pack_sizes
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


PAIRS = [((14, 20), 0.014), ((40, 57), 0.03)]  # bidisperse sizes [px], cell radius [m]


@pytest.mark.parametrize("look", LOOKS)
@pytest.mark.parametrize(("sizes_px", "R_m"), PAIRS)
def test_polydisperse_size_classes(look, sizes_px, R_m):
    """Bidisperse packs of every look (photoporo's renderer): >= 99 % of the particles located
    and given the right class. The lens spot's and the dark rim's inner edges used to win over
    the disk's edge (46 % right); the class is now the scale of the particle's own profile."""
    sizes = [s * PX for s in sizes_px]
    exp = synthetic.synthetic_experiment(
        synthetic.uniform_dilation(0.0), amplitudes=[0.0], pixel_size_m=PX,
        cell_radius_m=R_m, particle_diameter_m=sizes, appearance=look,
        rng=np.random.default_rng(4))
    feats = locate_particles(exp.brightfield, particle_diameter_m=",".join(map(str, sizes)),
                             pixel_size_m=PX, invert=(look == "dark"))
    frac, med, idx, ok = _match(feats, exp.truth, min(sizes_px))
    assert frac >= 0.99 and med < 0.1
    right = np.isclose(feats["d_m"].to_numpy()[idx], exp.truth["d_m"].to_numpy())
    assert np.mean(right & ok) >= 0.99


@pytest.mark.parametrize("look", LOOKS)
@pytest.mark.parametrize("sizes_px", [(14, 20), (40, 57)])
def test_polydisperse_size_classes_independent(look, sizes_px):
    """The same on scikit-image frames (random sequential addition, other profiles)."""
    import pandas as pd

    rng = np.random.default_rng(sizes_px[0] + len(look))
    size = int(8 * sizes_px[1])
    xy, d_true = random_pack_sizes(90, sizes_px, size, rng)
    img = draw(xy, d_true, size, look, rng)
    feats = locate_particles(img[None], particle_diameter_m=",".join(
        str(s * PX) for s in sizes_px), pixel_size_m=PX, invert=(look == "dark"))
    truth = pd.DataFrame({"x_px": xy[:, 0], "y_px": xy[:, 1]})
    frac, _, idx, ok = _match(feats, truth, min(sizes_px))
    assert frac >= 0.99
    right = np.isclose(feats["d_m"].to_numpy()[idx], d_true * PX)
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


@pytest.mark.parametrize("sizes_px", [(20,), (14, 20)])
def test_compiled_model_refinement_matches_numpy(sizes_px):
    """The numba passes of refine_model against the numpy reference (float32 temporaries
    there, float64 here: agreement to 2e-3 px, 50x below the 0.1 px accuracy target)."""
    from photoporo.experiment.detection.detect import detect_template
    from photoporo.experiment.detection.refine import refine_model

    sizes = [s * PX for s in sizes_px]
    exp = synthetic.synthetic_experiment(
        synthetic.uniform_dilation(0.0), amplitudes=[0.0], pixel_size_m=PX,
        cell_radius_m=0.01, particle_diameter_m=sizes if len(sizes) > 1 else sizes[0],
        appearance="rim", rng=np.random.default_rng(3))
    img = exp.brightfield[0].astype(float)
    r = detect_template(img, list(sizes_px))
    x0, y0 = r["x_px"] + 0.3, r["y_px"] - 0.2  # start off the optimum
    out = [refine_model(img, x0, y0, r["size_class"], list(sizes_px), r["profiles"],
                        iterations=3, compiled=c) for c in (False, True)]
    assert np.max(np.abs(out[0][0] - out[1][0])) < 2e-3
    assert np.max(np.abs(out[0][1] - out[1][1])) < 2e-3
    assert np.max(np.abs(out[1][0] - x0)) > 0.1  # the refinement did move the centres


def test_compiled_symmetry_score_matches_map_coordinates():
    """The numba symmetry score against scipy.ndimage.map_coordinates (order 1, nearest),
    including features at and beyond the frame's edge: the same numbers to round-off."""
    from photoporo.experiment.detection.refine import symmetry_score

    rng = np.random.default_rng(1)
    img = rng.normal(100.0, 20.0, (60, 70))
    x = np.r_[rng.uniform(0, 69, 40), -3.2, 71.5, 0.0]
    y = np.r_[rng.uniform(0, 59, 40), 5.5, 61.1, 59.0]
    ref = symmetry_score(img, x, y, d_px=9.0, compiled=False)
    got = symmetry_score(img, x, y, d_px=9.0, compiled=True)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12)


def test_compiled_radial_profile_matches_numpy():
    """The numba pooled radial profile against the numpy bincount, features off the edge
    included: equal to round-off."""
    from photoporo.experiment.detection.detect import radial_profile

    rng = np.random.default_rng(2)
    img = rng.normal(100.0, 20.0, (60, 70))
    x = np.r_[rng.uniform(0, 69, 30), -3.2, 71.5]
    y = np.r_[rng.uniform(0, 59, 30), 5.5, 61.1]
    g0, p0 = radial_profile(img, x, y, rmax_px=7.3, compiled=False)
    g1, p1 = radial_profile(img, x, y, rmax_px=7.3, compiled=True)
    np.testing.assert_array_equal(g0, g1)
    np.testing.assert_allclose(p1, p0, rtol=1e-12)


@pytest.mark.parametrize("d_px", [20.0, 28.0])
def test_auto_never_returns_gap_features_on_small_light_field_disks(d_px):
    """Issue 19: light-field photo look (green disks with dark outlines and fringes on a bright
    background, JPEG 80) with small disks. The template of the given polarity locks onto the
    bright background between the disks (on the benchmark's 1077^2 frame at d = 20 px: 0 % of
    the disks found, median error 17.8 px); "auto" tests what each detector would keep against
    the rim support and takes the template of the opposite polarity. Targets as on the real
    frames: >= 95 % found within d/4, <= 3 % false, median error <= 0.03 d."""
    rng = np.random.default_rng(4)
    xy = random_pack(200, d_px, 16 * int(d_px), rng)
    size = 16 * int(d_px)
    img = synthetic.render_photo(xy[:, 0], xy[:, 1], d_px, shape=(size, size),
                                 look="lightfield", rng=rng, jpeg=80)
    info = {}
    f = locate_particles(img[None], particle_diameter_m=d_px * PX, pixel_size_m=PX, info=info)
    q = info["quality"]
    assert q["template"]["f_rim_supported"] < 0.1  # the failure is real (given polarity) ...
    assert info["detector"] == "template" and info["invert"] is True  # ... and avoided
    got = f[["x_px", "y_px"]].to_numpy()
    dist, _ = cKDTree(got).query(xy)
    d2, _ = cKDTree(xy).query(got)
    assert np.mean(dist < d_px / 4) >= 0.95
    assert np.mean(d2 >= d_px / 4) <= 0.03
    assert np.median(dist[dist < d_px / 4]) <= 0.03 * d_px
