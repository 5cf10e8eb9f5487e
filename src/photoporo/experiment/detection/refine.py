"""The whole-frame model fit of located disks (sub-pixel refinement) and the symmetry score.

:func:`refine_model` refines all centres at once by least squares against a model image of
every particle drawn with its learned radial profile (step 4 of :mod:`.detect`), which removes
the pull of the neighbours' edges; :func:`symmetry_score` measures how centrosymmetric a disk
is about a located centre (the quality score of :mod:`.locate`). The compiled passes are in
:mod:`.refine_numba`; the numpy code here is their reference.
"""

from __future__ import annotations

import math
import threading

import numpy as np
from scipy import ndimage


def model_margin_px(d_px: float) -> float:
    """How far beyond d/2 the model of :func:`refine_model` draws a particle [px]:
    0.1 d - 0.5, within [0.5, 2] (a wider margin double-counts the neighbours that the learned
    profile already holds on average, and the iterations of small dense disks then drift)."""
    return float(np.clip(0.1 * d_px - 0.5, 0.5, 2.0))


def symmetry_score(image: np.ndarray, x_px, y_px, *, d_px: float, compiled: bool = True
                   ) -> np.ndarray:
    """Per feature: correlation of the disk of radius d/2 about it with its 180-degree turn.

    A disk of any look is centrosymmetric about its true centre, so the score is near 1 for a
    well-centred feature and falls for one sitting on a rim or between particles. Patches are
    sampled with bilinear interpolation at the sub-pixel centre (``compiled``: numba,
    :func:`.refine_numba.symmetry_scores`; else :func:`scipy.ndimage.map_coordinates`).
    """
    img = np.asarray(image, float)
    r = 0.5 * d_px
    h = int(math.ceil(r))
    off = np.arange(-h, h + 1, dtype=float)
    oy, ox = np.meshgrid(off, off, indexing="ij")
    inside = np.hypot(oy, ox) <= r
    oy, ox = oy[inside], ox[inside]
    if compiled:
        from .refine_numba import symmetry_scores

        return symmetry_scores(img, np.asarray(x_px, float), np.asarray(y_px, float),
                               oy.astype(float), ox.astype(float))
    x = np.asarray(x_px, float)[:, None]
    y = np.asarray(y_px, float)[:, None]
    a = ndimage.map_coordinates(img, [y + oy, x + ox], order=1, mode="nearest")
    b = ndimage.map_coordinates(img, [y - oy, x - ox], order=1, mode="nearest")
    a = a - a.mean(axis=1, keepdims=True)
    b = b - b.mean(axis=1, keepdims=True)
    den = np.sqrt((a**2).sum(axis=1) * (b**2).sum(axis=1))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, (a * b).sum(axis=1) / np.where(den > 0, den, 1.0), 0.0)


def refine_model(image: np.ndarray, x_px, y_px, size_class, diameters_px, profiles, *,
                 iterations: int = 3, tol_px: float = 0.01, compiled: bool = True
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares refinement of all centres against a model image of every particle.

    The frame is modelled as M = B + sum_j a_j (P_j(|p - x_j|) - B) over each particle's disk
    (radius d/2 + :func:`model_margin_px`), with P_j the learned radial profile of its class
    and B the level of the pixels no particle covers. The fit is robust (Tukey's biweight,
    c = 4.685 x 1.4826 x the median absolute residual): pixels the model cannot explain (a
    water-filled pore among oil-filled ones, a reflection) get no weight. Each Gauss-Newton
    (Jacobi) step solves, for every particle at once, the 3x3 normal equations of its
    position and amplitude a against the residual I - M, which already contains its
    neighbours: their pull on the centre (their edges inside the template's window) is
    removed rather than averaged in.

    The iterations stop (after at least two) when 90 % of the centres moved less than
    ``tol_px`` in the last one, or after ``iterations``. ``compiled`` runs the two passes of
    each step with numba (:mod:`.refine_numba`, the same arithmetic in float64; the numpy
    code below is the reference and the fallback).

    Returns:
        (x_px, y_px) refined.
    """
    img = np.asarray(image, float)
    flat_img = img.ravel()
    H, W = img.shape
    x = np.asarray(x_px, float).copy()
    y = np.asarray(y_px, float).copy()
    cls = np.asarray(size_class, int)
    ds = [float(d) for d in np.atleast_1d(diameters_px)]
    amp = np.ones(len(x))
    tables = {}
    for c, d in enumerate(ds):
        if profiles is None or profiles[c] is None or not (cls == c).any():
            continue
        g, p = profiles[c]
        rcut = 0.5 * d + model_margin_px(d)
        h = int(math.ceil(rcut)) + 1
        off = np.arange(-h, h + 1)
        oy, ox = (v.ravel() for v in np.meshgrid(off, off, indexing="ij"))
        near = np.hypot(oy, ox) <= rcut + 0.75  # offsets that can fall inside the disk
        step = 1.0 / 16.0  # profile look-up table [px]
        grid = np.arange(0.0, rcut + 2.0, step)
        P = np.interp(grid, g, p).astype(np.float32)
        dP = np.interp(grid, g, np.gradient(p, g)).astype(np.float32)
        tables[c] = (rcut, oy[near], ox[near], 1.0 / step, P, dP)
    if compiled and tables:
        try:
            from . import refine_numba
        except ImportError:  # pragma: no cover - numba is a core dependency
            refine_numba = None
        if refine_numba is not None:
            return _refine_compiled(refine_numba, flat_img, (H, W), x, y, amp, cls, ds,
                                    tables, iterations, tol_px)
    for it in range(iterations):
        parts = []
        for c, (rcut, oy, ox, inv, P, dP) in tables.items():
            sel = np.flatnonzero(cls == c)
            xs, ys = x[sel], y[sel]
            rows = np.rint(ys).astype(np.int64)[:, None] + oy[None]
            cols = np.rint(xs).astype(np.int64)[:, None] + ox[None]
            dx = (cols - xs[:, None]).astype(np.float32)
            dy = (rows - ys[:, None]).astype(np.float32)
            rho = np.sqrt(dx * dx + dy * dy)
            ok = (rho <= rcut) & (rows >= 0) & (rows < H) & (cols >= 0) & (cols < W)
            flat = np.where(ok, rows * W + cols, 0)
            k = np.minimum((rho * inv).astype(np.int64), len(P) - 1)
            parts.append((sel, flat, ok, dx, dy, rho, P[k], dP[k]))
        if not parts:
            break
        n_cov = np.zeros(H * W)
        for _sel, flat, ok, *_ in parts:
            n_cov += np.bincount(flat[ok], minlength=H * W)
        free = n_cov == 0
        B = float(np.median(flat_img[free][::4])) if free.any() else 0.0
        model = np.full(H * W, B)
        for sel, flat, ok, _dx, _dy, _rho, prof, _dp in parts:
            model += np.bincount(flat[ok], weights=(amp[sel, None] * (prof - B))[ok],
                                 minlength=H * W)
        res_img = flat_img - model
        covered = res_img[~free]
        mad = float(np.median(np.abs(covered[::4]))) if covered.size else 0.0
        c_t = 4.685 * 1.4826 * max(mad, 1e-6)
        moves = []
        for sel, flat, ok, dx, dy, rho, prof, dp in parts:
            r = res_img[flat].astype(np.float32)
            w = np.where(ok, np.clip(1.0 - (r / c_t) ** 2, 0.0, None) ** 2, 0.0)
            with np.errstate(invalid="ignore", divide="ignore"):
                inv_rho = np.where(rho > 0, 1.0 / np.where(rho > 0, rho, 1.0), 0.0)
            g = (-amp[sel, None]).astype(np.float32) * dp * inv_rho
            jx, jy, ja = g * dx, g * dy, prof - np.float32(B)
            wjx, wjy, wja = w * jx, w * jy, w * ja
            Hm = np.empty((len(sel), 3, 3))  # sums accumulate in float64
            Hm[:, 0, 0] = (wjx * jx).sum(1, dtype=float)
            Hm[:, 1, 1] = (wjy * jy).sum(1, dtype=float)
            Hm[:, 2, 2] = (wja * ja).sum(1, dtype=float)
            Hm[:, 0, 1] = Hm[:, 1, 0] = (wjx * jy).sum(1, dtype=float)
            Hm[:, 0, 2] = Hm[:, 2, 0] = (wjx * ja).sum(1, dtype=float)
            Hm[:, 1, 2] = Hm[:, 2, 1] = (wjy * ja).sum(1, dtype=float)
            gv = np.stack([(wjx * r).sum(1, dtype=float), (wjy * r).sum(1, dtype=float),
                           (wja * r).sum(1, dtype=float)], axis=1)
            good = np.linalg.det(Hm) > 1e-12 * np.einsum("nii->n", Hm) ** 3
            step = np.zeros((len(sel), 3))
            step[good] = np.linalg.solve(Hm[good], gv[good][..., None])[..., 0]
            lim = 0.25 * ds[cls[sel[0]]]
            moves.append(np.hypot(step[:, 0], step[:, 1]))
            x[sel] += np.clip(step[:, 0], -lim, lim)
            y[sel] += np.clip(step[:, 1], -lim, lim)
            amp[sel] = np.clip(amp[sel] + step[:, 2], 0.2, 5.0)
        if it >= 1 and moves and np.percentile(np.concatenate(moves), 90) < tol_px:
            break
    return x, y


_BUFFERS = threading.local()


def _work_buffers(n: int) -> list[np.ndarray]:
    """Four float64 work arrays of n pixels for the compiled passes, kept per thread and
    re-used from frame to frame (the pages of fresh arrays cost ~1/3 of a pass to map)."""
    bufs = getattr(_BUFFERS, "arrays", None)
    if bufs is None or len(bufs[0]) != n:
        bufs = [np.empty(n) for _ in range(4)]
        _BUFFERS.arrays = bufs
    return bufs


def _refine_compiled(mn, flat_img, shape, x, y, amp, cls, ds, tables, iterations, tol_px):
    """:func:`refine_model`'s iterations with the compiled passes of :mod:`.refine_numba`."""
    H, W = shape
    K = len(ds)
    empty = (0.0, np.empty(0, int), np.empty(0, int), 1.0, np.zeros(1), np.zeros(1))
    tab = [tables.get(c, empty) for c in range(K)]
    oys = np.concatenate([t[1] for t in tab]).astype(np.int64)
    oxs = np.concatenate([t[2] for t in tab]).astype(np.int64)
    offs = np.r_[0, np.cumsum([len(t[1]) for t in tab])].astype(np.int64)
    rcuts = np.array([t[0] for t in tab], float)
    invs = np.array([t[3] for t in tab], float)
    Ps = np.concatenate([t[4] for t in tab]).astype(float)
    dPs = np.concatenate([t[5] for t in tab]).astype(float)
    plens = np.array([len(t[4]) for t in tab], np.int64)
    poffs = np.r_[0, np.cumsum(plens)].astype(np.int64)
    sel = np.isin(cls, list(tables))
    cls_c = np.where(sel, cls, -1).astype(np.int64)
    lim = 0.25 * np.asarray(ds)[np.where(sel, cls, 0)]
    n_cov, s_p, s_a, res_img = _work_buffers(H * W)
    for it in range(iterations):
        mn.scatter_model(x, y, amp, cls_c, H, W, oys, oxs, offs, rcuts, invs, Ps, poffs,
                         plens, n_cov, s_p, s_a)
        B, mad = mn.model_residual(flat_img, n_cov, s_p, s_a, res_img)
        c_t = 4.685 * 1.4826 * max(mad, 1e-6)
        st = mn.gauss_newton_steps(x, y, amp, cls_c, res_img, B, c_t, H, W, oys, oxs, offs,
                                   rcuts, invs, Ps, dPs, poffs, plens)
        moves = np.hypot(st[sel, 0], st[sel, 1])
        x[sel] += np.clip(st[sel, 0], -lim[sel], lim[sel])
        y[sel] += np.clip(st[sel, 1], -lim[sel], lim[sel])
        amp[sel] = np.clip(amp[sel] + st[sel, 2], 0.2, 5.0)
        if it >= 1 and moves.size and np.percentile(moves, 90) < tol_px:
            break
    return x, y
