"""Particle detection by a template matched to the disks' own look: the measured radial profile.

Whatever the particles look like (a bright lens spot in a dim disk, an evenly lit flat disk,
a bright disk with a dark rim on grey, a dark particle on a bright background), each one is a
radially symmetric pattern about its centre. The detector

1. correlates the frame with a soft-edged flat disk of each size class (zero mean over its
   support of radius 0.5 d + max(2 px, 0.15 d)), and keeps the local maxima (at least 0.4 d
   apart) that rise above 40 % of the typical (95th-percentile) peak;
2. refines every peak to sub-pixel precision by a least-squares paraboloid fitted to the
   correlation about it (:func:`_refine`);
3. measures the particles' mean radial intensity profile about those centres, makes it the
   template (zero mean, unit norm), and repeats 1-2 with it (``passes`` times);
4. refines all centres at once by least squares against a model image of every particle
   drawn with the learned profiles (:func:`refine_model`), which removes the pull of the
   neighbours' edges (0.1-0.25 px after step 2, ~0.01-0.03 px after step 4 on dense packs).
   Two Gauss-Newton steps below d = 40 px (``LARGE_DISK_PX``). From 40 px on, a sharp edge
   is a small fraction of a disk's pixels and a profile pooled about centres a pixel off is
   blurred: the refinement iterates to convergence (at most 6 steps) and, on the learning
   frame, learns the profiles again about the refined centres and refines once more
   (measured: flat 150-px disks 0.76 px -> 0.01 px; the same schedule below 40 px made small
   dark disks worse, 0.07 -> 0.11 px, so it is not used there).

All correlations are FFT-based (:func:`correlate`: real FFTs of a fast size, the template's
spectrum computed once per template), so the cost per frame does not grow with d. With
several size classes, each particle takes the class at whose scale the pack's pooled,
radius-normalised profile matches its own profile best
(:func:`photoporo.experiment.detection.sizeclass.profile_class`), and each class learns its own
template.
Darker-than-background particles: ``invert``.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy import fft, ndimage, signal

from .refine import refine_model
from .sizeclass import profile_class

PROFILE_STEP_PX = 0.5  # radial bin of the learned profile [px]
LARGE_DISK_PX = 40.0  # from this d on, the model refinement re-learns and converges [px]


def support_radius_px(d_px: float) -> float:
    """Radius of a template's support [px]: the disk plus a margin of max(2 px, 0.15 d)."""
    return 0.5 * d_px + max(2.0, 0.15 * d_px)


def _kernel_from_profile(rho_grid: np.ndarray, profile: np.ndarray, rmax: float) -> np.ndarray:
    h = int(math.ceil(rmax))
    off = np.arange(-h, h + 1, dtype=float)
    rho = np.hypot(*np.meshgrid(off, off, indexing="ij"))
    inside = rho <= rmax
    k = np.interp(rho, rho_grid, profile)
    k = np.where(inside, k - k[inside].mean(), 0.0)
    norm = math.sqrt(float((k**2).sum()))
    return k / norm if norm > 0 else k


def flat_disk_kernel(d_px: float) -> np.ndarray:
    """Zero-mean, unit-norm soft-edged disk of diameter ``d_px`` over its support."""
    rmax = support_radius_px(d_px)
    grid = np.arange(0.0, rmax + 2.0, PROFILE_STEP_PX)
    prof = np.clip(0.5 - (grid - 0.5 * d_px), 0.0, 1.0)
    return _kernel_from_profile(grid, prof, rmax)


def correlate(image: np.ndarray, kernel: np.ndarray, *, median: float | None = None
              ) -> np.ndarray:
    """Correlation of ``image`` with a centred odd ``kernel`` (same shape, FFT-based).

    The image is extended with its median (not zeros) so that the frame's edge does not look
    like a dark ring: the correlation of the extended image is that of the zero-padded
    I - median plus median x sum(kernel), computed as a circular correlation of a fast FFT
    size >= the frame + the kernel's half-width (no wrap-around reaches the frame), with
    the kernel's spectrum cached (later frames re-use the learned templates).
    :func:`correlate_reference` is the direct route (pad, :func:`scipy.signal.fftconvolve`).
    ``median``: the image's median if already known.
    """
    img = np.asarray(image, float)
    k = np.asarray(kernel, float)
    hr, hc = k.shape[0] // 2, k.shape[1] // 2
    med = float(np.median(img)) if median is None else float(median)
    H, W = img.shape
    shape = (fft.next_fast_len(max(H + hr, k.shape[0]), real=True),
             fft.next_fast_len(max(W + hc, k.shape[1]), real=True))
    spec = _kernel_spectrum(k.tobytes(), k.shape, shape)
    full = fft.irfft2(fft.rfft2(img - med, shape) * spec, shape)
    return full[hr:hr + H, hc:hc + W] + med * float(k.sum())


@functools.lru_cache(maxsize=16)
def _kernel_spectrum(kbytes: bytes, kshape: tuple[int, int], shape: tuple[int, int]
                     ) -> np.ndarray:
    """rfft2 of the flipped kernel at its centre's offset, read-only."""
    k = np.frombuffer(kbytes, dtype=float).reshape(kshape)
    spec = fft.rfft2(k[::-1, ::-1], shape)
    spec.flags.writeable = False
    return spec


def correlate_reference(image: np.ndarray, kernel: np.ndarray) -> np.ndarray:
    """:func:`correlate` by padding with the median and :func:`scipy.signal.fftconvolve`."""
    h = kernel.shape[0] // 2
    pad = np.pad(image, h, mode="constant", constant_values=float(np.median(image)))
    out = signal.fftconvolve(pad, kernel[::-1, ::-1], mode="same")
    return out[h:-h, h:-h] if h else out


def radial_profile(image: np.ndarray, x_px, y_px, *, rmax_px: float,
                   step_px: float = PROFILE_STEP_PX, compiled: bool = True
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Mean intensity against distance from the given centres (all particles pooled).

    Returns (rho_grid [px], profile [counts]); bins nobody reached are interpolated.
    ``compiled``: the sums by :func:`.refine_numba.pooled_profile_sums` (else numpy).
    """
    h = int(math.ceil(rmax_px)) + 1
    x = np.asarray(x_px, float)
    y = np.asarray(y_px, float)
    n_bins = int(math.floor(rmax_px / step_px)) + 2
    if compiled:
        from .refine_numba import pooled_profile_sums

        s, n = pooled_profile_sums(np.asarray(image, float), x, y, h, rmax_px + step_px,
                                   step_px, n_bins)
    else:
        off = np.arange(-h, h + 1)
        oy, ox = np.meshgrid(off, off, indexing="ij")
        xi, yi = np.rint(x).astype(int), np.rint(y).astype(int)
        cols = xi[:, None, None] + ox[None]
        rows = yi[:, None, None] + oy[None]
        rho = np.hypot(cols - x[:, None, None], rows - y[:, None, None])
        ok = (rows >= 0) & (rows < image.shape[0]) & (cols >= 0) & (cols < image.shape[1]) & (
            rho <= rmax_px + step_px)
        vals = image[rows[ok], cols[ok]]
        b = np.floor(rho[ok] / step_px).astype(int)
        s = np.bincount(b, weights=vals, minlength=n_bins)[:n_bins]
        n = np.bincount(b, minlength=n_bins)[:n_bins]
    grid = (np.arange(n_bins) + 0.5) * step_px
    good = n > 0
    prof = np.interp(grid, grid[good], s[good] / n[good])
    return np.r_[0.0, grid], np.r_[prof[0], prof]


def _peaks(corr: np.ndarray, d_px: float, *, compiled: bool = True) -> np.ndarray:
    """Local maxima (row, col) of ``corr`` at least ~0.4 d apart, above 40 % of the 95th
    percentile of the peaks (and 20 % of the map's 99.5th percentile).

    The pixels that are the largest within a (2m+1)^2 square, m = int(0.4 d):
    :func:`.detect_numba.window_maxima` (``compiled``; else the reference, a separable
    :func:`scipy.ndimage.maximum_filter`: the same pixels); of plateaus and near ties
    closer than m only the higher (then the first) is kept.
    """
    top = float(np.percentile(corr[::3, ::3], 99.5))
    if not top > 0:
        return np.empty((0, 2), int)
    m = max(1, int(0.4 * d_px))
    if compiled:
        from .detect_numba import window_maxima

        pk = np.argwhere(window_maxima(np.ascontiguousarray(corr, float), m, 0.2 * top))
    else:
        mx = ndimage.maximum_filter(corr, size=2 * m + 1, mode="nearest")
        pk = np.argwhere((corr == mx) & (corr > 0.2 * top))
    if len(pk) == 0:
        return pk
    h = corr[pk[:, 0], pk[:, 1]]
    keep = h > 0.4 * np.percentile(h, 95)
    pk, h = pk[keep], h[keep]
    if len(pk) > 1:  # ties on a plateau: keep one per neighbourhood
        from scipy.spatial import cKDTree

        pairs = cKDTree(pk).query_pairs(m, output_type="ndarray")
        if len(pairs):
            drop = np.where(h[pairs[:, 0]] >= h[pairs[:, 1]], pairs[:, 1], pairs[:, 0])
            ok = np.ones(len(pk), bool)
            ok[drop] = False
            pk = pk[ok]
    return pk


def _refine(corr: np.ndarray, peaks: np.ndarray, d_px: float, iterations: int = 3
            ) -> np.ndarray:
    """Sub-pixel (row, col) of the peaks: vertex of a least-squares paraboloid.

    The paraboloid a + b x + c y + d x^2 + e x y + f y^2 is fitted to the correlation over a
    (2h+1)^2 window, h = max(1, round(0.1 d)), about the peak's pixel; when the vertex lies
    more than half a pixel away the window moves there and the fit is repeated. The
    correlation peak is smooth over the window (its width is ~d/2), so a paraboloid is a good
    local model and the vertex is not pulled towards the pixel (no pixel locking).
    """
    h = max(1, int(round(0.1 * d_px)))
    off = np.arange(-h, h + 1, dtype=float)
    oy, ox = (a.ravel() for a in np.meshgrid(off, off, indexing="ij"))
    A = np.c_[np.ones_like(ox), ox, oy, ox**2, ox * oy, oy**2]
    pinv = np.linalg.pinv(A)
    rc = np.asarray(peaks, int).copy()
    shape = corr.shape
    out = rc.astype(float)
    active = np.ones(len(rc), bool)
    for _ in range(iterations):
        r = np.clip(rc[:, 0:1] + oy[None].astype(int), 0, shape[0] - 1)
        c = np.clip(rc[:, 1:2] + ox[None].astype(int), 0, shape[1] - 1)
        coef = corr[r, c] @ pinv.T
        _, b, cc, dxx, exy, fyy = coef.T
        det = 4 * dxx * fyy - exy**2
        ok = (det > 0) & (dxx < 0)
        with np.errstate(invalid="ignore", divide="ignore"):
            vx = np.where(ok, (-2 * fyy * b + exy * cc) / np.where(ok, det, 1), 0.0)
            vy = np.where(ok, (-2 * dxx * cc + exy * b) / np.where(ok, det, 1), 0.0)
        vx, vy = np.clip(vx, -h, h), np.clip(vy, -h, h)
        out[active, 0] = rc[active, 0] + vy[active]
        out[active, 1] = rc[active, 1] + vx[active]
        move = active & ((np.abs(vx) > 0.5) | (np.abs(vy) > 0.5))
        if not move.any():
            break
        rc[move] = np.rint(out[move]).astype(int)
        active = move
    return out


def detect_template(image: np.ndarray, diameters_px, *, invert: bool = False, passes: int = 2
                    ) -> dict:
    """Detect the particles of one frame with a learned radial template (see module).

    Args:
        image: one greyscale frame (rows, cols) [counts].
        diameters_px: the size classes' diameters d [px] (one or more).
        invert: particles darker than the background.
        passes: template-learning passes after the flat-disk start (>= 0).

    Returns:
        dict with ``x_px``, ``y_px`` (sub-pixel centres), ``size_class`` (index into
        ``diameters_px``), ``score`` (the peak correlation, counts x unit template) and
        ``profiles`` (the learned (rho, profile) per class, for re-use on later frames).
    """
    img = np.asarray(image, float)
    if invert:
        img = float(img.max()) - img
    ds = [float(d) for d in np.atleast_1d(diameters_px)]
    kernels = [flat_disk_kernel(d) for d in ds]
    return _detect_with(img, ds, kernels, passes=passes)


def detect_with_profiles(image: np.ndarray, diameters_px, profiles, *, invert: bool = False
                         ) -> dict:
    """:func:`detect_template` with the templates learned on another frame (no learning)."""
    img = np.asarray(image, float)
    if invert:
        img = float(img.max()) - img
    ds = [float(d) for d in np.atleast_1d(diameters_px)]
    kernels = [_kernel_from_profile(g, p, support_radius_px(d))
               for d, (g, p) in zip(ds, profiles, strict=True)]
    return _detect_with(img, ds, kernels, passes=0, profiles=profiles)


def _detect_with(img, ds, kernels, *, passes, profiles=None, model_iterations=2) -> dict:
    med = float(np.median(img))
    for k in range(passes + 1):
        corrs = np.stack([correlate(img, ker, median=med) for ker in kernels])
        if len(ds) == 1:
            best, cls_map = corrs[0], np.zeros(img.shape, int)
        else:  # normalised correlation: comparable between sizes
            ncc = np.stack([c / _local_norm(img, k) for c, k in zip(corrs, kernels,
                                                                      strict=True)])
            best, cls_map = ncc.max(axis=0), ncc.argmax(axis=0)
        d_min = min(ds)
        pk = _peaks(best, d_min)
        if len(pk) == 0:
            return {"x_px": np.empty(0), "y_px": np.empty(0), "size_class": np.empty(0, int),
                    "score": np.empty(0), "profiles": profiles}
        cls = cls_map[pk[:, 0], pk[:, 1]]
        # drop peaks inside a bigger neighbour (the small template fits inside large disks)
        pk, cls = _suppress(pk, cls, ds, best)
        rc = np.empty((len(pk), 2))
        for c in np.unique(cls):
            sel = cls == c
            rc[sel] = _refine(corrs[c], pk[sel], ds[c])
        if len(ds) > 1:
            cls = profile_class(img, rc[:, 1], rc[:, 0], ds)
        if k < passes:
            profiles = []
            for c, d in enumerate(ds):
                sel = cls == c
                if sel.sum() < 3:  # too few to learn from: keep the previous template
                    profiles.append(None)
                    continue
                profiles.append(radial_profile(img, rc[sel, 1], rc[sel, 0],
                                               rmax_px=support_radius_px(d) + 1.0))
            kernels = [kernels[c] if p is None else
                       _kernel_from_profile(p[0], p[1], support_radius_px(d))
                       for c, (d, p) in enumerate(zip(ds, profiles, strict=True))]
    score = best[pk[:, 0], pk[:, 1]]
    x, y = rc[:, 1], rc[:, 0]
    if profiles is not None and model_iterations > 0:
        large = min(ds) >= LARGE_DISK_PX
        its = 6 if large else model_iterations
        x, y = refine_model(img, x, y, cls, ds, profiles, iterations=its)
        if large and passes > 0:  # re-learn the profiles about the refined centres, refine
            profiles = [p if p is None or (cls == c).sum() < 3 else
                        radial_profile(img, x[cls == c], y[cls == c],
                                       rmax_px=support_radius_px(ds[c]) + 1.0)
                        for c, p in enumerate(profiles)]
            x, y = refine_model(img, x, y, cls, ds, profiles, iterations=its)
    return {"x_px": x, "y_px": y, "size_class": cls.astype(int), "score": score,
            "profiles": profiles}


def _local_norm(img: np.ndarray, kernel: np.ndarray) -> np.ndarray:
    """sqrt of the sum of (I - local mean)^2 over the kernel's support, per pixel (FFT)."""
    support = (kernel != 0).astype(float)
    n = support.sum()
    s1 = correlate(img, support)
    s2 = correlate(img**2, support)
    return np.sqrt(np.clip(s2 - s1**2 / n, 1e-9, None))


def _suppress(pk, cls, ds, best):
    """Keep, of peaks closer than 0.45 (d_i + d_j)/2, the one with the higher correlation."""
    if len(ds) == 1 or len(pk) < 2:
        return pk, cls
    from scipy.spatial import cKDTree

    h = best[pk[:, 0], pk[:, 1]]
    order = np.argsort(-h)
    keep = np.ones(len(pk), bool)
    tree = cKDTree(pk)
    dd = np.asarray(ds)
    for i in order:
        if not keep[i]:
            continue
        for j in tree.query_ball_point(pk[i], 0.5 * dd.max()):
            if j != i and keep[j] and np.hypot(*(pk[i] - pk[j])) < 0.45 * (dd[cls[i]]
                                                                             + dd[cls[j]]):
                keep[j] = False
    return pk[keep], cls[keep]
