"""Compiled (numba) |grad I|^2: the fast path of ``intensity.squared_gradient``."""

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
