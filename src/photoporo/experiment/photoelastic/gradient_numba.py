"""Compiled (numba) kernels of the photoelastic stage: |grad I|^2 (the fast path of
``intensity.squared_gradient``), disk means (``intensity.sample_disks``) and the bilinear
upsampling of ``chains.upsample``."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def squared_gradient_compiled(img):
    """One pass of the numpy reference's central differences (0 where a difference is
    missing on the frame's edge)."""
    H, W = img.shape
    out = np.zeros((H, W))
    inv2 = 1.0 / math.sqrt(2.0)
    for r in range(H):
        for c in range(W):
            s = 0.0
            if 0 < c < W - 1:
                g = 0.5 * (img[r, c + 1] - img[r, c - 1])
                s += g * g
            if 0 < r < H - 1:
                g = 0.5 * (img[r + 1, c] - img[r - 1, c])
                s += g * g
                if 0 < c < W - 1:
                    g = 0.5 * (img[r + 1, c + 1] - img[r - 1, c - 1]) * inv2
                    s += g * g
                    g = 0.5 * (img[r + 1, c - 1] - img[r - 1, c + 1]) * inv2
                    s += g * g
            out[r, c] = 0.5 * s
    return out


@njit(cache=True, nogil=True)
def disk_means(img, r0, c0, dr, dc):
    """Mean of ``img`` over the stencil (dr, dc) about each pixel (r0, c0), the pixels off
    the frame left out (NaN if none is on it)."""
    H, W = img.shape
    n = len(r0)
    out = np.empty(n)
    for j in range(n):
        s = 0.0
        k = 0
        for q in range(len(dr)):
            r = r0[j] + dr[q]
            c = c0[j] + dc[q]
            if 0 <= r < H and 0 <= c < W:
                s += img[r, c]
                k += 1
        out[j] = s / k if k > 0 else np.nan
    return out


@njit(cache=True, nogil=True)
def bilinear_rows(sm, i0, wr, j0, wc, keep):
    """out[i, j] = (1 - wr_i) t[i0_i, j] + wr_i t[i0_i + 1, j], t[a, j] = (1 - wc_j)
    sm[a, j0_j] + wc_j sm[a, j0_j + 1] (numpy's order of operations); 0 where ``keep`` is
    False (``keep`` of shape (0, 0): keep all)."""
    H, W = len(i0), len(j0)
    masked = keep.shape[0] == H
    out = np.empty((H, W))
    for i in range(H):
        a, w = i0[i], wr[i]
        for j in range(W):
            if masked and not keep[i, j]:
                out[i, j] = 0.0
                continue
            b, v = j0[j], wc[j]
            t0 = sm[a, b] * (1 - v) + sm[a, b + 1] * v
            t1 = sm[a + 1, b] * (1 - v) + sm[a + 1, b + 1] * v
            out[i, j] = t0 * (1 - w) + t1 * w
    return out
