"""Reading the shared real photographs (never copied into the repository) and scoring detections.

The frames and another pipeline's answers live in ``<repo>/../shared/data/real-photoelastic``
(see its SOURCE.md): light-field RGB photographs, truth = PeGS-derived ``imfindcircles`` centres
(1-based; converted to 0-based here). Tests skip with a clear reason where the folder is absent.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.spatial import cKDTree

ROOT = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "real-photoelastic"
FRAMES = {  # folder: image file
    "brightness_adjusted_1": "image.jpg", "brightness_adjusted_2": "image2.jpg",
    "color_comp": "color_comp.jpg", "color_comp2": "color_comp2.jpg",
    "force_compare_2": "image2.jpg", "static_IMG_0765": "IMG_0765.jpg",
    "test1": "image.jpg", "test2_1": "image.jpg", "video_trial": "frame_181.jpg",
}
# The force-image processing (PegsSettings keywords) each reference's g2 was computed with,
# established by reproducing it at the reference circles to 1e-3 (measured 1e-15;
# tests/experiment/test_exp_pegs.py): PeGS's on the one-disk frames, Gsq_Method's
# image_process.m (saturation x 1.15, exposure x 1.2) on the color_comp frames. test2_1,
# video_trial and force_compare_2 match neither (PeGS's is used for them).
GSQ_GAINS = {"saturation_gain": 1.15, "exposure_gain": 1.2}
REFERENCE_PEGS = {"brightness_adjusted_1": {}, "brightness_adjusted_2": {}, "test1": {},
                  "color_comp": GSQ_GAINS, "color_comp2": GSQ_GAINS}
# Reference circles known not to be disks: test1's truth holds one 116-px disk and four
# 30-54 px circles drawn inside it (fringes found by that pipeline; visible on the photo).
SPURIOUS_BELOW_PX = {"test1": 100.0}


def need_data() -> Path:
    if not ROOT.is_dir():
        pytest.skip(f"real photographs not available: {ROOT} is absent (shared data beside "
                    "the repository)")
    return ROOT


def read_frame(name: str) -> np.ndarray:
    import imageio.v3 as iio

    return np.asarray(iio.imread(need_data() / name / FRAMES[name]))


def read_truth(name: str) -> pd.DataFrame:
    """The reference disks, 0-based, spurious circles removed, duplicate pairs merged."""
    path = sorted((need_data() / name).glob("truth*.csv"))[0]
    t = pd.read_csv(path)
    t["x"], t["y"] = t["x_px"] - 1.0, t["y_px"] - 1.0
    if name in SPURIOUS_BELOW_PX:
        t = t[2 * t["r_px"] >= SPURIOUS_BELOW_PX[name]]
    xy = t[["x", "y"]].to_numpy()
    if len(xy) > 1:  # static_IMG_0765 has duplicate pairs: keep one of each
        pairs = cKDTree(xy).query_pairs(0.25 * 2 * t["r_px"].min(), output_type="ndarray")
        t = t.drop(t.index[np.unique(pairs[:, 1])]) if len(pairs) else t
    return t.reset_index(drop=True)


def nominal_diameters_px(t: pd.DataFrame) -> list[float]:
    """The nominal diameter(s): 2 x the median reference radius of each size class."""
    if t["color"].nunique() > 1:
        return sorted(float(2 * v) for v in t.groupby("color")["r_px"].median())
    return [float(2 * t["r_px"].median())]


def reference_diameters_px(t: pd.DataFrame) -> np.ndarray:
    """Each reference disk's nominal diameter: its size class's (``nominal_diameters_px``) [px]."""
    ds = nominal_diameters_px(t)
    if len(ds) == 1:
        return np.full(len(t), ds[0])
    return np.where(t["color"].to_numpy() == "r", max(ds), min(ds))


def score(x, y, t: pd.DataFrame, *, r_px=None, partial: bool = False) -> dict:
    """Detections (x, y) [px] against the reference ``t``, each disk judged by its own size
    class's nominal diameter d:

    - found: fraction of the reference disks with a detection within d/4;
    - false: fraction of the detections with no reference disk within d/4 of its own class;
      with ``partial`` (a reference that labels only some of the disks in view), only the
      detections that *conflict* with the reference count: centre closer than
      0.75 (r + r_ref) to a reference disk (a circle sitting on a disk the reference places
      elsewhere), where ``r_px`` is the detection's radius (default the smallest class's);
      detections where the reference has no disk are not judged;
    - median_error_d: median over the disks found of the centre error / d.
    Also ``idx`` (nearest detection of each reference disk) and ``ok`` (found).
    """
    xy = np.c_[x, y]
    txy = t[["x", "y"]].to_numpy()
    d_ref = reference_diameters_px(t)
    if len(xy) == 0:
        return {"found": 0.0, "false": 0.0, "median_error_d": np.inf, "idx": np.array([]),
                "ok": np.zeros(len(t), bool)}
    dist, idx = cKDTree(xy).query(txy)
    ok = dist < 0.25 * d_ref
    d2, j = cKDTree(txy).query(xy)
    fp = d2 >= 0.25 * d_ref[j]
    if partial:
        r = np.full(len(xy), 0.5 * d_ref.min()) if r_px is None else np.asarray(r_px, float)
        fp &= d2 < 0.75 * (r + t["r_px"].to_numpy()[j])
    return {"found": float(ok.mean()), "false": float(fp.sum() / max(len(xy), 1)),
            "median_error_d": float(np.median(dist[ok] / d_ref[ok])) if ok.any() else np.inf,
            "idx": idx, "ok": ok}
