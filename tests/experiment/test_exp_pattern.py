"""The plane model's pattern metrics on brightfield masks (photoporo.experiment.pattern).

References: a star r <= R_f (0.6 + 0.4 cos n theta) has n invaded arcs on every circle with
0.2 R_f < r < R_f, so n on the probe circle at 2/3 R_f (closed form); the Sierpinski carpet's
box-counting dimension is log 8 / log 3 and a straight line's 1; and the model's own metrics of
a polar-grid field must equal the image metrics of that field drawn as a photograph.
"""

import math

import numpy as np
import pytest

from photoporo.experiment import image_pattern_metrics, invasion_front, synthetic
from photoporo.plane.grid import PolarGrid
from photoporo.plane.metrics import box_counting_dimension, finger_count, raster


def _star(n, size, centre, R_f, phase=0.0):
    yy, xx = np.indices((size, size))
    th = np.arctan2(yy - centre[1], xx - centre[0])
    return np.hypot(xx - centre[0], yy - centre[1]) <= R_f * (0.6 + 0.4 * np.cos(n * th + phase))


@pytest.mark.parametrize(("n", "size", "centre", "R_f", "phase"), [
    (3, 401, (200.0, 200.0), 180.0, 0.0),
    (5, 640, (301.7, 322.2), 250.0, 0.4),  # off-centre, a fractional centre
    (8, 900, (450.0, 430.0), 400.0, 1.3),
    (13, 500, (250.5, 249.5), 240.0, 2.0),
])
def test_star_has_n_fingers(n, size, centre, R_f, phase):
    mask = _star(n, size, centre, R_f, phase)
    m = image_pattern_metrics(mask, centre_px=centre, pixel_size_m=1e-4)
    assert m["finger_count"] == n
    assert 1.0 < m["fractal_dimension"] < 2.0


def test_disk_is_compact_and_empty_is_nan():
    yy, xx = np.indices((301, 301))
    disk = np.hypot(xx - 150, yy - 150) <= 120
    m = image_pattern_metrics(disk, centre_px=(150, 150), pixel_size_m=2e-4)
    assert m["finger_count"] == 0
    assert m["fractal_dimension"] == pytest.approx(2.0, abs=0.1)  # a disk in its square raster
    empty = image_pattern_metrics(np.zeros((50, 50), bool), centre_px=(25, 25),
                                  pixel_size_m=1e-4)
    assert empty["finger_count"] == 0 and math.isnan(empty["fractal_dimension"])


def _carpet(k):
    a = np.ones((1, 1), bool)
    for _ in range(k):
        z = np.zeros_like(a)
        a = np.block([[a, a, a], [a, z, a], [a, a, a]])
    return a


@pytest.mark.parametrize("k", [5, 6])
def test_box_counting_against_closed_forms(k):
    """Sierpinski carpet: log 8 / log 3 = 1.893 within 0.03 (the bias of dyadic boxes on a
    triadic set); a straight line: 1."""
    c = _carpet(k)
    n = c.shape[0] - c.shape[0] % 8
    assert box_counting_dimension(c[:n, :n]) == pytest.approx(math.log(8) / math.log(3), abs=0.03)
    line = np.zeros((256, 256), bool)
    line[100, :] = True
    assert box_counting_dimension(line) == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize(("n_lobes", "N", "M"), [(4, 32, 64), (6, 48, 128), (9, 40, 96)])
def test_image_metrics_equal_the_models_on_the_same_pattern(n_lobes, N, M):
    """A lobed invaded field on the plane model's polar grid: its finger count by the model and
    by the photograph of it (drawn at 1024 px) are equal, their fractal dimensions within 0.02."""
    g = PolarGrid(4e-3, 53e-3, N, M)
    r_f = g.r0 + 30e-3 * (0.6 + 0.4 * np.cos(n_lobes * g.theta + 0.3))
    invaded = g.radial.r[:, None] <= r_f[None, :]
    n_px = 1024
    photo = raster(g, invaded, n=n_px) > 0.5
    m = image_pattern_metrics(photo, centre_px=((n_px - 1) / 2, (n_px - 1) / 2),
                              pixel_size_m=2 * g.R / n_px, port_radius_m=g.r0, cell_radius_m=g.R)
    assert finger_count(g, invaded) == n_lobes
    assert m["finger_count"] == n_lobes
    D_model = box_counting_dimension(raster(g, invaded) > 0.5)
    assert m["fractal_dimension"] == pytest.approx(D_model, abs=0.02)


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="pixel_size_m = 0"):
        image_pattern_metrics(np.ones((4, 4), bool), centre_px=(2, 2), pixel_size_m=0.0)
    with pytest.raises(ValueError, match="2-D invaded-region mask"):
        image_pattern_metrics(np.ones((2, 4, 4), bool), centre_px=(2, 2), pixel_size_m=1e-4)


def test_invasion_front_reports_the_pattern(rng):
    """The synthetic experiment's circular front: no fingers, a compact dimension."""
    exp = synthetic.synthetic_experiment(synthetic.uniform_dilation(0.0), amplitudes=[0] * 2,
                                         invasion_radii_m=[0.0, 12e-3], pixel_size_m=2e-4,
                                         cell_radius_m=0.02, rng=rng)
    front = invasion_front(exp.brightfield, centre_px=exp.centre_px, pixel_size_m=2e-4,
                           frame_rate_hz=10.0, particle_diameter_m=2e-3, cell_radius_m=0.02)
    assert list(front["finger_count"]) == [0, 0]
    assert math.isnan(front.loc[0, "fractal_dimension"])
    assert 1.8 < front.loc[1, "fractal_dimension"] <= 2.05
