"""A compiled solver of row-wise banded systems with threshold partial pivoting: the linear
solve of the finite-strain Newton step (:mod:`.finite_strain_kernel`), whose Jacobian has KL
sub- and KU super-diagonals (3 unknowns a cell and the injection pressure)."""

from __future__ import annotations

import numpy as np
from numba import njit

KL = KU = 5
WIDTH = 2 * KL + KU + 1  # row-wise band with room for the fill-in of row interchanges
PIVOT_THRESHOLD = 0.1  # keep the diagonal pivot unless 10x smaller than the column's largest


@njit(cache=True, error_model="numpy")
def band_solve(ab, rhs):
    """Solve A x = rhs in place (rhs); A row-wise banded, a[i, j] = ab[i, j - i + KL]
    (:func:`band_solve_work` with its work vector allocated). Returns 0, or 1 if a pivot is
    zero."""
    return band_solve_work(ab, rhs, np.empty(rhs.size, np.int64))


@njit(cache=True, error_model="numpy")
def band_solve_work(ab, rhs, ext):
    """Solve A x = rhs in place (rhs); A row-wise banded, a[i, j] = ab[i, j - i + KL]; ``ext``
    an int64 work vector of rhs.size. ab is overwritten by the factors.

    Gaussian elimination with threshold partial pivoting: the diagonal is kept as the pivot
    unless a candidate below it is more than 1/PIVOT_THRESHOLD times larger (the sparse-LU
    rule of MA48 / UMFPACK, growth bounded by (1 + 1/u) per step like partial pivoting's 2).
    The rows swapped in carry their columns to at most KL + KU above the diagonal; each row's
    last column (``ext``) is tracked so that without interchanges the updates span only KU
    columns, the common case, written out (5 x 5 products a step). The pivots' reciprocals
    are kept on the diagonal for the back substitution. Returns 0, or 1 if a pivot is zero.
    """
    n = rhs.size
    for i in range(n):
        ext[i] = min(i + KU, n - 1)
    for k in range(n):
        last = min(k + KL, n - 1)
        d = abs(ab[k, KL])
        piv, best = k, d
        for i in range(k + 1, last + 1):
            v = abs(ab[i, k - i + KL])
            if v > best:
                piv, best = i, v
        if best == 0.0:
            return 1
        if piv != k and d < PIVOT_THRESHOLD * best:
            o = piv - k
            for q in range(KL, WIDTH):  # column j = k + q - KL of rows k and piv
                t = ab[k, q]
                ab[k, q] = ab[piv, q - o]
                ab[piv, q - o] = t
            e = ext[k]
            ext[k] = ext[piv]
            ext[piv] = e
            t = rhs[k]
            rhs[k] = rhs[piv]
            rhs[piv] = t
        inv = 1.0 / ab[k, KL]
        ab[k, KL] = inv
        ek = ext[k]
        rk = rhs[k]
        if ek - k == KU and last == k + KL:  # no fill-in beyond the band: 5 x 5 products
            u1, u2, u3, u4, u5 = (ab[k, KL + 1], ab[k, KL + 2], ab[k, KL + 3], ab[k, KL + 4],
                                  ab[k, KL + 5])
            for o in range(1, KL + 1):
                i = k + o
                q = KL - o
                f = ab[i, q] * inv
                if f != 0.0:
                    ab[i, q + 1] -= f * u1
                    ab[i, q + 2] -= f * u2
                    ab[i, q + 3] -= f * u3
                    ab[i, q + 4] -= f * u4
                    ab[i, q + 5] -= f * u5
                    rhs[i] -= f * rk
                    if ek > ext[i]:
                        ext[i] = ek
            continue
        for i in range(k + 1, last + 1):
            o = i - k
            f = ab[i, KL - o] * inv
            if f != 0.0:
                for q in range(1, ek - k + 1):
                    ab[i, KL - o + q] -= f * ab[k, KL + q]
                rhs[i] -= f * rk
                if ek > ext[i]:
                    ext[i] = ek
    for k in range(n - 1, -1, -1):
        s = rhs[k]
        for q in range(1, ext[k] - k + 1):
            s -= ab[k, KL + q] * rhs[k + q]
        rhs[k] = s * ab[k, KL]
    return 0
