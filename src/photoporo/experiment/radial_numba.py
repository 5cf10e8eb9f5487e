"""Compiled (numba) binned moments: the fast path of ``radial.radial_average_image``."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def binned_moments(image, mask, bins, nb):
    """Per bin: count, sum and sum of squared deviations from the bin mean of the finite
    ``image`` pixels with ``bins`` >= 0 (and ``mask``, unless it has shape (0, 0)),
    accumulated in pixel order like :func:`numpy.bincount` (the same sums)."""
    H, W = image.shape
    masked = mask.shape[0] == H
    n = np.zeros(nb)
    s1 = np.zeros(nb)
    for i in range(H):
        for j in range(W):
            b = bins[i, j]
            v = image[i, j]
            if b < 0 or not np.isfinite(v) or (masked and not mask[i, j]):
                continue
            n[b] += 1.0
            s1[b] += v
    mean = np.full(nb, np.nan)
    for b in range(nb):
        if n[b] > 0:
            mean[b] = s1[b] / n[b]
    s2 = np.zeros(nb)
    for i in range(H):
        for j in range(W):
            b = bins[i, j]
            v = image[i, j]
            if b < 0 or not np.isfinite(v) or (masked and not mask[i, j]):
                continue
            dev = v - mean[b]
            s2[b] += dev * dev
    return n, s1, s2
