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
import warnings

import numpy as np
from scipy import ndimage

N_RAYS = 72  # rays per disk [-]
BAND = 0.15  # the edge is sought within r (1 +- BAND) of the nominal radius [-]
MIN_BAND_PX = 3.0  # ... and at least +- 3 px [px]
STEP_PX = 0.25  # sampling step along a ray [px]
MIN_STEP = 0.5  # least step strength, as a fraction of the ray's strongest, of an edge [-]
MIN_RAYS = 12  # least rays inside the frame for a radius to be measured [-]
CHUNK = 256  # disks sampled at once [-]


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
    for rv in np.unique(r):  # disks of one nominal radius together (one band length)
        for sel in np.array_split(np.flatnonzero(r == rv),
                                  max(1, int(np.sum(r == rv)) // CHUNK)):  # bounded memory
            out[sel] = _radii_of_class(img, x[sel], y[sel], float(rv))
    return out


def _radii_of_class(img, x, y, r):
    th = np.linspace(0.0, 2.0 * np.pi, N_RAYS, endpoint=False)
    H, W = img.shape
    half = max(BAND * r, MIN_BAND_PX)
    n_s = int(math.ceil(2 * half / STEP_PX)) + 1
    rho = r - half + STEP_PX * np.arange(n_s)
    cols = x[:, None, None] + rho[None, None, :] * np.cos(th)[None, :, None]
    rows = y[:, None, None] + rho[None, None, :] * np.sin(th)[None, :, None]
    inside = ((rows >= 0) & (rows <= H - 1) & (cols >= 0) & (cols <= W - 1)).all(axis=2)
    vals = ndimage.map_coordinates(img, [rows.ravel(), cols.ravel()], order=1,
                                   mode="nearest").reshape(len(x) * N_RAYS, n_s)
    vals = ndimage.gaussian_filter1d(vals, 1.0 / STEP_PX, axis=1, mode="nearest")
    deriv = np.gradient(vals, axis=1)
    tol = max(1.0, 0.04 * r)
    best = np.full(len(x), np.nan)
    best_close = np.full(len(x), -1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN disks: NaN
        for sgn in (1.0, -1.0):
            edge = _outermost_edges(sgn * deriv, rho).reshape(len(x), N_RAYS)
            edge = np.where(inside, edge, np.nan)
            med = np.nanmedian(edge, axis=1)
            close = (np.abs(edge - med[:, None]) <= tol).sum(axis=1)
            take = np.isfinite(med) & (close > best_close)
            best, best_close = np.where(take, med, best), np.where(take, close, best_close)
    return np.where(inside.sum(axis=1) >= MIN_RAYS, best, np.nan)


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
