"""The rim detector's fits (steps 4 and 4b of :mod:`.rim`): rim points on rays, circle fits.

Along ``N_RAYS`` rays from a candidate centre, the rim point is the strongest radial intensity
step (of either sign) within r (1 +- ``SEARCH_BAND``) (at least +- ``MIN_BAND_PX``); a
least-squares (Kasa) circle through those points, outliers dropped, moves the centre; the rim
support is the fraction of the rays inside the frame whose rim point lies on the circle.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from scipy import ndimage

if TYPE_CHECKING:
    from .rim import RimSettings

N_RAYS = 72  # rays of the rim refinement and of the support [-]
SEARCH_BAND = 0.15  # rim searched within r (1 +- SEARCH_BAND) along each ray: the Hough
# radius range (+- 0.12) and a margin for its radius step on the downsampled frame [-]
MIN_BAND_PX = 3.0  # ... and at least +- 3 px (small disks: the blur and a rim line's width)
MIN_TOL_PX = 1.0  # least rim tolerance [px]: sub-pixel rims on sharp small disks
RESTART_SHIFT = 0.25  # a restart (step 4) looks for a disk about the candidate's centre: it
# may move it by at most 0.25 r (else the circle tangent inside a larger disk wins) [-]


def edge_strength_threshold(image: np.ndarray, percentile: float) -> float:
    """The ``percentile`` of the gradient magnitude (Gaussian, sigma 1 px) [counts/px]."""
    img = np.asarray(image, np.float32)
    if img.size > 2_000_000:  # estimated on every other row and column (sigma 0.5 there)
        return float(np.percentile(ndimage.gaussian_gradient_magnitude(img[::2, ::2], 0.5),
                                   percentile)) / 2.0
    return float(np.percentile(ndimage.gaussian_gradient_magnitude(img, 1.0), percentile))


def _rim_points(image, x, y, r, g_min=0.0):
    """Per disk and ray: the rim radius [px], for each sign of the step.

    The rim is the strongest radial intensity step within r (1 +- SEARCH_BAND), rising
    (sign +1) or falling (sign -1) outward: a rim drawn as a dark or bright line has two steps
    of opposite signs a line width apart, and taking the strongest of either would hop
    between them. A step weaker than ``g_min`` [counts/px] is no rim (an edge map would not
    see it). Returns (rim (2, n, N_RAYS) for signs (+1, -1), NaN where the ray leaves the frame
    or the step is too weak; inside (n, N_RAYS)).
    """
    n = len(x)
    th = np.linspace(0, 2 * np.pi, N_RAYS, endpoint=False)
    half = np.maximum(SEARCH_BAND * r, MIN_BAND_PX)  # half-width of the searched band [px]
    # samples 0.5 px apart, 13 to 25 per ray (the vertex interpolates between them)
    n_s = int(np.clip(math.ceil(2 * float(np.max(half)) / 0.5) + 1, 13, 25))
    k = np.linspace(-1.0, 1.0, n_s)
    rho = r[:, None] + half[:, None] * k[None, :]  # (n, n_s)
    cols = x[:, None, None] + rho[:, None, :] * np.cos(th)[None, :, None]
    rows = y[:, None, None] + rho[:, None, :] * np.sin(th)[None, :, None]
    H, W = image.shape
    inside = ((rows >= 0) & (rows <= H - 1) & (cols >= 0) & (cols <= W - 1)).all(axis=2)
    vals = ndimage.map_coordinates(image, [rows.ravel(), cols.ravel()], order=1,
                                   mode="nearest").reshape(n, N_RAYS, n_s)
    sig = max(1.0, 1.0 / float((rho[:, 1] - rho[:, 0]).min()))  # >= 1 px of smoothing
    vals = ndimage.gaussian_filter1d(vals, sig, axis=2, mode="nearest")
    out = []
    for sgn in (1.0, -1.0):
        g = sgn * np.gradient(vals, axis=2)
        g[..., :2] = -np.inf
        g[..., -2:] = -np.inf
        i = np.argmax(g, axis=2)
        ii = np.clip(i, 2, n_s - 3)
        gm, g0, gp = (np.take_along_axis(g, (ii + o)[..., None], axis=2)[..., 0]
                      for o in (-1, 0, 1))
        den = gm - 2 * g0 + gp
        with np.errstate(invalid="ignore", divide="ignore"):
            off = np.where(den < 0, 0.5 * (gm - gp) / den, 0.0)
        frac = (ii + np.clip(off, -0.5, 0.5)) / (n_s - 1)
        rim = r[:, None] + half[:, None] * (2 * frac - 1)
        strong = g0 / (rho[:, 1] - rho[:, 0])[:, None] >= g_min  # per px
        out.append(np.where(inside & strong, rim, np.nan))
    return np.stack(out), inside


def _fit_circles(x, y, r, rim, tol_px):
    """Least-squares (Kasa) circle through each disk's rim points, outliers dropped
    (points farther than 3, then 2 tolerances from the previous fit)."""
    th = np.linspace(0, 2 * np.pi, N_RAYS, endpoint=False)
    px_ = x[:, None] + rim * np.cos(th)[None]
    py_ = y[:, None] + rim * np.sin(th)[None]
    xn, yn, rn = x.copy(), y.copy(), r.copy()
    use = np.isfinite(rim)
    for k in (3.0, 2.0, None):
        w = use.astype(float)
        u, v = np.where(use, px_, 0.0), np.where(use, py_, 0.0)
        b = u * u + v * v
        cols = (u, v, w)
        M = np.empty((len(x), 3, 3))
        rhs = np.empty((len(x), 3))
        for a in range(3):
            rhs[:, a] = (cols[a] * b).sum(axis=1)
            for c in range(3):
                M[:, a, c] = (cols[a] * cols[c]).sum(axis=1)
        ok = use.sum(axis=1) >= 5
        M[~ok] = np.eye(3)
        rhs[~ok] = 0.0
        with np.errstate(all="ignore"):
            sol = np.linalg.solve(M, rhs[..., None])[..., 0]
        cx, cy = 0.5 * sol[:, 0], 0.5 * sol[:, 1]
        rr = np.sqrt(np.clip(sol[:, 2] + cx * cx + cy * cy, 0.0, None))
        good = ok & np.isfinite(cx + cy + rr)
        xn, yn, rn = np.where(good, cx, xn), np.where(good, cy, yn), np.where(good, rr, rn)
        if k is None:
            break
        dist = np.abs(np.hypot(px_ - xn[:, None], py_ - yn[:, None]) - rn[:, None])
        use = np.isfinite(rim) & (dist <= k * tol_px[:, None])
    return xn, yn, rn


def _support(rim, inside, r, tol):
    on = np.abs(rim - r[:, None]) <= tol[:, None]
    n_in = inside.sum(axis=1)
    return np.where(n_in > 0, on.sum(axis=1) / np.maximum(n_in, 1), 0.0)


def refine_rims(image: np.ndarray, x, y, r, *, settings: RimSettings, iterations: int = 3,
                max_shift: float = 0.5, g_min: float | None = None) -> dict:
    """Sub-pixel centres and radii of candidate disks and their rim support (step 4).

    Each iteration fits a circle to the rim points of either sign about the current circle;
    every disk keeps the state (the candidate included) of highest support, so a fit pulled
    by fringes or a neighbour never replaces a better-supported circle. Candidates supported
    along less than half ``min_rim_support`` at the start are not moved (cost only); a fit
    that moves the centre by more than ``max_shift`` r [-] or the radius by more than the
    searched band is not taken (it ran onto a neighbour's rim). ``g_min``: the
    ``min_edge_percentile`` of the frame's gradient [counts/px], if already known.

    Returns dict of ``x_px``, ``y_px``, ``r_px`` [px], ``support`` [-] (fraction of the rays
    inside the frame whose rim point is within ``rim_tolerance`` r of the circle),
    ``inside`` [-] (fraction of the circle inside the frame), and per ray (n, ``N_RAYS``)
    ``on`` (its rim point supports the circle) and ``ray_inside`` (inside the frame).
    """
    img = np.asarray(image, float)
    x, y, r = (np.asarray(v, float).copy() for v in (x, y, r))
    if len(x) == 0:
        z, zr = np.empty(0), np.zeros((0, N_RAYS), bool)
        return {"x_px": z, "y_px": z, "r_px": z, "support": z, "inside": z, "on": zr,
                "ray_inside": zr}
    if g_min is None:
        g_min = edge_strength_threshold(img, settings.min_edge_percentile)
    r0 = r.copy()
    n = len(x)
    best = {"x_px": x.copy(), "y_px": y.copy(), "r_px": r.copy(),
            "support": np.full(n, -1.0), "inside": np.zeros(n),
            "on": np.zeros((n, N_RAYS), bool), "ray_inside": np.zeros((n, N_RAYS), bool)}
    cur = [np.stack([x, x]), np.stack([y, y]), np.stack([r, r])]  # per sign
    act = np.arange(n)  # the disks still refined (all of them, then the hopeful ones)
    for it in range(iterations + 1):
        # at the start both signs' states are the candidate: its rim points are sampled once
        for s in range(1 if it == 0 else 2):
            if len(act) == 0:
                break
            cx, cy, cr = cur[0][s][act], cur[1][s][act], cur[2][s][act]
            rim, inside = _rim_points(img, cx, cy, cr, g_min)
            tol = np.maximum(MIN_TOL_PX, settings.rim_tolerance * cr)
            for ss in ((0, 1) if it == 0 else (s,)):
                on = np.abs(rim[ss] - cr[:, None]) <= tol[:, None]
                sup = _support(rim[ss], inside, cr, tol)
                better = sup >= best["support"][act]  # ties: the later (refined) state
                for key, v in (("x_px", cx), ("y_px", cy), ("r_px", cr), ("support", sup),
                               ("inside", inside.sum(axis=1) / N_RAYS), ("on", on),
                               ("ray_inside", inside)):
                    b = better if v.ndim == 1 else better[:, None]
                    best[key][act] = np.where(b, v, best[key][act])
            if it == iterations:
                continue
            if it == 0:  # candidates far from any rim are not refined further
                hopeful = best["support"][act] >= 0.5 * settings.min_rim_support
                act, rim, inside, tol = act[hopeful], rim[:, hopeful], inside[hopeful], tol[
                    hopeful]
                cx, cy, cr = cx[hopeful], cy[hopeful], cr[hopeful]
            for ss in ((0, 1) if it == 0 else (s,)):
                xn, yn, rn = _fit_circles(cx, cy, cr, rim[ss], tol)
                # a fit may not run away from the candidate (onto a neighbour's rim)
                x0, y0, ra = x[act], y[act], r0[act]
                bad = ~np.isfinite(xn + yn + rn) | (np.hypot(xn - x0, yn - y0) > max_shift * ra) | (
                    np.abs(rn - ra) > np.maximum(SEARCH_BAND * ra, MIN_BAND_PX))
                cur[0][ss][act] = np.where(bad, cx, xn)
                cur[1][ss][act] = np.where(bad, cy, yn)
                cur[2][ss][act] = np.where(bad, cr, rn)
    return best


def outer_rims(image: np.ndarray, found: dict, radii_px, *, settings: RimSettings,
               g_min: float | None = None) -> dict:
    """Each kept disk's outermost supported concentric rim (step 4b).

    A thick disk seen in perspective shows two concentric steps, its top face's edge and, ~10 %
    farther out, its silhouette (the side wall between them); a rim drawn as a line has two
    steps a line width apart. The refinement may settle on the inner one, whose radius then
    calls a large disk small. Each disk is refined again from r (1 + ``SEARCH_BAND``); the
    result replaces it if it contains the inner circle (centres at most the difference of the
    radii apart, or within ``rim_tolerance`` r, at least 1 px: in perspective the face lies
    inside the silhouette but off its centre, toward the optical axis), is larger by more than
    twice the tolerance, within the classes' radius range and supported along at least
    ``min_rim_support``.
    """
    if len(found["x_px"]) == 0:
        return found
    x, y, r = found["x_px"], found["y_px"], found["r_px"]
    again = refine_rims(image, x, y, r * (1 + SEARCH_BAND), settings=settings,
                        max_shift=RESTART_SHIFT, g_min=g_min)
    tol = np.maximum(MIN_TOL_PX, settings.rim_tolerance * r)
    hi = np.max(radii_px) * (1 + settings.radius_tolerance + 0.05)
    take = (np.hypot(again["x_px"] - x, again["y_px"] - y)
            <= np.maximum(tol, again["r_px"] - r)) & (
        again["r_px"] > r + 2 * tol) & (again["r_px"] <= hi) & (
        again["support"] >= settings.min_rim_support)
    return {k: (np.where(take, again[k], v) if k in again else v) for k, v in found.items()}
