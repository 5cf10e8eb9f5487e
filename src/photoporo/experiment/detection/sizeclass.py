"""Size class of each located particle from the scale of its own radial profile.

Whatever the look, the particles of a polydisperse pack share one pattern drawn at several
scales: a particle of radius R_c shows f(r / R_c). The class is therefore the scale at which a
pooled, radius-normalised template f matches the particle's own angular-mean profile p_i(r)
best (normalised cross-correlation, weighted by the ring area r dr, over the same radii
0 <= r <= R_max + max(2 px, 0.15 d_max) for every candidate, so the scores are comparable).

1. Start (:func:`_scale_start`): each particle's scale alpha_i relative to the mean profile of
   all particles (the best of 41 log-spaced scales), split into as many groups as classes by
   1-D k-means on log alpha, the groups ordered by scale. No look is assumed (the earlier
   "strongest brightness step" picked the inner edge of a lens spot or of a dark rim: about
   half of such particles got the wrong class).
2. Repeat (at most ``iterations`` times, until no class changes): pool f from all particles
   at s = r / R_(class i); give every particle the class whose f(r / R_c) correlates best.
"""

from __future__ import annotations

import math

import numpy as np


def own_profiles(image: np.ndarray, x_px, y_px, *, rmax_px: float, step_px: float = 0.5
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Each particle's own angular-mean profile about its centre.

    Returns (grid [px], profiles [counts], shape (n, bins)); empty bins (off the frame) are
    interpolated from the particle's other bins.
    """
    x = np.asarray(x_px, float)
    y = np.asarray(y_px, float)
    h = int(math.ceil(rmax_px)) + 1
    off = np.arange(-h, h + 1)
    oy, ox = np.meshgrid(off, off, indexing="ij")
    cols = np.rint(x).astype(int)[:, None, None] + ox[None]
    rows = np.rint(y).astype(int)[:, None, None] + oy[None]
    H, W = image.shape
    ok = (rows >= 0) & (rows < H) & (cols >= 0) & (cols < W)
    rho = np.hypot(cols - x[:, None, None], rows - y[:, None, None])
    nb = int(math.floor(rmax_px / step_px)) + 1
    b = np.floor(rho / step_px).astype(int)
    ok &= b < nb
    n = len(x)
    key = (np.arange(n)[:, None, None] * nb + b)[ok]
    vals = image[rows[ok], cols[ok]]
    s = np.bincount(key, weights=vals, minlength=n * nb).reshape(n, nb)
    c = np.bincount(key, minlength=n * nb).reshape(n, nb)
    grid = (np.arange(nb) + 0.5) * step_px
    with np.errstate(invalid="ignore", divide="ignore"):
        p = s / c
    for i in np.flatnonzero((c == 0).any(axis=1)):
        g = c[i] > 0
        p[i] = np.interp(grid, grid[g], p[i, g]) if g.any() else 0.0
    return grid, p


def _ncc(p: np.ndarray, t: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Weighted NCC of every profile (rows of p) with every template (rows of t): (n, m)."""
    pm = p - (p * w).sum(1, keepdims=True) / w.sum()
    tm = t - (t * w).sum(1, keepdims=True) / w.sum()
    pn = np.sqrt((pm**2 * w).sum(1))
    tn = np.sqrt((tm**2 * w).sum(1))
    return (pm @ (tm * w).T) / (pn[:, None] * tn[None, :] + 1e-12)


def _scale_start(grid: np.ndarray, p: np.ndarray, R: np.ndarray) -> np.ndarray:
    """First classes: k-means on the log of each particle's scale against the mean profile."""
    m = p.mean(axis=0)
    lo, hi = 0.8 * R.min() / R.max(), 1.25 * R.max() / R.min()
    alpha = np.exp(np.linspace(math.log(lo), math.log(hi), 41))
    T = np.stack([np.interp(grid / a, grid, m) for a in alpha])
    la = np.log(alpha[np.argmax(_ncc(p, T, grid), axis=1)])
    K = len(R)
    cen = np.quantile(la, (np.arange(K) + 0.5) / K)
    lab = np.zeros(len(la), int)
    for _ in range(30):
        lab = np.argmin(np.abs(la[:, None] - cen[None]), axis=1)
        new = np.array([la[lab == k].mean() if (lab == k).any() else cen[k] for k in range(K)])
        if np.allclose(new, cen):
            break
        cen = new
    return np.argsort(np.argsort(cen))[lab]  # group of the k-th smallest scale -> class k


def profile_class(image: np.ndarray, x_px, y_px, diameters_px, *, iterations: int = 6
                  ) -> np.ndarray:
    """Size class (index into ``diameters_px`` [px], any order) of each particle (see module)."""
    d = np.asarray([float(v) for v in np.atleast_1d(diameters_px)])
    if len(d) == 1 or len(np.atleast_1d(x_px)) == 0:
        return np.zeros(len(np.atleast_1d(x_px)), int)
    order = np.argsort(d)
    R = 0.5 * d[order]
    rmax = R.max() + max(2.0, 0.15 * d.max())
    grid, p = own_profiles(np.asarray(image, float), x_px, y_px, rmax_px=rmax)
    cls = _scale_start(grid, p, R)
    w = grid  # ring area
    s_edges = np.linspace(0.0, rmax / R.min() + 0.05, 200)
    sc = 0.5 * (s_edges[1:] + s_edges[:-1])
    for _ in range(iterations):
        s = grid[None, :] / R[cls][:, None]
        k = np.clip(np.digitize(s, s_edges) - 1, 0, len(sc) - 1).ravel()
        num = np.bincount(k, weights=(p * w).ravel(), minlength=len(sc))
        den = np.bincount(k, weights=np.broadcast_to(w, p.shape).ravel(), minlength=len(sc))
        good = den > 0
        f = np.interp(sc, sc[good], num[good] / den[good])
        T = np.stack([np.interp(grid / Rc, sc, f) for Rc in R])
        new = np.argmax(_ncc(p, T, w), axis=1)
        if np.array_equal(new, cls):
            break
        cls = new
    return order[cls]
