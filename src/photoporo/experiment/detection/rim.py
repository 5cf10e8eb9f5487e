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

from .rimfit import (
    MIN_TOL_PX,
    N_RAYS,
    RESTART_SHIFT,
    SEARCH_BAND,
    _rim_points,
    _support,
    edge_strength_threshold,
    outer_rims,
    refine_rims,
)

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
    g_min = edge_strength_threshold(img, st.min_edge_percentile)  # once per frame
    found = refine_rims(img, cand[:, 0], cand[:, 1], cand[:, 2], settings=st, g_min=g_min)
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
                            max_shift=RESTART_SHIFT, g_min=g_min)
        order = np.argsort(again["support"], kind="stable")  # the best last: it wins below
        better = again["support"][order] > found["support"][owner[order]]
        for k in found:
            found[k][owner[order][better]] = again[k][order][better]
    keep = reject(found, radii, settings=st)
    out = {k: v[keep] for k, v in found.items() if k not in ("on", "ray_inside")}
    out = outer_rims(img, out, radii, settings=st, g_min=g_min)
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
