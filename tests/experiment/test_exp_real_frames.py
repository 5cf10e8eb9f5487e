"""Detection on real photographs from another lab (shared data, never in the repository).

Targets (issue 19), run blind with the nominal diameter(s) only, positions from our own
detection: >= 95 % of the reference disks found within d/4, <= 3 % false positives, median
centre error <= 0.03 d, size classes right for >= 95 %. The reference is that pipeline's
``imfindcircles`` answer, not ground truth (tests/experiment/real_frames.py removes the circles
SOURCE.md and the photo show are not disks). static_IMG_0765's reference labels only part of
the disks in view, so its false positives cannot be counted there (only its recall and size
classes are asserted). The tolerances are the issue's, not fitted to these frames.
"""

import numpy as np
import pytest
from real_frames import FRAMES, nominal_diameters_px, read_frame, read_truth, score

from photoporo.experiment import locate_particles

PX = 1e-4  # any pixel size: the diameters are given in px through it [m/px]
SMALL = [n for n in FRAMES if n not in ("static_IMG_0765", "video_trial")]


def _locate(name, **kw):
    t = read_truth(name)
    ds = nominal_diameters_px(t)
    info = {}
    f = locate_particles(read_frame(name)[None], particle_diameter_m=[d * PX for d in ds],
                         pixel_size_m=PX, channel="auto", info=info, **kw)
    return t, ds, f, info


@pytest.mark.parametrize("name", SMALL)
def test_small_real_frames_every_target(name):
    t, ds, f, info = _locate(name)
    s = score(f["x_px"], f["y_px"], t)
    assert s["found"] >= 0.95, (s, info)
    assert s["false"] <= 0.03, (s, info)
    assert s["median_error_d"] <= 0.03, s
    if len(ds) > 1:
        pred = f["size_class"].to_numpy()[s["idx"]][s["ok"]]
        assert np.mean(pred == (t["color"] == "r").to_numpy()[s["ok"]]) >= 0.95


def test_video_frame_4k_every_disk():
    """3840 x 2160, d = 172 px: the frame the speed target is set on."""
    t, ds, f, info = _locate("video_trial")
    s = score(f["x_px"], f["y_px"], t)
    assert info["detector"] == "rim"
    assert s["found"] >= 0.95, s
    assert s["false"] <= 0.03, s
    assert s["median_error_d"] <= 0.03, s


@pytest.mark.slow
def test_bidisperse_static_frame_recall_and_classes():
    """4032 x 1788, 151 / 190 px disks: recall, centring and size classes against the
    (partial) reference."""
    t, ds, f, info = _locate("static_IMG_0765")
    s = score(f["x_px"], f["y_px"], t)
    assert s["found"] >= 0.95, s
    assert s["median_error_d"] <= 0.03, s
    pred = f["size_class"].to_numpy()[s["idx"]][s["ok"]]
    assert np.mean(pred == (t["color"] == "r").to_numpy()[s["ok"]]) >= 0.95
