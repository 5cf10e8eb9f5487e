"""Compiled banded LU with partial pivoting (LAPACK dgbtf2 / dgbtrs), for the numba engine.

The band is stored transposed ("Fortran order" of LAPACK's ``ab``): ``abT[j, KL + KU + i - j]``
holds a[i, j], with KL extra leading entries per column for the fill-in of row interchanges,
so each column is contiguous in memory. The algorithm is LAPACK's unblocked dgbtf2 (the
same pivots, the same operations), so the numba engine solves exactly what the numpy engine
hands to ``scipy.linalg.lapack.dgbsv``; the cost is O(n KL (KL + KU)), linear in n.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def gbtrf(abT, kl, ku, ipiv):
    """LU-factorise the band in place; returns 0, or j + 1 if U[j, j] is exactly zero."""
    n = abT.shape[0]
    kv = ku + kl
    info = 0
    # the fill-in entries start at zero (LAPACK zeroes them too)
    for j in range(n):
        for d in range(kl):
            abT[j, d] = 0.0
    ju = 0
    for j in range(n):
        km = min(kl, n - 1 - j)
        # pivot: the largest |a[j + i, j]|, i = 0..km (first one on ties, like idamax)
        jp = 0
        amax = abs(abT[j, kv])
        for i in range(1, km + 1):
            v = abs(abT[j, kv + i])
            if v > amax:
                amax = v
                jp = i
        ipiv[j] = j + jp
        if abT[j, kv + jp] != 0.0:
            ju = max(ju, min(j + ku + jp, n - 1))
            if jp != 0:  # swap rows j and j + jp over columns j..ju
                for c in range(j, ju + 1):
                    a = abT[c, kv + j - c]
                    abT[c, kv + j - c] = abT[c, kv + j + jp - c]
                    abT[c, kv + j + jp - c] = a
            piv = abT[j, kv]
            if km > 0:
                rp = 1.0 / piv
                for i in range(1, km + 1):
                    abT[j, kv + i] *= rp
                for c in range(j + 1, ju + 1):
                    a = abT[c, kv + j - c]
                    if a != 0.0:
                        for i in range(1, km + 1):
                            abT[c, kv + j + i - c] -= abT[j, kv + i] * a
        elif info == 0:
            info = j + 1
    return info


@njit(cache=True)
def gbtrs(abT, kl, ku, ipiv, b):
    """Solve A x = b in place with the factors of :func:`gbtrf`."""
    n = abT.shape[0]
    kv = ku + kl
    # L: row interchanges and the unit lower factor
    for j in range(n - 1):
        km = min(kl, n - 1 - j)
        jp = ipiv[j]
        if jp != j:
            t = b[j]
            b[j] = b[jp]
            b[jp] = t
        bj = b[j]
        for i in range(1, km + 1):
            b[j + i] -= abT[j, kv + i] * bj
    # U: back substitution, bandwidth kv
    for j in range(n - 1, -1, -1):
        b[j] /= abT[j, kv]
        bj = b[j]
        for i in range(1, min(kv, j) + 1):
            b[j - i] -= abT[j, kv - i] * bj


@njit(cache=True)
def gbsv(abT, kl, ku, b):
    """Factorise and solve in place (LAPACK dgbsv); returns LAPACK's info (0: solved)."""
    ipiv = np.empty(abT.shape[0], dtype=np.int64)
    info = gbtrf(abT, kl, ku, ipiv)
    if info == 0:
        gbtrs(abT, kl, ku, ipiv, b)
    return info
