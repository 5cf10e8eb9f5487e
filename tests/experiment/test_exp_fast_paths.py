"""The fast paths of the analysis (benchmarks/bench_analysis.py) equal their references.

Each replaced algorithm is checked against the one it replaced or an independent
implementation, on inputs that exercise the edges (particles off the frame and on its border,
partial blocks, non-integer radii): exactly where the arithmetic is integer or a selection,
to round-off (1e-12 relative to the values' scale) where only the summation order changed.
"""

import numpy as np
import pytest
from scipy import ndimage

from photoporo.experiment.photoelastic.chains import (
    block_majority,
    block_mean,
    pack_mask,
    pack_mask_edt,
    polar_axes,
    upsample,
)
from photoporo.experiment.radial import pixel_radii_m, radial_average_image


@pytest.mark.parametrize(("shape", "d", "reach"), [((97, 131), 20.0, 0.75),
                                                    ((64, 64), 7.3, 0.75),
                                                    ((80, 50), 13.33, 0.5),
                                                    ((40, 40), 2.0, 0.75)])
def test_pack_mask_equals_distance_transform(shape, d, reach):
    """Drawn disks = the Euclidean distance transform of the seed pixels, pixel for pixel
    (seeds inside, on the border and off the frame, which are clipped onto it)."""
    rng = np.random.default_rng(3)
    x = rng.uniform(-10, shape[1] + 10, 60)
    y = rng.uniform(-10, shape[0] + 10, 60)
    x[:3], y[:3] = [0.0, shape[1] - 1.0, 0.49], [0.0, shape[0] - 1.0, 5.5]
    fast = pack_mask(shape, x, y, particle_diameter_px=d, reach=reach)
    ref = pack_mask_edt(shape, x, y, particle_diameter_px=d, reach=reach)
    assert fast.dtype == bool and fast.shape == shape
    assert np.array_equal(fast, ref)
    assert 0 < fast.sum() < fast.size


def test_block_mean_and_majority_equal_the_reshaped_mean():
    """Strided block sums = numpy's mean over (f, f) blocks of the zero-padded image (1e-12)
    and the integer majority = that mean of the mask above 0.5 (exactly)."""
    rng = np.random.default_rng(4)
    for shape, f in [((53, 70), 2), ((53, 70), 5), ((40, 40), 4), ((7, 9), 3)]:
        img = rng.normal(size=shape)
        Hp, Wp = -(-shape[0] // f) * f, -(-shape[1] // f) * f
        pad = np.zeros((Hp, Wp))
        pad[: shape[0], : shape[1]] = img
        ref = pad.reshape(Hp // f, f, Wp // f, f).mean(axis=(1, 3))
        assert np.max(np.abs(block_mean(img, f) - ref)) < 1e-12
        mask = rng.random(shape) < 0.5
        mpad = np.zeros((Hp, Wp))
        mpad[: shape[0], : shape[1]] = mask
        mref = mpad.reshape(Hp // f, f, Wp // f, f).mean(axis=(1, 3)) > 0.5
        assert np.array_equal(block_majority(mask, f), mref)


@pytest.mark.parametrize(("f", "shape"), [(2, (41, 37)), (5, (50, 63)), (3, (9, 10))])
def test_upsample_is_bilinear_interpolation(f, shape):
    """Separable upsampling = scipy's bilinear interpolation (map_coordinates, order 1,
    nearest) at the block-centre coordinates (i + 0.5) / f - 0.5, to 1e-12."""
    rng = np.random.default_rng(5)
    small = rng.normal(size=(-(-shape[0] // f), -(-shape[1] // f)))
    rows, cols = np.indices(shape, dtype=float)
    coords = [np.clip((rows + 0.5) / f - 0.5, 0, small.shape[0] - 1),
              np.clip((cols + 0.5) / f - 0.5, 0, small.shape[1] - 1)]
    ref = ndimage.map_coordinates(small, coords, order=1, mode="nearest")
    keep = rng.random(shape) < 0.7
    for compiled in (True, False):
        assert np.max(np.abs(upsample(small, f, shape, compiled=compiled) - ref)) < 1e-12
        masked = upsample(small, f, shape, keep=keep, compiled=compiled)
        assert np.array_equal(masked[~keep], np.zeros((~keep).sum()))
        assert np.max(np.abs(masked[keep] - ref[keep])) < 1e-12


def test_disk_means_equal_the_numpy_reference():
    """Compiled disk means = the numpy stencil gather (1e-12 relative), with disks partly
    and wholly off the frame (NaN) and several radii."""
    from photoporo.experiment.photoelastic.intensity import sample_disks

    rng = np.random.default_rng(11)
    img = rng.normal(100.0, 30.0, (60, 80))
    x = np.r_[rng.uniform(0, 80, 50), -0.4, 79.6, -30.0]
    y = np.r_[rng.uniform(0, 60, 50), 10.0, 59.4, -30.0]
    for radius in (0.5, 3.3, 7.0, 12.5):
        fast = sample_disks(img, x, y, radius_px=radius)
        ref = sample_disks(img, x, y, radius_px=radius, compiled=False)
        assert np.array_equal(np.isnan(fast), np.isnan(ref)) and np.isnan(fast[-1])
        ok = ~np.isnan(ref)
        assert np.max(np.abs(fast[ok] - ref[ok])) < 1e-12 * np.abs(ref[ok]).max()


def test_cached_geometry_follows_the_centre():
    """The per-geometry caches (pixel bins, polar axes) are keyed by shape and centre: a
    second centre gets its own radii, and the radial average equals a direct loop."""
    img = np.random.default_rng(6).normal(size=(30, 40))
    edges = np.array([0.0, 3.0, 7.0, 12.0, 20.0])
    for centre in [(10.0, 12.0), (25.5, 3.25), (10.0, 12.0)]:
        rho, er_r, er_c = polar_axes(img.shape, *centre)
        r = pixel_radii_m(img.shape, centre_px=centre, pixel_size_m=1.0)
        assert np.array_equal(rho, r)
        assert np.allclose(np.hypot(er_r, er_c)[rho > 0], 1.0, atol=1e-14, rtol=0)
        out = radial_average_image(img, centre_px=centre, pixel_size_m=1.0, bin_edges_m=edges)
        for k in range(len(edges) - 1):
            sel = (r >= edges[k]) & (r < edges[k + 1])
            assert out["value_count"][k] == sel.sum()
            assert abs(out["value_mean"][k] - img[sel].mean()) < 1e-12


def _random_frames(rng, n=400, box=80.0, jitter=0.8, drop=0.05):
    """Two frames of random points (mean spacing 4): a uniform shift plus a per-point jitter
    comparable to the search range (so many candidate subnets have several members), some
    points dropped from each frame."""
    a = rng.uniform(0, box, (n, 2))
    b = a + [0.3, -0.2] + rng.normal(0, jitter, a.shape)
    ka, kb = rng.random(n) > drop, rng.random(n) > drop
    return a[ka], b[kb]


@pytest.mark.parametrize("seed", range(4))
def test_link_pair_fast_equals_trackpy(seed):
    """Linking single-pair components directly and the rest with trackpy = trackpy on all
    points (exactly the same partner for every point), with hundreds of multi-member
    subnets, unmatched points on both sides, and a pair at the search range."""
    from photoporo.experiment.linking import link_pair

    rng = np.random.default_rng(seed)
    a, b = _random_frames(rng)
    sr = 2.0
    b[0] = a[0] + [sr - 1e-9, 0.0]  # at the range: trackpy queries within sr + 1e-7
    fast = link_pair(a, b, sr)
    ref = link_pair(a, b, sr, fast=False)
    assert np.array_equal(fast, ref)
    dist = np.hypot(*(a[:, None] - b[None]).transpose(2, 0, 1))
    multi = ((dist < sr).sum(axis=1) > 1).sum()
    assert multi > 50 and (ref >= 0).sum() > 0.8 * len(b) and (ref < 0).any()


def test_stored_first_links_give_the_same_tracks(monkeypatch):
    """Re-using the search range's first links (when the live particles are exactly the
    previous frame's) = recomputing every prediction, with and without a lost particle."""
    import pandas as pd

    from photoporo.experiment import linking
    from photoporo.experiment.linking import _link_predicted, estimate_search_range

    rng = np.random.default_rng(7)
    g = np.arange(12) * 10.0
    x0 = np.array(np.meshgrid(g, g)).reshape(2, -1).T + rng.normal(0, 1.0, (144, 2))
    rows = []
    for f in range(4):
        xy = x0 * (1 + 0.002 * f) + [0.4 * f, -0.2 * f] + rng.normal(0, 0.05, x0.shape)
        keep = np.ones(len(xy), bool)
        if f == 2:
            keep[5] = False  # lost in frame 2: frame 3's live set is not frame 2's
        rows.append(pd.DataFrame({"frame": f, "x_px": xy[keep, 0], "y_px": xy[keep, 1]}))
    df = pd.concat(rows, ignore_index=True)
    frames = np.arange(4)
    links: dict = {}
    sr = estimate_search_range(df, particle_diameter_px=10.0, first_links=links)
    assert len(links) == 3
    calls = []
    original = linking.first_link
    monkeypatch.setattr(linking, "first_link", lambda *a: calls.append(1) or original(*a))
    a = _link_predicted(df, frames, sr, 1, 10.0, first_links=links)
    assert len(calls) == 1  # frames 1, 2 re-use theirs; frame 3's live set differs
    b = _link_predicted(df, frames, sr, 1, 10.0, first_links=None, fast=False)
    assert a.equals(b)
    assert a.groupby("particle").size().max() == 4 and a["particle"].nunique() == 144


def test_correlate_equals_padded_fftconvolve():
    """The circular correlation of I - median at a fast FFT size plus median x sum(kernel)
    = padding with the median and scipy.signal.fftconvolve (1e-10 of the map's scale), for
    zero-mean templates and for a kernel of ones (the local norm's)."""
    from photoporo.experiment.detection.detect import (
        correlate,
        correlate_reference,
        flat_disk_kernel,
    )

    rng = np.random.default_rng(8)
    for shape, kernel in [((97, 131), flat_disk_kernel(20.0)), ((64, 50), flat_disk_kernel(7.0)),
                          ((40, 41), np.ones((9, 9))), ((30, 30), rng.normal(size=(5, 5))),
                          ((12, 20), flat_disk_kernel(30.0))]:  # kernel > frame
        img = rng.uniform(0, 255, shape)
        img[:5] = 0.0  # a dark band on the edge: the extension by the median matters
        ref = correlate_reference(img, kernel)
        scale = np.abs(ref).max()
        assert np.max(np.abs(correlate(img, kernel) - ref)) < 1e-10 * scale
        assert np.max(np.abs(correlate(img, kernel, median=float(np.median(img))) - ref)) \
            < 1e-10 * scale


def test_window_maxima_equal_the_maximum_filter():
    """The compiled window maxima = (map == maximum_filter(map, 2m+1, nearest)) & (map >
    threshold), pixel for pixel, on smooth maps with plateaus, ties and border maxima."""
    from photoporo.experiment.detection.detect_numba import window_maxima

    rng = np.random.default_rng(9)
    for m in (1, 3, 8):
        a = ndimage.gaussian_filter(rng.normal(size=(120, 97)), 3.0)
        a = np.round(a, 2)  # plateaus and ties
        a[0, 0] = a.max() + 1.0  # a maximum in the corner
        thr = float(np.percentile(a, 60))
        ref = (a == ndimage.maximum_filter(a, size=2 * m + 1, mode="nearest")) & (a > thr)
        got = window_maxima(a, m, thr)
        assert np.array_equal(got, ref)
        assert ref.sum() > 3


def test_trackpy_python_engine_equals_numba():
    """The automatic detector choice runs trackpy's python engine on the first frame (no
    compilation): the same features as its numba engine (1e-12)."""
    from photoporo.experiment import synthetic
    from photoporo.experiment.detection.locate import _locate_trackpy

    exp = synthetic.synthetic_experiment(synthetic.uniform_dilation(0.0), amplitudes=[0.0],
                                         cell_radius_m=8e-3, colour=False,
                                         rng=np.random.default_rng(10))
    img = exp.brightfield[0].astype(float)
    kw = {"invert": False, "minmass": None, "diameter_px": None, "separation_px": None,
          "percentile": 64.0}
    a = _locate_trackpy(img, 20.0, **kw, engine="python")
    b = _locate_trackpy(img, 20.0, **kw, engine="numba")
    assert len(a) == len(b) > 30
    for c in ("x_px", "y_px", "mass", "size_px", "ecc", "signal"):
        assert np.max(np.abs(a[c].to_numpy() - b[c].to_numpy())) < 1e-12 * max(
            1.0, np.abs(b[c].to_numpy()).max())


def test_trackpy_import_leaves_ipython_importable():
    """The quiet trackpy import hides IPython only while trackpy imports (in a fresh
    interpreter): afterwards trackpy picked the plain log handler and IPython imports."""
    import os
    import subprocess
    import sys

    code = ("import sys; from photoporo.experiment.trackpy_import import trackpy_module; "
            "tp = trackpy_module(); assert 'IPython' not in sys.modules; "
            "import trackpy.utils as u; assert not u.use_ipython_handler; "
            "import importlib.util; assert importlib.util.find_spec('IPython') is None or "
            "__import__('IPython') is not None; print('ok')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=os.environ.copy(), timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


def test_compiled_radial_average_equals_bincount():
    """The compiled per-bin sums = numpy's bincount route (1e-12 relative; the same sums in
    the same order), with NaN pixels, a mask, pixels beyond the last edge and empty bins."""
    rng = np.random.default_rng(12)
    img = rng.normal(5.0, 2.0, (50, 70))
    img[rng.random(img.shape) < 0.1] = np.nan
    mask = rng.random(img.shape) < 0.8
    edges = np.array([0.0, 0.5, 1.0, 2.0, 3.0, 3.05, 4.0, 9.0, 10.0])  # the last: empty
    for m in (None, mask):
        kw = {"centre_px": (20.3, 31.7), "pixel_size_m": 0.1, "bin_edges_m": edges, "mask": m}
        fast = radial_average_image(img, **kw)
        ref = radial_average_image(img, **kw, compiled=False)
        assert np.array_equal(fast["value_count"], ref["value_count"])
        assert (ref["value_count"] == 0).any() and (ref["value_count"] > 100).any()
        for c in ("value_mean", "value_std"):
            a, b = fast[c].to_numpy(), ref[c].to_numpy()
            assert np.array_equal(np.isnan(a), np.isnan(b))
            ok = ~np.isnan(b)
            assert np.max(np.abs(a[ok] - b[ok])) < 1e-12 * np.abs(b[ok]).max()
