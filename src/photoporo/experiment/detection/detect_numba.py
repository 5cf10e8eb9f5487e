"""Compiled (numba) window maxima: the fast path of the peak finding in :mod:`.detect`."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def window_maxima(a, m, threshold):
    """Pixels above ``threshold`` that no pixel within the (2m+1)^2 window (clipped to the
    image) exceeds: ``(a == maximum_filter(a, 2m + 1, mode="nearest")) & (a > threshold)``.

    Each pixel is first compared with its 8 neighbours (almost every pixel of a smooth map
    has a larger one), and only the 3x3 maxima scan the whole window.
    """
    H, W = a.shape
    out = np.zeros((H, W), np.bool_)
    for r in range(H):
        r0, r1 = max(r - 1, 0), min(r + 1, H - 1)
        w0, w1 = max(r - m, 0), min(r + m, H - 1)
        for c in range(W):
            v = a[r, c]
            if not v > threshold:
                continue
            top = True
            for rr in range(r0, r1 + 1):
                for cc in range(max(c - 1, 0), min(c + 1, W - 1) + 1):
                    if a[rr, cc] > v:
                        top = False
            if not top:
                continue
            c0, c1 = max(c - m, 0), min(c + m, W - 1)
            for rr in range(w0, w1 + 1):
                for cc in range(c0, c1 + 1):
                    if a[rr, cc] > v:
                        top = False
                        break
                if not top:
                    break
            out[r, c] = top
    return out
