"""The rim detector (circular Hough on an edge map, refined on rays) against known centres.

Synthetic photographs with the looks that defeated the interior-based detection on real
frames (light-field disks with dark asymmetric fringes, scratches, dark interiors, JPEG at
quality 60): every disk found within d/4, no false detection, and a median centre error below
0.1 px at d = 80 px. The ray fit fits a circle through 72 sub-pixel rim points; with sensor
noise 3 counts against an outline step of ~150 counts each point is good to ~0.1 px, so the
centre is good to ~0.1 / sqrt(72 / 2) ~ 0.02 px; JPEG and scratches add outliers the trimmed
fit drops (measured 0.004-0.017 px): 0.1 px leaves a margin of 5 and is 10 x below the 0.03 d
target of issue 19.
"""

import numpy as np
import pytest
from independent_frames import random_pack
from scipy.spatial import cKDTree

from photoporo.cli.analyze_options import RIM_DEFAULTS
from photoporo.experiment import locate_particles, synthetic
from photoporo.experiment.detection.rim import RimSettings, detect_rims, rim_support
from photoporo.experiment.detection.rimfit import N_RAYS, _fit_circles
from photoporo.experiment.plausibility import check_features

PX = 1e-4  # [m/px]


def _pack(d_px=80, size=900, seed=1):
    return random_pack(60, d_px, size, np.random.default_rng(seed))


@pytest.mark.parametrize("jpeg", [None, 60])
@pytest.mark.parametrize("look", synthetic.PHOTO_LOOKS)
def test_photo_looks_every_disk_sub_pixel(look, jpeg):
    d, size = 80, 900
    xy = _pack(d, size)
    img = synthetic.render_photo(xy[:, 0], xy[:, 1], d, shape=(size, size), look=look,
                                 rng=np.random.default_rng(2), jpeg=jpeg)
    info = {}
    f = locate_particles(img[None], particle_diameter_m=d * PX, pixel_size_m=PX, info=info)
    got = f[["x_px", "y_px"]].to_numpy()
    dist, _ = cKDTree(got).query(xy)
    back, _ = cKDTree(xy).query(got)
    assert info["detector"] == "rim"
    assert np.mean(dist < d / 4) == 1.0
    assert np.mean(back > d / 4) == 0.0
    assert np.median(dist) < 0.1


def test_circle_fit_exact_on_exact_rim_points():
    """Rim points exactly on circles: the Kasa fit returns them to round-off (1e-9 px)."""
    rng = np.random.default_rng(0)
    n = 5
    xc, yc, rc = rng.uniform(50, 100, n), rng.uniform(50, 100, n), rng.uniform(10, 40, n)
    x0, y0 = xc + rng.uniform(-3, 3, n), yc + rng.uniform(-3, 3, n)  # ray origins off centre
    th = np.linspace(0, 2 * np.pi, N_RAYS, endpoint=False)
    # distance along each ray from (x0, y0) to the circle: solve |p0 + t e - c| = r
    ex, ey = np.cos(th)[None], np.sin(th)[None]
    bx, by = (x0 - xc)[:, None], (y0 - yc)[:, None]
    b = bx * ex + by * ey
    t = -b + np.sqrt(b**2 - (bx**2 + by**2 - rc[:, None] ** 2))
    x, y, r = _fit_circles(x0, y0, rc, t, np.full(n, 1.0))
    assert np.max(np.abs(x - xc)) < 1e-9
    assert np.max(np.abs(y - yc)) < 1e-9
    assert np.max(np.abs(r - rc)) < 1e-9


def test_rim_support_one_on_the_disk_low_off_it():
    """A lone sharp disk: support 1 about its centre, below the threshold d/4 away
    (a feature on the rim, as trackpy's small mask gives)."""
    xy = np.array([[100.3, 99.6]])
    img = synthetic.render_photo(xy[:, 0], xy[:, 1], 80, shape=(200, 200), look="scratched",
                                 rng=np.random.default_rng(3))[..., 0].astype(float)
    on = rim_support(img, xy[:, 0], xy[:, 1], 40.0)
    off = rim_support(img, xy[:, 0] + 20, xy[:, 1], 40.0)
    assert on[0] == 1.0
    assert off[0] < RimSettings().min_rim_support


def test_bidisperse_classes_from_fitted_radius():
    """Two classes 151 / 190 px apart by 25 % (the real bidisperse photo's): every disk gets
    its class from its fitted radius."""
    rng = np.random.default_rng(4)
    xy, ds = [], []
    for r0 in range(2):
        for c0 in range(4):
            d = 151.0 if (r0 + c0) % 2 else 190.0
            xy.append((120 + 200 * c0 + rng.uniform(-3, 3), 120 + 200 * r0 + rng.uniform(-3, 3)))
            ds.append(d)
    xy, ds = np.array(xy), np.array(ds)
    img = synthetic.render_photo(xy[:, 0], xy[:, 1], ds, shape=(440, 840), look="lightfield",
                                 rng=rng, jpeg=70)[..., 0]
    res = detect_rims(img, [151.0, 190.0])
    dist, idx = cKDTree(np.c_[res["x_px"], res["y_px"]]).query(xy)
    assert np.all(dist < 1.0)
    assert np.array_equal(res["size_class"][idx], (ds > 170).astype(int))


def test_cli_defaults_are_the_settings_defaults():
    import dataclasses

    assert RIM_DEFAULTS == dataclasses.asdict(RimSettings())


@pytest.mark.parametrize(("field", "value"), [
    ("min_rim_support", 0.0), ("min_rim_support", 1.5), ("max_overlap", 1.0),
    ("max_overlap", -0.1), ("min_inside", 0.0), ("rim_tolerance", 0.3),
    ("radius_tolerance", 0.5), ("hough_threshold", 1.0), ("min_edge_percentile", 100.0),
    ("downsample_d_px", 8.0), ("min_rim_support", float("nan")),
])
def test_settings_bad_values_name_the_field(field, value):
    with pytest.raises(ValueError, match=f"^{field} = .* out of range; valid range is"):
        RimSettings(**{field: value})


def test_warnings_never_recommend_the_detector_in_use():
    import pandas as pd

    f = pd.DataFrame({"frame": 0, "x_px": [10.0, 30.0, 50.0, 70.0], "y_px": 10.0,
                      "d_m": 20 * PX, "rim_support": [0.1, 0.2, 0.9, 0.95]})
    for det in ("template", "trackpy", "rim"):
        w = check_features(f, pixel_size_m=PX, detector=det)["warnings"]
        centring = [s for s in w if s.startswith("centring")]
        assert centring, det
        assert f"--detector {det}" not in centring[0]
        if det == "rim":
            assert "--min-rim-support" in centring[0]
