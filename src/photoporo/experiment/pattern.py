"""The plane model's pattern metrics on a brightfield frame's invaded region.

The plane model classifies its states by :mod:`photoporo.plane.metrics`; where those
definitions apply to a photograph (a binarised invaded region, :func:`.invasion.invaded_region`)
they are computed here the same way, so that experiment and model are measured alike:

- **finger count**: separate invaded arcs on the circle at 2/3 of the way from the port radius
  to the farthest invaded pixel, sampled once per pixel of arc (nearest pixel);
- **fractal dimension**: box counting of the region drawn on the model's square raster
  (``RASTER`` pixels over [-R, R]^2 about the centre, R the cell radius; nearest pixel), the
  region inside the port and outside R left out as in the model.

The fracture length does not apply: a brightfield frame shows the water, not the bonds' damage.
"""

from __future__ import annotations

import math

import numpy as np

from ..plane.metrics import RASTER, arc_count, box_counting_dimension, probe_radius


def _sample(mask: np.ndarray, x_px: np.ndarray, y_px: np.ndarray) -> np.ndarray:
    """mask at the nearest pixel of each (x, y) [px]; False outside the image."""
    i = np.rint(y_px).astype(int)
    j = np.rint(x_px).astype(int)
    inside = (i >= 0) & (i < mask.shape[0]) & (j >= 0) & (j < mask.shape[1])
    out = np.zeros(i.shape, dtype=bool)
    out[inside] = mask[i[inside], j[inside]]
    return out


def image_pattern_metrics(mask: np.ndarray, *, centre_px: tuple[float, float],
                          pixel_size_m: float, port_radius_m: float = 0.0,
                          cell_radius_m: float | None = None) -> dict:
    """``finger_count`` and ``fractal_dimension`` of an invaded-region mask.

    Args:
        mask: boolean image of the invaded region (rows = y, columns = x).
        centre_px: the injection centre (x_px, y_px).
        pixel_size_m: [m/px].
        port_radius_m: r0 [m], where the finger-count depth is measured from (0: the centre).
        cell_radius_m: R [m] of the box-counting raster (None: the farthest invaded pixel).

    Returns:
        ``finger_count`` (0 for an empty or compact region) and ``fractal_dimension`` [-]
        (NaN for an empty region).
    """
    mask = np.asarray(mask, dtype=bool)
    if mask.ndim != 2:
        msg = f"mask has shape {mask.shape}; the pattern metrics need a 2-D invaded-region mask"
        raise ValueError(msg)
    if not (math.isfinite(pixel_size_m) and pixel_size_m > 0.0):
        msg = f"pixel_size_m = {pixel_size_m!r} m/px is out of range; valid range is > 0"
        raise ValueError(msg)
    if not mask.any():
        return {"finger_count": 0, "fractal_dimension": math.nan}
    cx, cy = centre_px
    rows, cols = np.nonzero(mask)
    r_far = float(np.hypot(cols - cx, rows - cy).max()) * pixel_size_m  # [m]
    r_probe = probe_radius(port_radius_m, r_far) / pixel_size_m  # [px]
    n = max(64, int(math.ceil(2.0 * math.pi * r_probe)))  # one sample per pixel of arc
    th = (np.arange(n) + 0.5) * (2.0 * math.pi / n)
    fingers = arc_count(_sample(mask, cx + r_probe * np.cos(th), cy + r_probe * np.sin(th)))
    R = (cell_radius_m if cell_radius_m else r_far) / pixel_size_m  # [px]
    x = (np.arange(RASTER) + 0.5) / RASTER * 2.0 * R - R
    X, Y = np.meshgrid(x, x, indexing="xy")
    rr = np.hypot(X, Y)
    img = _sample(mask, cx + X, cy + Y) & (rr >= port_radius_m / pixel_size_m) & (rr <= R)
    return {"finger_count": fingers, "fractal_dimension": box_counting_dimension(img)}
