"""Each disk's own radius about a given centre (the disk of summation of PeGS's g^2).

Along ``N_RAYS`` rays from the centre, the radial intensity profile over r (1 +- ``BAND``) of
the nominal radius r (at least +- ``MIN_BAND_PX``) is sampled every ``STEP_PX`` (bilinear),
smoothed by a Gaussian of 1 px and differentiated. The disk's edge on a ray is the **outermost**
step at least ``MIN_STEP`` times that ray's strongest step (parabolic vertex, sub-sample): the
disk's silhouette is the last step before the background, while inside it fringes (bright in
darkfield, dark in light field) and a drawn outline make steps as strong or stronger than the
edge itself. This is done for steps rising and falling outward; the sign whose edge points lie
closer together (more within max(1 px, 0.04 r) of their median) is the disk's, and the radius
is the median of its edge points (robust to rays that cross a contact or a fringe's tail).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

N_RAYS = 72  # rays per disk [-]
BAND = 0.15  # the edge is sought within r (1 +- BAND) of the nominal radius [-]
MIN_BAND_PX = 3.0  # ... and at least +- 3 px [px]
STEP_PX = 0.25  # sampling step along a ray [px]
MIN_STEP = 0.5  # least step strength, as a fraction of the ray's strongest, of an edge [-]
MIN_RAYS = 12  # least rays inside the frame for a radius to be measured [-]


def disk_radii(image: np.ndarray, x_px, y_px, r_px) -> np.ndarray:
    """Each disk's own radius about (x_px, y_px) [px], sub-pixel; NaN where fewer than
    ``MIN_RAYS`` rays lie inside the frame (see the module).

    Args:
        image: one channel (rows, cols) [counts].
        x_px, y_px: the centres [px] (not moved).
        r_px: the nominal radii [px] (the size class's), > 0.
    """
    img = np.asarray(image, float)
    x = np.atleast_1d(np.asarray(x_px, float))
    y = np.atleast_1d(np.asarray(y_px, float))
    r = np.broadcast_to(np.asarray(r_px, float), x.shape).astype(float)
    out = np.full(len(x), np.nan)
    if len(x) == 0:
        return out
    th = np.linspace(0.0, 2.0 * np.pi, N_RAYS, endpoint=False)
    H, W = img.shape
    for j in range(len(x)):  # one disk at a time: the band's length depends on r
        half = max(BAND * r[j], MIN_BAND_PX)
        n_s = int(math.ceil(2 * half / STEP_PX)) + 1
        rho = r[j] - half + STEP_PX * np.arange(n_s)
        cols = x[j] + rho[None, :] * np.cos(th)[:, None]
        rows = y[j] + rho[None, :] * np.sin(th)[:, None]
        inside = ((rows >= 0) & (rows <= H - 1) & (cols >= 0) & (cols <= W - 1)).all(axis=1)
        if inside.sum() < MIN_RAYS:
            continue
        vals = ndimage.map_coordinates(img, [rows[inside].ravel(), cols[inside].ravel()],
                                       order=1, mode="nearest").reshape(-1, n_s)
        vals = ndimage.gaussian_filter1d(vals, 1.0 / STEP_PX, axis=1, mode="nearest")
        deriv = np.gradient(vals, axis=1)
        best, best_close = np.nan, -1
        for sgn in (1.0, -1.0):
            edge = _outermost_edges(sgn * deriv, rho)
            if not np.isfinite(edge).any():
                continue
            med = float(np.nanmedian(edge))
            close = int((np.abs(edge - med) <= max(1.0, 0.04 * r[j])).sum())
            if close > best_close:
                best, best_close = med, close
        out[j] = best
    return out


def _outermost_edges(g: np.ndarray, rho: np.ndarray) -> np.ndarray:
    """Per ray (row of ``g``, the step strength along ``rho``): the radius of the outermost
    local maximum of at least ``MIN_STEP`` x the ray's largest, parabolic vertex [px]; NaN
    where the ray has no positive step."""
    n = g.shape[1]
    top = g.max(axis=1)
    peak = np.zeros_like(g, bool)
    peak[:, 1:-1] = (g[:, 1:-1] >= g[:, :-2]) & (g[:, 1:-1] > g[:, 2:])
    peak &= (g >= MIN_STEP * top[:, None]) & (top[:, None] > 0)
    has = peak.any(axis=1)
    i = np.where(has, n - 1 - np.argmax(peak[:, ::-1], axis=1), 1)
    i = np.clip(i, 1, n - 2)
    rows = np.arange(len(g))
    gm, g0, gp = g[rows, i - 1], g[rows, i], g[rows, i + 1]
    den = gm - 2 * g0 + gp
    with np.errstate(invalid="ignore", divide="ignore"):
        off = np.where(den < 0, 0.5 * (gm - gp) / den, 0.0)
    step = rho[1] - rho[0]
    return np.where(has, rho[i] + np.clip(off, -0.5, 0.5) * step, np.nan)
