"""Disks found by their rims: circular Hough transform on an edge map, refined on rays.

Every disk has a rim, whatever its interior looks like (fringes, scratches, JPEG blocks, a dark
interior): PeGS and its descendants find disks with MATLAB ``imfindcircles``, a circular Hough
transform of the image gradient. This detector

1. **downsamples** the frame by an integer factor s = max(1, floor(d_min / ``downsample_d_px``))
   (block mean), so that the smallest class spans about 32 px: the Hough cost is then linear in
   the number of pixels and independent of d (measured in ``benchmarks/bench_analysis.py``);
2. makes two **Canny edge maps** of it (:func:`skimage.feature.canny`, sigma 1 px of the
   downsampled frame, hysteresis thresholds at quantiles of the gradient magnitude: relative,
   so that the lighting and the camera's gain do not matter): ``EDGE_QUANTILES`` = the 80th /
   90th percentiles (strong rims only) and, from d = ``FAINT_RIM_MIN_PX`` on, the 60th / 80th
   (also faint rims: in a dense pack the rims' blurred steps cover ~20-25 % of the pixels, so
   with fringes in the frame a pale disk's rim falls below the 90th percentile; measured on
   test2_1 of the shared photos, whose palest disk had no candidate with the first map alone);
3. takes the peaks of :func:`skimage.transform.hough_circle` of each map over each size
   class's radius range r (1 +- ``radius_tolerance``) (the best radius per pixel; maxima of
   its normalised vote over a window of +- 0.5 r, vote >= ``hough_threshold``; what
   ``hough_circle_peaks`` does with ``min_xdistance = min_ydistance = 0.5 r``, 10 x faster):
   the **candidates** (the union over the maps, repeats within 0.1 r dropped);
4. **refines** every candidate on the full-resolution frame, started from the Hough radius and,
   where that fails (support < ``min_rim_support``), again from every class's nominal radius
   (a small disk among large ones often peaks at the top of its class's range, on the circle
   through its neighbours' rims; the start of highest support is kept; a restart may move the
   centre by ``RESTART_SHIFT`` r at most): along ``N_RAYS`` rays from the
   centre, the radius of the strongest radial intensity step within r (1 +- 0.15) (parabolic
   sub-sample vertex), then a least-squares circle through those rim points (Kasa fit), outliers
   beyond ``rim_tolerance`` dropped, three times about the moving centre;
5. **rejects** by what real disks have in common: the rim's support (fraction of the rays inside
   the frame whose rim point lies within ``rim_tolerance`` of the fitted circle) at least
   ``min_rim_support``; at most ``max_overlap`` interpenetration with a stronger (higher support)
   kept disk (centre distance >= (1 - max_overlap)(r_i + r_j)); at least ``min_inside`` of the
   circle inside the frame; a fitted radius within the classes' range; then the partly hidden
   disks, judged on the part of their rim that no kept disk covers (:func:`reject`).

Each disk then takes the size class nearest its fitted radius (in log r). No assumption is made
about the interior: the centrosymmetry of the interior is reported elsewhere, never used here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

N_RAYS = 72  # rays of the rim refinement and of the support [-]
SEARCH_BAND = 0.15  # rim searched within r (1 +- SEARCH_BAND) along each ray: the Hough
# radius range (+- 0.12) and a margin for its radius step on the downsampled frame [-]
MIN_BAND_PX = 3.0  # ... and at least +- 3 px (small disks: the blur and a rim line's width)
MIN_TOL_PX = 1.0  # least rim tolerance [px]: sub-pixel rims on sharp small disks
RESTART_SHIFT = 0.25  # a restart (step 4) looks for a disk about the candidate's centre: it
# may move it by at most 0.25 r (else the circle tangent inside a larger disk wins) [-]
MIN_VISIBLE = 0.4  # least fraction of a partly hidden disk's rays not covered (step 5) [-]
EDGE_QUANTILES = ((0.8, 0.9), (0.6, 0.8))  # Canny hysteresis (low, high) quantiles of each
# edge map of the Hough stage [-] (module docstring, step 2)
FAINT_RIM_MIN_PX = 64.0  # the second (faint-rim) edge map from this smallest d on [px]: where
# the rim detector is the automatic choice's only detector (locate.AUTO_RIM_ONLY_PX). Below,
# the template finds faint disks by their interior, and the faint map's circles through a lens
# spot's slope (synthetic lens look, d = 57 px: 27 of 38 disks replaced by circles tangent
# inside them, support 0.5-0.56 against the true rims' 0.31-0.67) would outscore it.


@dataclass(frozen=True, kw_only=True)
class RimSettings:
    """Thresholds of the rim detector (every one decides what is kept).

    Attributes:
        radius_tolerance: Hough radius range of a class, r (1 +- tol) [-], in (0, 0.5).
        hough_threshold: least normalised Hough accumulator (fraction of the circle on edges)
            of a candidate [-], in (0, 1). Low on purpose: candidates are judged on step 5.
        min_rim_support: least fraction of rays whose rim point lies on the fitted circle [-],
            in (0, 1]. A disk's rim is visible along most of its circumference (contacts
            included: two touching rims make one edge); a circle through a gap or through the
            arcs of three neighbours is supported along a small fraction.
        max_overlap: largest apparent interpenetration of two kept disks as a fraction of
            the sum of their radii [-], in [0, 1). Disks do not interpenetrate, but thick disks
            seen in perspective (their side walls visible away from the optical axis) appear
            to: up to 0.21 between the reference circles of the shared photo
            static_IMG_0765 (0.07 on the others); a circle in a gap or through neighbours'
            arcs overlaps them by far more.
        min_inside: least fraction of the circle inside the frame [-], in (0, 1].
        rim_tolerance: distance from the circle within which a rim point supports it, as a
            fraction of r [-] (at least ``MIN_TOL_PX`` = 1 px), in (0, 0.25].
        downsample_d_px: the smallest class's diameter after downsampling [px], >= 16.
        min_edge_percentile: a rim point supports a circle only if its radial step is at
            least this percentile of the frame's gradient magnitude [%], in [0, 100): 80, the
            edge map's own lower hysteresis threshold (a step the edge map could not see is
            no rim: background texture, a fringe's faint tail).
    """

    radius_tolerance: float = 0.12
    hough_threshold: float = 0.2
    min_rim_support: float = 0.5
    max_overlap: float = 0.2
    min_inside: float = 0.6
    rim_tolerance: float = 0.04
    downsample_d_px: float = 32.0
    min_edge_percentile: float = 80.0

    def __post_init__(self):
        checks = {
            "radius_tolerance": (0.0, 0.5, False, False),
            "hough_threshold": (0.0, 1.0, False, False),
            "min_rim_support": (0.0, 1.0, False, True),
            "max_overlap": (0.0, 1.0, True, False),
            "min_inside": (0.0, 1.0, False, True),
            "rim_tolerance": (0.0, 0.25, False, True),
            "min_edge_percentile": (0.0, 100.0, True, False),
        }
        for name, (lo, hi, lo_in, hi_in) in checks.items():
            v = getattr(self, name)
            ok = (v >= lo if lo_in else v > lo) and (v <= hi if hi_in else v < hi)
            if not (np.isfinite(v) and ok):
                lb, rb = "[" if lo_in else "(", "]" if hi_in else ")"
                msg = f"{name} = {v!r} is out of range; valid range is {lb}{lo:g}, {hi:g}{rb}."
                raise ValueError(msg)
        if not (np.isfinite(self.downsample_d_px) and self.downsample_d_px >= 16):
            msg = (f"downsample_d_px = {self.downsample_d_px!r} is out of range; valid range is "
                   "[16, inf) px.")
            raise ValueError(msg)


def downsample(image: np.ndarray, factor: int) -> np.ndarray:
    """Block mean over factor x factor pixels (the trailing partial blocks dropped)."""
    if factor <= 1:
        return np.asarray(image, float)
    H, W = (s // factor * factor for s in image.shape)
    a = np.asarray(image[:H, :W], float)
    return a.reshape(H // factor, factor, W // factor, factor).mean(axis=(1, 3))


def edge_map(image: np.ndarray, quantiles: tuple[float, float] = EDGE_QUANTILES[0]
             ) -> np.ndarray:
    """Canny edges (sigma 1 px, hysteresis at the (low, high) ``quantiles`` of the gradient
    magnitude [-])."""
    from skimage.feature import canny

    return canny(np.asarray(image, float), sigma=1.0, low_threshold=quantiles[0],
                 high_threshold=quantiles[1], use_quantiles=True)


def hough_candidates(image: np.ndarray, radii_px, *, settings: RimSettings
                     ) -> np.ndarray:
    """Candidates (x, y, r) [px, full resolution] of the Hough stage (steps 1-3).

    ``radii_px``: the size classes' nominal radii [px].
    """
    from skimage.transform import hough_circle

    radii = np.sort(np.asarray(radii_px, float))
    s = max(1, int(math.floor(2 * radii[0] / settings.downsample_d_px)))
    small = downsample(image, s)
    out = []
    tol = settings.radius_tolerance
    maps = EDGE_QUANTILES if 2 * radii[0] >= FAINT_RIM_MIN_PX else EDGE_QUANTILES[:1]
    for edges, r in ((edge_map(small, q), r) for q in maps for r in radii):
        lo, hi = r * (1 - tol) / s, r * (1 + tol) / s
        rs = np.arange(max(2, int(math.floor(lo))), int(math.ceil(hi)) + 1)
        acc = hough_circle(edges, rs, normalize=True)
        best, arg = acc.max(axis=0), acc.argmax(axis=0)
        # peaks of the best radius's vote, at least 0.5 r apart (a square window; the
        # equivalent of hough_circle_peaks with min_x/ydistance, ~10 x faster)
        md = max(1, int(0.5 * r / s))
        top = (best == ndimage.maximum_filter(best, size=2 * md + 1, mode="constant")) & (
            best >= settings.hough_threshold)
        rr, cc = np.nonzero(top)
        n_max = int(1.2 * small.size / (math.pi * (r / s) ** 2)) + 4  # > disks that fit
        order = np.argsort(-best[rr, cc], kind="stable")[:n_max]
        rr, cc = rr[order], cc[order]
        out.append(np.c_[(cc + 0.5) * s - 0.5, (rr + 0.5) * s - 0.5, rs[arg[rr, cc]] * s])
    return np.concatenate(out) if out else np.empty((0, 3))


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
                max_shift: float = 0.5) -> dict:
    """Sub-pixel centres and radii of candidate disks and their rim support (step 4).

    Each iteration fits a circle to the rim points of either sign about the current circle;
    every disk keeps the state (the candidate included) of highest support, so a fit pulled
    by fringes or a neighbour never replaces a better-supported circle. Candidates supported
    along less than half ``min_rim_support`` at the start are not moved (cost only); a fit
    that moves the centre by more than ``max_shift`` r [-] or the radius by more than the
    searched band is not taken (it ran onto a neighbour's rim).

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


def _overlaps(x, y, r, kept, i, max_overlap) -> bool:
    if not kept:
        return False
    k = np.asarray(kept)
    return bool(np.any(np.hypot(x[k] - x[i], y[k] - y[i]) < (1 - max_overlap) * (r[k] + r[i])))


def reject(found: dict, radii_px, *, settings: RimSettings) -> np.ndarray:
    """Indices of the disks kept by support, radius range, frame border and overlap (step 5),
    strongest (highest support) first.

    Then a second pass for the partly hidden: a disk under its neighbours (thick disks seen in
    perspective, a disk tilted under another) shows its rim only where they do not cover it.
    Of the candidates left with at least half ``min_rim_support``, one is kept if its
    support over the rays *not* inside a kept disk (within ``rim_tolerance`` of its rim) is at
    least ``min_rim_support``, those rays at least ``MIN_VISIBLE`` of all, and it overlaps no
    kept disk by more than ``max_overlap`` (a circle in a gap overlaps its neighbours by far
    more, so this never admits one).
    """
    radii = np.asarray(radii_px, float)
    r = found["r_px"]
    lo = radii.min() * (1 - settings.radius_tolerance - 0.05)
    hi = radii.max() * (1 + settings.radius_tolerance + 0.05)
    plausible = (found["inside"] >= settings.min_inside) & (r >= lo) & (r <= hi)
    ok = plausible & (found["support"] >= settings.min_rim_support)
    idx = np.flatnonzero(ok)
    idx = idx[np.argsort(-found["support"][idx], kind="stable")]
    kept: list[int] = []
    x, y = found["x_px"], found["y_px"]
    for i in idx:
        if not _overlaps(x, y, r, kept, i, settings.max_overlap):
            kept.append(int(i))
    if "on" not in found:
        return np.asarray(kept, int)
    rest = np.flatnonzero(plausible & ~ok & (found["support"] >= 0.5 * settings.min_rim_support))
    rest = rest[np.argsort(-found["support"][rest], kind="stable")]
    th = np.linspace(0, 2 * np.pi, N_RAYS, endpoint=False)
    for i in rest:
        if not kept or _overlaps(x, y, r, kept, i, settings.max_overlap):
            continue
        k = np.asarray(kept)
        near = k[np.hypot(x[k] - x[i], y[k] - y[i]) < r[k] + r[i]]
        if len(near) == 0:
            continue
        tol = max(MIN_TOL_PX, settings.rim_tolerance * r[i])
        px_, py_ = x[i] + r[i] * np.cos(th), y[i] + r[i] * np.sin(th)
        hidden = (np.hypot(px_[:, None] - x[near], py_[:, None] - y[near]) < r[near] + tol
                  ).any(axis=1)
        vis = found["ray_inside"][i] & ~hidden
        if vis.sum() >= MIN_VISIBLE * N_RAYS and found["on"][i][vis].mean() >= (
                settings.min_rim_support):
            kept.append(int(i))
    return np.asarray(kept, int)


def size_classes(r_px, radii_px) -> np.ndarray:
    """Index of the class whose nominal radius is nearest (in log r) each fitted radius."""
    radii = np.asarray(radii_px, float)
    r = np.asarray(r_px, float)
    return np.argmin(np.abs(np.log(r[:, None] / radii[None, :])), axis=1).astype(int)


def _unique_candidates(cand: np.ndarray) -> np.ndarray:
    """Candidates (x, y, r) without the repeats of the edge maps: of candidates within 0.1 r
    of each other with radii within 10 %, the first (the strong edge map's) is kept."""
    if len(cand) < 2:
        return cand
    from scipy.spatial import cKDTree

    pairs = cKDTree(cand[:, :2]).query_pairs(0.1 * float(cand[:, 2].max()), output_type="ndarray")
    i, j = pairs.min(axis=1), pairs.max(axis=1)
    rep = (np.hypot(*(cand[i, :2] - cand[j, :2]).T) <= 0.1 * np.minimum(cand[i, 2], cand[j, 2])
           ) & (np.abs(cand[i, 2] - cand[j, 2]) <= 0.1 * np.minimum(cand[i, 2], cand[j, 2]))
    drop = np.zeros(len(cand), bool)
    drop[j[rep]] = True  # j > i: the later repeat (chains of repeats: all but the first)
    return cand[~drop]


def outer_rims(image: np.ndarray, found: dict, radii_px, *, settings: RimSettings) -> dict:
    """Each kept disk's outermost supported concentric rim (step 4b).

    A thick disk seen in perspective shows two concentric steps, its top face's edge and, ~10 %
    farther out, its silhouette (the side wall between them); a rim drawn as a line has two
    steps a line width apart. The refinement may settle on the inner one, whose radius then
    calls a large disk small. Each disk is refined again from r (1 + ``SEARCH_BAND``); the
    result replaces it if it is concentric (centre within ``rim_tolerance`` r, at least 1 px),
    larger by more than twice the tolerance, within the classes' radius range and supported
    along at least ``min_rim_support``.
    """
    if len(found["x_px"]) == 0:
        return found
    x, y, r = found["x_px"], found["y_px"], found["r_px"]
    again = refine_rims(image, x, y, r * (1 + SEARCH_BAND), settings=settings,
                        max_shift=RESTART_SHIFT)
    tol = np.maximum(MIN_TOL_PX, settings.rim_tolerance * r)
    hi = np.max(radii_px) * (1 + settings.radius_tolerance + 0.05)
    take = (np.hypot(again["x_px"] - x, again["y_px"] - y) <= tol) & (
        again["r_px"] > r + 2 * tol) & (again["r_px"] <= hi) & (
        again["support"] >= settings.min_rim_support)
    return {k: (np.where(take, again[k], v) if k in again else v) for k, v in found.items()}


def detect_rims(image: np.ndarray, diameters_px, *, settings: RimSettings | None = None
                ) -> dict:
    """Detect disks in one greyscale frame by their rims (steps 1-5 of the module).

    Args:
        image: one frame, one channel (rows, cols) [counts].
        diameters_px: the size classes' nominal diameters [px].
        settings: the thresholds (:class:`RimSettings`; defaults documented there).

    Returns:
        dict with ``x_px``, ``y_px`` (sub-pixel centres), ``r_px`` (fitted radius) [px],
        ``size_class`` (index into the sorted diameters), ``support`` and ``inside`` [-], and
        ``n_candidates`` (Hough candidates before the rejection).
    """
    st = RimSettings() if settings is None else settings
    radii = 0.5 * np.sort(np.asarray(diameters_px, float))
    img = np.asarray(image, float)
    cand = _unique_candidates(hough_candidates(img, radii, settings=st))
    found = refine_rims(img, cand[:, 0], cand[:, 1], cand[:, 2], settings=st)
    # candidates that fail from their Hough radius: again from every class's nominal radius
    # (unless within 3 % of it); the start of highest support is kept
    fail = np.flatnonzero(found["support"] < st.min_rim_support)
    starts, owner = [], []
    for r in radii:
        other = fail[np.abs(cand[fail, 2] - r) > 0.03 * r]
        starts.append(np.c_[cand[other, :2], np.full(len(other), r)])
        owner.append(other)
    starts, owner = np.concatenate(starts), np.concatenate(owner)
    if len(owner):
        again = refine_rims(img, starts[:, 0], starts[:, 1], starts[:, 2], settings=st,
                            max_shift=RESTART_SHIFT)
        order = np.argsort(again["support"], kind="stable")  # the best last: it wins below
        better = again["support"][order] > found["support"][owner[order]]
        for k in found:
            found[k][owner[order][better]] = again[k][order][better]
    keep = reject(found, radii, settings=st)
    out = {k: v[keep] for k, v in found.items() if k not in ("on", "ray_inside")}
    out = outer_rims(img, out, radii, settings=st)
    out["size_class"] = size_classes(out["r_px"], radii)
    out["n_candidates"] = len(cand)
    return out


def rim_support(image: np.ndarray, x_px, y_px, r_px, *, settings: RimSettings | None = None
                ) -> np.ndarray:
    """Rim support [-] of given disks (any detector's) without moving their centres.

    The best, over 7 radii spanning r (1 +- SEARCH_BAND), of the fraction of rays inside the
    frame whose strongest radial step (of either sign) lies within ``rim_tolerance`` of that
    radius: every detector's features are scored alike, whether or not it measured a radius.
    """
    st = RimSettings() if settings is None else settings
    x, y = np.asarray(x_px, float), np.asarray(y_px, float)
    r0 = np.broadcast_to(np.asarray(r_px, float), x.shape).copy()
    if len(x) == 0:
        return np.empty(0)
    best = np.zeros(len(x))
    img = np.asarray(image, float)
    g_min = edge_strength_threshold(img, st.min_edge_percentile)
    for k in np.linspace(-1.0, 1.0, 7):
        r = r0 * (1 + SEARCH_BAND * k)
        rim, inside = _rim_points(img, x, y, r, g_min)
        tol = np.maximum(MIN_TOL_PX, st.rim_tolerance * r)
        best = np.maximum(best, np.maximum(_support(rim[0], inside, r, tol),
                                           _support(rim[1], inside, r, tol)))
    return best
