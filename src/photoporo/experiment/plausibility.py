"""Plausibility checks of located particles: count, crowding, pixel locking, scale, centring.

Each check returns a number and, when the number is implausible, a one-line warning that says
what is likely wrong. :func:`check_features` runs them all; the analysis writes the result to
``analysis.json`` (key ``plausibility``) and the CLI prints the warnings.

Checks (thresholds in brackets):

- **count**: with ``cell_radius_m``, the median count per frame against
  N = phi ((R - d/2)^2 - (r0 + d/2)^2) / (d/2)^2 (centres lie a radius inside the wall and
  outside the port r0), phi the packing fraction (default 0.83, the paper's) [outside
  0.7-1.3 N]; always, the packing fraction implied by the features, N pi d^2/4 over the
  convex hull's area [above 0.92 (denser than a triangular lattice: duplicates) or below
  0.45 (missed particles, or a wrong d or pixel size)].
- **close pairs**: fraction of features closer than 0.7 d (of the pair's mean size) to another
  [> 1 %]: two features on one particle (rims, spots).
- **pixel locking**: |<exp(2 pi i x)>| over the sub-pixel parts of x and y (0 for uniform
  fractions, 1 when all sit at one offset) [> max(0.1, 5 / sqrt n)].
- **scale**: the median nearest-neighbour distance over d [outside 0.85-1.6: a dense pack's
  neighbours touch, so a wrong pixel size or diameter shows here]; with ``cell_radius_m``, the
  cell's diameter in pixels against the frame [> 1.05 x the larger side: larger than the
  frame; the particles' extent outside 0.75-1.3 x 2R; < 0.25 x the smaller side: much
  smaller than the frame].
- **centring**: fraction of features whose circle is not supported by the image's rims
  (``rim_support`` < ``min_rim_support``; of the template's and trackpy's features, those of
  the first frame, the only ones it is measured on) [> 5 %]: features on rims, in gaps or on
  fringes.
  (Interior centrosymmetry is not used: real disks have scratches, JPEG blocks and asymmetric
  fringes.)

Every warning names the option to change and in which direction, and never recommends what is
already in use (``detector``: the detector that produced the features).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy.spatial import ConvexHull, QhullError, cKDTree

PAPER_PACKING_FRACTION = 0.83


def pixel_locking(values) -> float:
    """|mean(exp(2 pi i v))| of sub-pixel positions [-]: 0 uniform, 1 fully locked."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if len(v) == 0:
        return 0.0
    return float(abs(np.mean(np.exp(2j * np.pi * v))))


def check_features(features: pd.DataFrame, *, pixel_size_m: float,
                   frame_shape: tuple[int, int] | None = None,
                   cell_radius_m: float | None = None, port_radius_m: float = 0.0,
                   packing_fraction: float = PAPER_PACKING_FRACTION,
                   detector: str | None = None, min_rim_support: float = 0.5,
                   max_overlap: float = 0.1) -> dict:
    """Run every check on located features (``frame``, ``x_px``, ``y_px``, ``d_m``).

    Args:
        features: as :func:`~photoporo.experiment.locate_particles` returns.
        pixel_size_m: [m/px]. frame_shape: (rows, cols) of the frames.
        cell_radius_m: the cell's radius R [m], if known. port_radius_m: r0 [m] (default 0).
        packing_fraction: phi for the expected count [-].
        detector: the detector that found the features ("template", "trackpy", "rim"), so
            that no warning recommends it. min_rim_support, max_overlap: the thresholds in
            use [-] (named in the warnings).

    Returns:
        dict of the measured values and ``warnings`` (list of one-line strings).
    """
    warn = []
    out: dict = {}
    px = float(pixel_size_m)
    counts = features.groupby("frame").size()
    d_m = features["d_m"].to_numpy(float)
    d_mean_px = float(np.mean(d_m)) / px
    n_med = float(counts.median())
    out["count_median"] = n_med
    if cell_radius_m:
        dm = float(np.mean(d_m))
        area = (cell_radius_m - 0.5 * dm) ** 2 - (port_radius_m + 0.5 * dm) ** 2 \
            if port_radius_m else (cell_radius_m - 0.5 * dm) ** 2
        n_exp = packing_fraction * area / (0.5 * dm) ** 2
        out["count_expected"] = n_exp
        if not 0.7 * n_exp <= n_med <= 1.3 * n_exp:
            warn.append(f"count: {n_med:.0f} particles per frame against {n_exp:.0f} expected "
                        f"from R = {cell_radius_m:g} m, d = {np.mean(d_m):g} m and packing "
                        f"fraction {packing_fraction:g}; check --particle-diameter-m and "
                        "--pixel-size-m.")
    f0 = features[features["frame"] == features["frame"].min()]
    xy = f0[["x_px", "y_px"]].to_numpy(float)
    d0 = f0["d_m"].to_numpy(float) / px
    if len(xy) >= 3:
        try:
            area = ConvexHull(xy).volume
        except QhullError:
            area = 0.0
        phi = float(np.sum(math.pi * d0**2 / 4) / area) if area > 0 else float("nan")
        out["implied_packing_fraction"] = phi
        if np.isfinite(phi) and not 0.45 <= phi <= 0.92:
            warn.append(f"count: the features imply a packing fraction of {phi:.2f} (valid "
                        "0.45-0.92); particles missed or found twice, or d or the pixel "
                        "size is wrong.")
        dist, j = cKDTree(xy).query(xy, k=2)
        nn = dist[:, 1]
        pair_d = 0.5 * (d0 + d0[j[:, 1]])
        close = float(np.mean(nn < 0.7 * pair_d))
        out["close_fraction"] = close
        if close > 0.01:
            fix = ("try --detector rim" if detector == "trackpy" else
                   f"lower --max-overlap (now {max_overlap:g}) to keep only the stronger of "
                   "each pair")
            warn.append(f"close pairs: {100 * close:.1f} % of features are closer than 0.7 d "
                        f"to another; several features per particle (rims or spots): {fix}.")
        ratio = float(np.median(nn / d0))
        out["nn_distance_over_d"] = ratio
        if not 0.85 <= ratio <= 1.6:
            warn.append(f"scale: the median neighbour distance is {ratio:.2f} d (a dense pack "
                        "gives ~1.0-1.2 d); check --pixel-size-m and --particle-diameter-m.")
    frac = np.concatenate([features["x_px"].to_numpy(float) % 1.0,
                           features["y_px"].to_numpy(float) % 1.0])
    lock = max(pixel_locking(features["x_px"]), pixel_locking(features["y_px"]))
    out["pixel_locking"] = lock
    lim = max(0.1, 5.0 / math.sqrt(max(len(frac) / 2, 1)))
    if lock > lim:
        warn.append(f"pixel locking: sub-pixel positions pile up (index {lock:.2f} > "
                    f"{lim:.2f}); the detector's centroid is biased towards pixel centres.")
    if cell_radius_m and frame_shape is not None:
        cell_px = 2 * cell_radius_m / px
        out["cell_diameter_px"] = cell_px
        if cell_px > 1.05 * max(frame_shape[:2]):
            warn.append(f"scale: the cell (2R = {cell_px:.0f} px) is larger than the frame "
                        f"{frame_shape[1]}x{frame_shape[0]} px; check --pixel-size-m.")
        elif len(xy) >= 3 and not 0.75 <= (
                2 * np.max(np.hypot(*(xy - xy.mean(axis=0)).T)) + np.mean(d0)) / cell_px <= 1.3:
            ext = 2 * np.max(np.hypot(*(xy - xy.mean(axis=0)).T)) + np.mean(d0)
            warn.append(f"scale: the particles span {ext:.0f} px but the cell (2R = "
                        f"{cell_px:.0f} px) should; check --pixel-size-m.")
        elif cell_px < 0.25 * min(frame_shape[:2]):
            warn.append(f"scale: the cell (2R = {cell_px:.0f} px) is much smaller than the "
                        f"frame {frame_shape[1]}x{frame_shape[0]} px; check --pixel-size-m.")
    sup = (features["rim_support"].to_numpy(float) if "rim_support" in features.columns
           else np.empty(0))
    sup = sup[np.isfinite(sup)]  # the template's and trackpy's: first frame only
    if len(sup):
        off = float(np.mean(sup < min_rim_support))
        out["off_centre_fraction"] = off
        if off > 0.05:
            fix = (f"raise --min-rim-support above {min_rim_support:g} to drop them"
                   if detector == "rim" else "try --detector rim")
            warn.append(f"centring: {100 * off:.0f} % of features have no rim about them "
                        f"(rim support < {min_rim_support:g}); they may sit on rims, in gaps "
                        f"or on fringes: {fix}.")
    out["d_mean_px"] = d_mean_px
    out["warnings"] = warn
    return out
