"""PeGS's g^2 (sum of |grad G|^2 over the disk of radius r - 1 of the processed force image)
and the imaging mode (light field / darkfield).

References: a hand-written direct sum; the closed forms of a linear ramp (central differences
are exact: g^2 = |s|^2 x the pixel count) and of a Gaussian,
sum |grad G|^2 -> pi A^2 [1 - (1 + U) e^{-U}], U = R^2 / sigma^2, with its observed order of
convergence; the same loaded disks rendered light-field and darkfield; and, on the shared real
frames (never in the repository), the reference g2 of a PeGS-derived pipeline.
"""

import numpy as np
import pandas as pd
import pytest

from photoporo.experiment.photoelastic import particle_intensity
from photoporo.experiment.photoelastic.disk_radius import disk_radii
from photoporo.experiment.photoelastic.pegs import (
    PegsSettings,
    darkfield_equivalent,
    force_image,
    imadjust,
    imaging_mode,
    pegs_g2,
    summation_radii,
)


def _direct_sum(G, x, y, r):
    """Written out: every pixel within r - 1 of the rounded centre, central differences."""
    cx, cy = int(round(x)), int(round(y))
    total = 0.0
    for i in range(G.shape[0]):
        for j in range(G.shape[1]):
            if (i - cy) ** 2 + (j - cx) ** 2 <= (r - 1) ** 2:
                gx = (G[i, j + 1] - G[i, j - 1]) / 2.0
                gy = (G[i + 1, j] - G[i - 1, j]) / 2.0
                total += gx * gx + gy * gy
    return total


def test_pegs_g2_equals_a_direct_sum():
    rng = np.random.default_rng(3)
    G = rng.random((17, 19))
    for x, y, r in ((9.2, 8.4, 6.0), (8.6, 7.5, 5.0), (10.0, 9.0, 3.0)):
        got = pegs_g2(G, [x], [y], [r])[0]
        assert got == pytest.approx(_direct_sum(G, x, y, r), rel=1e-12)


def test_pegs_g2_off_frame_is_nan():
    G = np.ones((20, 20))
    out = pegs_g2(G, [2.0, 10.0], [10.0, 10.0], [6.0, 6.0])
    assert np.isnan(out[0]) and np.isfinite(out[1])


def test_pegs_g2_linear_ramp_is_slope_squared_times_pixel_count():
    rows, cols = np.mgrid[0:60, 0:60].astype(float)
    a, b = 0.013, -0.007
    G = a * cols + b * rows
    r = 20.0
    n_pix = sum(1 for i in range(-20, 21) for j in range(-20, 21) if i * i + j * j <= 19.0**2)
    got = pegs_g2(G, [30.0], [30.0], [r])[0]
    assert got == pytest.approx((a * a + b * b) * n_pix, rel=1e-12)


def _gaussian_error(sigma):
    R = 3.0 * sigma  # the disk of radius r - 1 = R
    n = int(2 * R + 8)
    c = n // 2
    rows, cols = np.mgrid[0:n, 0:n].astype(float)
    A = 0.8
    G = A * np.exp(-((cols - c) ** 2 + (rows - c) ** 2) / (2 * sigma**2))
    U = R**2 / sigma**2
    exact = np.pi * A**2 * (1.0 - (1.0 + U) * np.exp(-U))
    got = pegs_g2(G, [c], [c], [R + 1.0])[0]
    return abs(got / exact - 1.0)


def test_pegs_g2_gaussian_closed_form_second_order():
    """The discrete sum differs from the integral by O(1/sigma^2): central differences
    (and the pixel-count approximation of the disk, smaller here: the integrand is ~0 at
    the rim). Observed order between 1.8 and 2.2."""
    sigmas = np.array([4.0, 8.0, 16.0, 32.0])
    err = np.array([_gaussian_error(s) for s in sigmas])
    order = -np.diff(np.log(err)) / np.diff(np.log(sigmas))
    assert err[-1] < 2e-3
    assert np.all((order > 1.8) & (order < 2.2)), (err, order)


def test_imadjust_is_matlab_stretchlim_of_a_double_image():
    """MATLAB: stretchlim's limits are bins of a 65536-bin histogram, the low one the first bin
    whose cumulative fraction exceeds the low quantile, the high one the first that reaches the
    high quantile; imadjust maps them to 0 and 1, clipped. Values on the bin grid: exact."""
    x = (655.0 * np.arange(101) / 65535.0).reshape(1, -1)
    np.testing.assert_allclose(imadjust(x, (0.0, 1.0)), (x - 0) / x.max(), atol=1e-12)
    y = imadjust(x, (0.1, 0.9))  # cumulative 11/101 > 0.1 at x[10]; 91/101 >= 0.9 at x[90]
    np.testing.assert_allclose(y[0, 10:91], (x[0, 10:91] - x[0, 10]) / (x[0, 90] - x[0, 10]),
                               atol=1e-12)
    assert y[0, :10].max() == 0.0 and y[0, 90:].min() == 1.0
    flat = np.full((4, 4), 0.3)  # one bin: the limits are [0, 1]
    np.testing.assert_allclose(imadjust(flat), flat, atol=1e-12)


def test_force_image_is_pegs_formula():
    """G = imadjust(max((1 - g) - w (1 - r), 0)) of an 8-bit light-field frame."""
    rng = np.random.default_rng(0)
    rgb = rng.integers(0, 256, (30, 40, 3), dtype=np.uint8)
    s = PegsSettings(subtract_weight=0.3, contrast_limits=(0.02, 0.97))
    inv = 1.0 - rgb / 255.0
    ref = imadjust(np.maximum(inv[..., 1] - 0.3 * inv[..., 0], 0.0), (0.02, 0.97))
    np.testing.assert_allclose(force_image(rgb, mode="lightfield", settings=s), ref,
                               atol=1e-12)
    np.testing.assert_allclose(
        force_image(rgb, mode="darkfield",
                    settings=PegsSettings(force_channel="blue", subtract_channel=None)),
        imadjust(rgb[..., 2] / 255.0), atol=1e-12)


def test_force_image_gains_are_gsq_image_process():
    """Gsq_Method's image_process: rgb2hsv, saturation x 1.15, hsv2rgb, x 1.2, complement, all
    unclipped; here through the standard library's HSV conversion, pixel by pixel."""
    import colorsys

    rng = np.random.default_rng(1)
    rgb = rng.integers(0, 256, (12, 15, 3), dtype=np.uint8)
    out = np.empty(rgb.shape)
    for idx in np.ndindex(rgb.shape[:2]):
        h, sat, v = colorsys.rgb_to_hsv(*(rgb[idx] / 255.0))
        out[idx] = 1.2 * np.array(colorsys.hsv_to_rgb(h, 1.15 * sat, v))
    inv = 1.0 - out
    ref = imadjust(np.maximum(inv[..., 1] - 0.5 * inv[..., 0], 0.0))
    got = force_image(rgb, settings=PegsSettings(saturation_gain=1.15, exposure_gain=1.2))
    np.testing.assert_allclose(got, ref, atol=1e-9)
    assert not np.allclose(got, force_image(rgb))


@pytest.mark.parametrize("kw, name", [
    ({"subtract_weight": -0.5}, "subtract_weight"), ({"contrast_limits": (0.9, 0.1)},
                                                       "contrast_limits"),
    ({"force_channel": "purple"}, "force_channel"), ({"subtract_channel": "x"},
                                                     "subtract_channel"),
    ({"contrast_limits": (0.0, 1.5)}, "contrast_limits"), ({"radius": "big"}, "radius"),
    ({"saturation_gain": 0.0}, "saturation_gain"), ({"exposure_gain": np.inf}, "exposure_gain")])
def test_pegs_settings_one_line_errors(kw, name):
    with pytest.raises(ValueError, match=name) as e:
        PegsSettings(**kw)
    assert "\n" not in str(e.value) and "valid" in str(e.value)


# ---- each disk's own radius: synthetic disks of known radius --------------------------------
def _disks_of_radius(look, radii, *, seed=0, jpeg=False):
    """One disk per radius R (sub-pixel, area-sampled over 4 x 4 sub-pixels, blurred by a
    Gaussian of sigma 1 px, noise 2 counts), loaded (fringes N = 1.5 (rho/R)^2 (1 + 0.6 cos
    2 theta)). "lightfield": a grey disk (150) with dark fringes on a bright background (230),
    optionally JPEG-compressed (quality 75); "darkfield": a dim disk (45) with bright fringes
    on a dark background (8). Centres off the pixel grid."""
    from scipy import ndimage

    rng = np.random.default_rng(seed)
    pad = 12
    xs, x0 = [], pad
    for R in radii:
        xs.append(x0 + R + 0.37)
        x0 += 2 * R + pad
    H, W = int(2 * max(radii) + 2 * pad), int(x0)
    ys = [0.5 * H + 0.21 for _ in radii]
    k = 4
    rr, cc = np.mgrid[0:H * k, 0:W * k].astype(float)
    rr, cc = (rr + 0.5) / k - 0.5, (cc + 0.5) / k - 0.5
    bg, disk = (230.0, 150.0) if look == "lightfield" else (8.0, 45.0)
    img = np.full(rr.shape, bg)
    for x, y, R in zip(xs, ys, radii, strict=True):
        rho, th = np.hypot(cc - x, rr - y), np.arctan2(rr - y, cc - x)
        m = rho <= R
        fringe = np.sin(np.pi * 1.5 * (rho / R) ** 2 * (1 + 0.6 * np.cos(2 * th))) ** 2
        img[m] = (disk * (1 - 0.6 * fringe[m]) if look == "lightfield"
                  else disk + 150.0 * fringe[m])
    img = img.reshape(H, k, W, k).mean(axis=(1, 3))
    img = ndimage.gaussian_filter(img, 1.0) + rng.normal(0, 2.0, img.shape)
    img = np.clip(img, 0, 255).astype(np.uint8)
    if jpeg:
        import imageio.v3 as iio

        img = iio.imread(iio.imwrite("<bytes>", img, extension=".jpg", quality=75))
    return img, np.array(xs), np.array(ys)


@pytest.mark.parametrize("look, jpeg", [("lightfield", False), ("lightfield", True),
                                        ("darkfield", False)])
def test_disk_radii_of_known_disks_within_half_a_pixel(look, jpeg):
    """Radii 14.6-90.3 px from a nominal radius 8 % off (the size class's): within 0.5 px."""
    radii = np.array([14.6, 23.2, 37.8, 61.4, 90.3])
    img, xs, ys = _disks_of_radius(look, radii, jpeg=jpeg)
    got = disk_radii(img.astype(float), xs, ys, np.rint(radii * 1.08))
    np.testing.assert_allclose(got, radii, atol=0.5)
    got = disk_radii(img.astype(float), xs, ys, np.rint(radii * 0.92))
    np.testing.assert_allclose(got, radii, atol=0.5)


def test_summation_radii_cap_and_fallback():
    radii = np.array([23.2, 37.8])
    img, xs, ys = _disks_of_radius("lightfield", radii)
    nominal = np.array([22.0, 40.0])
    own = disk_radii(img.astype(float), xs, ys, nominal)
    np.testing.assert_allclose(summation_radii(img, xs, ys, nominal, "own"),
                               np.minimum(own, nominal))
    np.testing.assert_array_equal(summation_radii(img, xs, ys, [22.4, 39.6], "nominal"),
                                  [22.0, 40.0])
    # a centre whose rays all leave the frame: the nominal radius
    assert summation_radii(img, [-500.0], [-500.0], [30.0], "own")[0] == 30.0


# ---- light field and darkfield: the same loads, the same ranking ---------------------------
def _loaded_disks(mode, loads, *, d=40.0, seed=1):
    """Disks under known loads as photoelastic fringes: fringe order N = n_j (rho/R)^2 (1 +
    0.6 cos 2 theta); darkfield I = I0 sin^2(pi N) on a dark background, light field
    I = I0 cos^2(pi N) on a bright one (complementary polarisers). RGB uint8; the disk's red
    channel a little darker in light field (a coloured disk)."""
    rng = np.random.default_rng(seed)
    n = len(loads)
    cols = int(np.ceil(np.sqrt(n)))
    xs = 30 + (np.arange(n) % cols) * (d + 8)
    ys = 30 + (np.arange(n) // cols) * (d + 8)
    shape = (int(ys.max() + 30), int(xs.max() + 30))
    rr, cc = np.mgrid[0:shape[0], 0:shape[1]].astype(float)
    dark = np.zeros(shape)
    inside = np.zeros(shape, bool)
    R = d / 2
    for x, y, load in zip(xs, ys, loads, strict=True):
        rho = np.hypot(cc - x, rr - y)
        th = np.arctan2(rr - y, cc - x)
        m = rho <= R
        N = load * (rho / R) ** 2 * (1 + 0.6 * np.cos(2 * th))
        dark[m] = np.sin(np.pi * N[m]) ** 2
        inside |= m
    I0 = 220.0
    grey = I0 * dark if mode == "darkfield" else I0 * (1.0 - dark)
    if mode == "lightfield":
        grey[~inside] = I0  # the background transmits between parallel polarisers
    img = np.stack([grey * (0.8 if mode == "lightfield" else 1.0), grey, grey], axis=-1)
    img = np.clip(img + rng.normal(0, 1.0, img.shape), 0, 255).astype(np.uint8)
    return img, pd.DataFrame({"particle": np.arange(n), "frame": 0, "x_px": xs, "y_px": ys})


def test_lightfield_and_darkfield_give_the_same_ranking_and_report_the_mode():
    loads = np.array([0.3, 1.6, 0.8, 2.4, 0.1, 1.2, 2.0, 0.5, 3.0])
    ranks = {}
    for mode in ("darkfield", "lightfield"):
        img, pos = _loaded_disks(mode, loads)
        res = particle_intensity(img[None], pos, particle_diameter_m=40e-4, pixel_size_m=1e-4,
                                 channel="green", disk_fraction=0.9, imaging="auto",
                                 pegs=PegsSettings(subtract_channel=None))
        assert set(res["imaging"]) == {mode}
        ranks[mode] = {c: res[c].rank().to_numpy() for c in ("intensity", "G2", "G2_pegs")}
    for c in ("intensity", "G2", "G2_pegs"):
        np.testing.assert_array_equal(ranks["darkfield"][c], ranks["lightfield"][c])
    # the intensity grows with the load in both modes (not upside down); fringe order
    # 0.3 .. 3 mixes whole fringes, so only the loaded/unloaded ends are compared
    light, _ = _loaded_disks("lightfield", loads)
    res = particle_intensity(light[None], _loaded_disks("lightfield", loads)[1],
                             particle_diameter_m=40e-4, pixel_size_m=1e-4, channel="green",
                             disk_fraction=0.9, imaging="lightfield")
    lo, hi = res["intensity"].to_numpy()[[4, 0]]  # loads 0.1 and 0.3
    assert hi > lo
    wrong = particle_intensity(light[None], _loaded_disks("lightfield", loads)[1],
                               particle_diameter_m=40e-4, pixel_size_m=1e-4, channel="green",
                               disk_fraction=0.9, imaging="darkfield")
    assert set(wrong["imaging"]) == {"darkfield"}  # what was used is always reported
    assert wrong["intensity"].to_numpy()[4] > wrong["intensity"].to_numpy()[0]


def test_imaging_mode_of_the_two_renderings():
    loads = [0.5, 1.0, 1.5, 2.0]
    for mode in ("darkfield", "lightfield"):
        img, pos = _loaded_disks(mode, loads)
        assert imaging_mode(img[..., 1], pos["x_px"], pos["y_px"], 20.0) == mode


def test_darkfield_equivalent_complements_light_field():
    i = np.array([0.0, 100.0, 255.0])
    np.testing.assert_allclose(darkfield_equivalent(i, "lightfield", 255.0), [255, 155, 0])
    np.testing.assert_allclose(darkfield_equivalent(i, "darkfield", 255.0), i)
    with pytest.raises(ValueError, match="mode"):
        darkfield_equivalent(i, "brightfield", 255.0)


def test_particle_intensity_imaging_error_names_it():
    with pytest.raises(ValueError, match="imaging = 'sideways'"):
        particle_intensity(np.zeros((1, 10, 10)), pd.DataFrame(
            {"particle": [0], "frame": [0], "x_px": [5.0], "y_px": [5.0]}),
            particle_diameter_m=4e-4, pixel_size_m=1e-4, imaging="sideways")


# ---- the shared real frames: that pipeline's own g2 ------------------------------------------
PX = 1e-4  # any pixel size: diameters are given in px through it [m/px]


def _reference_pegs(name):
    """The PegsSettings the shared reference ``name`` was processed with (real_frames), or
    None (PeGS's defaults) where unknown."""
    from real_frames import REFERENCE_PEGS

    return PegsSettings(**REFERENCE_PEGS[name]) if name in REFERENCE_PEGS else None


@pytest.mark.parametrize("name", ["brightness_adjusted_1", "brightness_adjusted_2",
                                  "test1", "color_comp", "color_comp2"])
def test_reference_g2_reproduced_at_the_reference_circles(name):
    """Frames processed as their reference was (real_frames.REFERENCE_PEGS: PeGS's as SOURCE.md
    documents, Gsq_Method's image_process gains for the color_comp frames): our G2_pegs at
    that pipeline's circles is its g2 to 1e-3 (JPEG decoding is the only difference allowed
    for)."""
    from real_frames import read_frame, read_truth

    t, img = read_truth(name), read_frame(name)
    assert imaging_mode(img.mean(axis=-1), t["x"], t["y"], t["r_px"]) == "lightfield"
    g = pegs_g2(force_image(img, mode="lightfield", settings=_reference_pegs(name)),
                t["x"], t["y"], t["r_px"])
    np.testing.assert_allclose(g, t["g2"], rtol=1e-3)


def _own_detection_g2(name, pegs=None):
    from real_frames import nominal_diameters_px, read_frame, read_truth, score

    from photoporo.experiment import locate_particles

    t, img = read_truth(name), read_frame(name)
    ds = nominal_diameters_px(t)
    f = locate_particles(img[None], particle_diameter_m=[d * PX for d in ds], pixel_size_m=PX)
    f["particle"] = np.arange(len(f))
    res = particle_intensity(img[None], f, particle_diameter_m=ds[0] * PX, pixel_size_m=PX,
                             channel="green", pegs=pegs)
    s = score(f["x_px"], f["y_px"], t)  # each disk judged by its own class diameter
    assert s["found"] >= 0.95, s
    g = res["G2_pegs"].to_numpy()[s["idx"]][s["ok"]]
    return g, t["g2"].to_numpy()[s["ok"]], set(res["imaging"])


@pytest.mark.parametrize("name", [
    "test2_1",
    "color_comp",
    pytest.param("color_comp2", marks=pytest.mark.xfail(
        strict=True, reason="3 disks, one swap (0.5); at the reference circles exact (1e-15). "
                            "Our centres are 3.0-4.1 px (<= 0.016 d) off theirs; g2 changes by "
                            "+9-20 %/-8-15 % per px of radius (the dark outline is bright in G): "
                            "disk 2 gives 177 at r = 129 (nominal) vs 126 at its r = 126, "
                            "beyond disk 1's 143 (our centres with the reference radii: 1.0)")),
    pytest.param("video_trial", marks=[pytest.mark.slow, pytest.mark.xfail(
        strict=True, reason="0.61 (0.64 with Gsq's gains); the reference g2 is reproduced by "
                            "neither processing even at its circles (rank 0.80 / 0.83, g2 "
                            "ratio 0.32-158): processed otherwise. Its radii (81-87 px on one "
                            "size, rank 0.43 with its g2) count too: g2 +23 %/-15 % per px; at "
                            "its centres with one radius (86) 0.58")])])
def test_g2_rank_correlation_with_own_detection(name):
    """Spearman rank correlation >= 0.9 (issue 19) between G2_pegs at our own detections
    (each disk's own measured radius, capped by its class's) and that pipeline's g2, on the
    frames with >= 3 disks and g2; the force image processed as that reference's was where it
    is known (real_frames.REFERENCE_PEGS), else PeGS's."""
    from scipy.stats import spearmanr

    g, ref, modes = _own_detection_g2(name, _reference_pegs(name))
    assert modes == {"lightfield"}
    assert spearmanr(g, ref).statistic >= 0.9


def test_imaging_mode_of_every_shared_frame_is_light_field():
    """SOURCE.md: all shared frames are light-field photographs (bright or dark backgrounds
    outside the cell); the mode is decided at the reference circles on the grey channel."""
    from real_frames import FRAMES, read_frame, read_truth

    from photoporo.experiment.frames import select_channel

    for name in FRAMES:
        t, img = read_truth(name), read_frame(name)
        assert imaging_mode(select_channel(img, "gray"), t["x"], t["y"], t["r_px"]) == \
            "lightfield", name
