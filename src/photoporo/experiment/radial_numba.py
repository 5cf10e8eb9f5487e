"""Compiled (numba) binned moments: the fast path of ``radial.radial_average_image``."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True, inline="always")
def _bin_of(image, mask, masked, bins, i, j):
    """The bin of pixel (i, j), or -1 if it is outside the bins, not finite or masked out."""
    b = bins[i, j]
    if b < 0 or not np.isfinite(image[i, j]) or (masked and not mask[i, j]):
        return -1
    return b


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
            b = _bin_of(image, mask, masked, bins, i, j)
            if b >= 0:
                n[b] += 1.0
                s1[b] += image[i, j]
    mean = np.full(nb, np.nan)
    for b in range(nb):
        if n[b] > 0:
            mean[b] = s1[b] / n[b]
    s2 = np.zeros(nb)
    for i in range(H):
        for j in range(W):
            b = _bin_of(image, mask, masked, bins, i, j)
            if b >= 0:
                dev = image[i, j] - mean[b]
                s2[b] += dev * dev
    return n, s1, s2
