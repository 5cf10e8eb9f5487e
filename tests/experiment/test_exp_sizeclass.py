"""profile_class returns an index into the diameters as given, in any order."""

import numpy as np
import pytest
from independent_frames import draw, random_pack_sizes

from photoporo.experiment.detection.sizeclass import profile_class


@pytest.mark.parametrize("order", [(0, 1), (1, 0)])
def test_size_class_indexes_the_diameters_in_the_order_given(order):
    """The classes of a bidisperse scikit-image frame (independent drawing, known sizes) come
    back as indices into ``diameters_px`` as passed: >= 99 % right for the ascending and the
    descending order. locate_particles always passes them sorted, so a class indexed in sorted
    order went unseen (mutation test); the function's contract is "any order"."""
    sizes = np.array([20.0, 30.0])
    rng = np.random.default_rng(7)
    xy, d_true = random_pack_sizes(60, sizes, 8 * 30, rng)
    img = draw(xy, d_true, 8 * 30, "flat", rng).astype(float)
    given = sizes[list(order)]
    cls = profile_class(img, xy[:, 0], xy[:, 1], given)
    assert np.mean(given[cls] == d_true) >= 0.99
