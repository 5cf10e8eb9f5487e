"""Compiled (numba) passes of :func:`photoporo.experiment.detection.refine.refine_model`.

The same arithmetic as the numpy reference in ``refine.refine_model`` (float64 throughout
instead of its float32 temporaries), particle by particle and without the (n, offsets)
temporaries: the model's scatter (pass 1), the residual image with its two medians (the
background level and the residual's scale), and each particle's 3x3 normal equations (pass 2).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def scatter_model(x, y, amp, cls, H, W, oys, oxs, offs, rcuts, invs, Ps, poffs, plens, n_cov,
                  s_p, s_a):
    """Per pixel, into the (H W,) arrays given (re-used: fresh pages cost more than the
    pass): the number of particle disks covering it, sum a_j P_j and sum a_j."""
    n_cov[:] = 0.0
    s_p[:] = 0.0
    s_a[:] = 0.0
    for j in range(len(x)):
        c = cls[j]
        if c < 0:
            continue
        r0 = int(np.rint(y[j]))
        c0 = int(np.rint(x[j]))
        for q in range(offs[c], offs[c + 1]):
            row = r0 + oys[q]
            col = c0 + oxs[q]
            if row < 0 or row >= H or col < 0 or col >= W:
                continue
            dx = col - x[j]
            dy = row - y[j]
            rho = math.sqrt(dx * dx + dy * dy)
            if rho > rcuts[c]:
                continue
            k = min(int(rho * invs[c]), plens[c] - 1)
            f = row * W + col
            n_cov[f] += 1.0
            s_p[f] += amp[j] * Ps[poffs[c] + k]
            s_a[f] += amp[j]
    return n_cov, s_p, s_a


@njit(cache=True, nogil=True)
def model_residual(img, n_cov, s_p, s_a, res):
    """(B, mad) as the numpy reference computes them, and I - M into ``res``: B = median of
    every 4th pixel no disk covers (0 if none), M = B + sum a_j P_j - B sum a_j, mad =
    median of every 4th |I - M| of the covered pixels (0 if none)."""
    n = img.size
    n_free = 0
    for i in range(n):
        if n_cov[i] == 0:
            n_free += 1
    B = 0.0
    if n_free > 0:
        buf = np.empty((n_free + 3) // 4)
        k = q = 0
        for i in range(n):
            if n_cov[i] == 0:
                if q % 4 == 0:
                    buf[k] = img[i]
                    k += 1
                q += 1
        B = np.median(buf[:k])
    buf2 = np.empty((n - n_free + 3) // 4)
    k = q = 0
    for i in range(n):
        r = img[i] - ((B + s_p[i]) - B * s_a[i])
        res[i] = r
        if n_cov[i] != 0:
            if q % 4 == 0:
                buf2[k] = abs(r)
                k += 1
            q += 1
    mad = np.median(buf2[:k]) if k > 0 else 0.0
    return B, mad


@njit(cache=True, nogil=True)
def gauss_newton_steps(x, y, amp, cls, res, B, c_t, H, W, oys, oxs, offs, rcuts, invs, Ps,
                       dPs, poffs, plens):
    """Per particle: the (dx, dy, da) step of its biweighted 3x3 normal equations."""
    n = len(x)
    out = np.zeros((n, 3))
    for j in range(n):
        c = cls[j]
        if c < 0:
            continue
        r0 = int(np.rint(y[j]))
        c0 = int(np.rint(x[j]))
        hxx = hyy = haa = hxy = hxa = hya = 0.0
        gx = gy = ga = 0.0
        for q in range(offs[c], offs[c + 1]):
            row = r0 + oys[q]
            col = c0 + oxs[q]
            if row < 0 or row >= H or col < 0 or col >= W:
                continue
            dx = col - x[j]
            dy = row - y[j]
            rho = math.sqrt(dx * dx + dy * dy)
            if rho > rcuts[c]:
                continue
            k = min(int(rho * invs[c]), plens[c] - 1)
            r = res[row * W + col]
            u = 1.0 - (r / c_t) ** 2
            if u <= 0.0:
                continue
            w = u * u
            g = -amp[j] * dPs[poffs[c] + k] / rho if rho > 0 else 0.0
            jx, jy, ja = g * dx, g * dy, Ps[poffs[c] + k] - B
            hxx += w * jx * jx
            hyy += w * jy * jy
            haa += w * ja * ja
            hxy += w * jx * jy
            hxa += w * jx * ja
            hya += w * jy * ja
            gx += w * jx * r
            gy += w * jy * r
            ga += w * ja * r
        det = (hxx * (hyy * haa - hya * hya) - hxy * (hxy * haa - hya * hxa)
               + hxa * (hxy * hya - hyy * hxa))
        tr = hxx + hyy + haa
        if not det > 1e-12 * tr**3:
            continue
        out[j, 0] = (gx * (hyy * haa - hya * hya) - hxy * (gy * haa - hya * ga)
                     + hxa * (gy * hya - hyy * ga)) / det
        out[j, 1] = (hxx * (gy * haa - hya * ga) - gx * (hxy * haa - hya * hxa)
                     + hxa * (hxy * ga - gy * hxa)) / det
        out[j, 2] = (hxx * (hyy * ga - gy * hya) - hxy * (hxy * ga - gy * hxa)
                     + gx * (hxy * hya - hyy * hxa)) / det
    return out


@njit(cache=True, nogil=True)
def _bilinear(img, r, c):
    """``scipy.ndimage.map_coordinates(order=1, mode="nearest")`` at one point."""
    H, W = img.shape
    r = min(max(r, 0.0), H - 1.0)
    c = min(max(c, 0.0), W - 1.0)
    r0 = min(int(math.floor(r)), H - 2) if H > 1 else 0
    c0 = min(int(math.floor(c)), W - 2) if W > 1 else 0
    fr, fc = r - r0, c - c0
    r1, c1 = min(r0 + 1, H - 1), min(c0 + 1, W - 1)
    return ((1 - fr) * ((1 - fc) * img[r0, c0] + fc * img[r0, c1])
            + fr * ((1 - fc) * img[r1, c0] + fc * img[r1, c1]))


@njit(cache=True, nogil=True)
def symmetry_scores(img, x, y, oy, ox):
    """Per feature: correlation of the patch at offsets (oy, ox) with its 180-degree turn."""
    n, m = len(x), len(oy)
    out = np.zeros(n)
    a = np.empty(m)
    b = np.empty(m)
    for j in range(n):
        for q in range(m):
            a[q] = _bilinear(img, y[j] + oy[q], x[j] + ox[q])
            b[q] = _bilinear(img, y[j] - oy[q], x[j] - ox[q])
        am, bm = a.mean(), b.mean()
        sab = saa = sbb = 0.0
        for q in range(m):
            da, db = a[q] - am, b[q] - bm
            sab += da * db
            saa += da * da
            sbb += db * db
        den = math.sqrt(saa * sbb)
        out[j] = sab / den if den > 0 else 0.0
    return out


@njit(cache=True, nogil=True)
def pooled_profile_sums(img, x, y, h, rlim, step, n_bins):
    """Sum and count of the pixels of every particle's (2h+1)^2 square per radial bin
    (rho <= rlim, bin = floor(rho / step) < n_bins), all particles pooled."""
    H, W = img.shape
    s = np.zeros(n_bins)
    n = np.zeros(n_bins)
    for j in range(len(x)):
        r0 = int(np.rint(y[j]))
        c0 = int(np.rint(x[j]))
        for row in range(r0 - h, r0 + h + 1):
            if row < 0 or row >= H:
                continue
            for col in range(c0 - h, c0 + h + 1):
                if col < 0 or col >= W:
                    continue
                rho = math.sqrt((col - x[j]) ** 2 + (row - y[j]) ** 2)
                if rho > rlim:
                    continue
                b = int(math.floor(rho / step))
                if b < n_bins:
                    s[b] += img[row, col]
                    n[b] += 1.0
    return s, n
