"""Sparse solves of sub-problem 1 with a reused LU factorisation (measured choice, issue 18 §4).

Sub-problem 1's matrix changes at every solve (the step dt and the upwind mobilities), but
little: the same pattern, the same elastic block while the damage is unchanged, and
transmissibilities that differ by at most the step's growth factor. :class:`ReusedLU` keeps the
SuperLU factorisation of an earlier matrix and solves the current one by GMRES preconditioned
with it, to a relative residual ``rtol`` = 1e-14 of the right-hand side in the equilibrated rows
(within ~1e-11 relative of the direct solve's P_inj; 1e-12 and 1e-13 left 2e-11), or twice
the round-off a direct solve leaves where that is larger (on the default 200 x 128 grid a
direct solve leaves ~1e-13 of ||b|| and GMRES cannot reach 1e-14). That round-off is carried
from the last direct solve as its backward error ||b - A x|| / || |A| |x| + |b| ||, and scaled
by the current || |A| |x0| + |b| ||: it is the residual's round-off, set by the size of the
terms of A x, not by ||b||. (A floor relative to ||b|| let GMRES stop at up to 1.3e-6 of
||b|| in the first steps of the seeded-mode run on 128 x 64 cells: the first solve's ||b|| is
5e4 times smaller than the next one's while x is not. The solutions' non-axisymmetric error,
up to 2e-9 of the largest pressure, seeded grid-scale modes of the unstable front at ~1e-10 m
instead of ~1e-12 m; they became nonlinear and drove the measured mode 3 to 1.5-2.2 times the
theory's growth, against 0.92 with direct solves; issue 18, test 3.) When GMRES needs more
than ``refactor_after`` iterations the next solve factorises afresh (and is direct). Systems of
fewer than ``REUSE_MIN_SIZE`` unknowns (grids below ~16 x 40) are always factorised: that
costs less than 5 ms, and their solutions are the direct solve's (the axisymmetric-limit test
compares with the radial model to round-off). Measured on the 32 x 64 grid, the paper's
fracturing case to 0.5 s (306 steps, 1009 solves; ``benchmarks/bench_plane.py``):
refactor_after = 6, 12, 20 took 34, 30, 35 CPU s (482, 253, 149 factorisations) against
45.5 s for a factorisation at every solve (75 s with COLAMD). GMRES's small dense operations
want one BLAS thread (docs/performance.md).

The ordering is SuperLU's minimum degree on A^T + A with symmetric-mode pivoting (the matrix's
pattern is symmetric): on the 64 x 128 grid it fills L + U with 4.3e6 entries against 7.1e6 for
COLAMD, and factorises in 0.39 s against 0.44 s (one core). A factorisation that fails (a zero
pivot without row exchanges) is retried with COLAMD and partial pivoting.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import LinearOperator, gmres, spilu, splu, spsolve

RTOL = 1e-14  # relative residual of an iterative solve [-]
REFACTOR_AFTER = 12  # GMRES iterations above which the next solve factorises afresh
MAX_ITERATIONS = 40  # GMRES iterations before a solve falls back to a fresh factorisation
REUSE_MIN_SIZE = 2000  # unknowns below which every solve is direct (a factorisation < 5 ms)
PIVOT_THRESHOLD = 0.1  # SuperLU's diag_pivot_thresh for sub-problem 1
ILU_DROP_TOL, ILU_FILL = 1e-4, 5.0  # the incomplete LU of the transport Jacobian


def factorise(A: sp.csc_matrix, pivot_threshold: float = PIVOT_THRESHOLD):
    """SuperLU of ``A``: symmetric-mode minimum degree (a row exchange where a diagonal pivot is
    below ``pivot_threshold`` times its column's largest entry), else COLAMD with partial
    pivoting."""
    try:
        return splu(A, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=pivot_threshold,
                    options={"SymmetricMode": True})
    except RuntimeError:  # singular without row exchanges
        return splu(A, permc_spec="COLAMD")


def _roundoff_scale(A: sp.csc_matrix, x: np.ndarray, b: np.ndarray) -> float:
    """|| |A| |x| + |b| ||: the size of the terms whose round-off makes up b - A x [b's unit]."""
    absA = sp.csc_matrix((np.abs(A.data), A.indices, A.indptr), shape=A.shape)
    return float(np.linalg.norm(absA @ np.abs(x) + np.abs(b)))


def direct_solve(A: sp.csc_matrix, b: np.ndarray, pivot_threshold: float = PIVOT_THRESHOLD):
    """(lu, x, floor): a fresh factorisation of A, x = A^-1 b, and the solve's backward error
    ||b - A x|| / || |A| |x| + |b| || [-] (None when that scale is 0), the round-off an
    iterative solve need not beat."""
    lu = factorise(A, pivot_threshold)
    x = lu.solve(b)
    scale = _roundoff_scale(A, x, b)
    floor = float(np.linalg.norm(b - A @ x)) / scale if scale > 0.0 else None
    return lu, x, floor


def stopping_tolerance(rtol: float, floor: float, A, b, x0) -> float:
    """The residual norm an iterative solve stops at: ``rtol`` ||b||, or twice the last direct
    solve's backward error ``floor`` times this system's round-off scale if larger."""
    return max(rtol * float(np.linalg.norm(b)), 2.0 * floor * _roundoff_scale(A, x0, b))


def counter():
    """(count, callback): a one-element list counting GMRES's calls of the callback."""
    count = [0]

    def counted(_):
        count[0] += 1

    return count, counted


class ReusedLU:
    """Solves a sequence of nearby sparse systems A x = b (same pattern), reusing one LU.

    Args:
        rtol: relative residual ||b - A x|| / ||b|| at which an iterative solve stops [-].
        refactor_after: GMRES iterations above which the next solve factorises afresh.
        reuse: False factorises at every solve (the direct reference).
        min_size: systems with fewer unknowns are always solved directly.
        pivot_threshold: SuperLU's ``diag_pivot_thresh`` [-] (:func:`factorise`).
    """

    def __init__(self, rtol: float = RTOL, refactor_after: int = REFACTOR_AFTER,
                 reuse: bool = True, min_size: int = REUSE_MIN_SIZE,
                 pivot_threshold: float = PIVOT_THRESHOLD) -> None:
        self.rtol, self.refactor_after, self.reuse = rtol, refactor_after, reuse
        self.pivot_threshold = pivot_threshold
        self.min_size = min_size
        self._lu = None
        self._stale = True
        self._floor = 0.0  # backward error of the last direct solve [-]
        self.factorisations = 0  # counters, read by the benchmark
        self.iterations = 0
        self.solves = 0

    def invalidate(self) -> None:
        """Factorise at the next solve (e.g. after a change of the elastic block)."""
        self._stale = True

    def solve(self, A: sp.csc_matrix, b: np.ndarray, rtol: float | None = None) -> np.ndarray:
        """x with A x = b (to ``rtol`` relative residual, by default the solver's, or direct
        after a factorisation): an inexact Newton passes a looser ``rtol`` far from its root."""
        self.solves += 1
        reuse = self.reuse and A.shape[0] >= self.min_size
        if reuse and not self._stale and self._lu is not None:
            x, its, ok = self._iterate(A, b, self.rtol if rtol is None else rtol)
            self.iterations += its
            self._stale = its > self.refactor_after
            if ok:
                return x
        lu, x, floor = direct_solve(A, b, self.pivot_threshold)
        self._lu = lu
        self.factorisations += 1
        self._stale = False
        if floor is not None:  # the backward error a direct solve reaches: GMRES need not beat it
            self._floor = floor
        return x

    def _iterate(self, A, b, rtol):
        lu = self._lu
        x0 = lu.solve(b)
        tol = stopping_tolerance(rtol, self._floor, A, b, x0)
        if tol == 0.0 or np.linalg.norm(b - A @ x0) <= tol:
            return x0, 0, True
        count, counted = counter()
        x, info = gmres(A, b, x0=x0, M=LinearOperator(A.shape, lu.solve, dtype=float),
                        rtol=0.0, atol=tol, restart=20, maxiter=MAX_ITERATIONS // 20,
                        callback=counted, callback_type="pr_norm")
        return x, count[0], info == 0


def solve_transport(J: sp.csc_matrix, b: np.ndarray) -> np.ndarray:
    """x with J x = b for the transport Newton's Jacobian (an M-matrix, 5-point pattern).

    From ``REUSE_MIN_SIZE`` unknowns: GMRES preconditioned by an incomplete LU (drop tolerance
    1e-4), to the relative residual ``RTOL``; a direct solve (SuperLU, COLAMD) when that fails
    and below that size. Measured on a 64 x 128 Jacobian of the fracturing case (8192
    unknowns, one core): 11 ms against 33 ms for the direct solve, the same solution to
    8e-15 relative.
    """
    if J.shape[0] >= REUSE_MIN_SIZE:
        try:
            ilu = spilu(J, drop_tol=ILU_DROP_TOL, fill_factor=ILU_FILL)
        except RuntimeError:  # a zero pivot of the incomplete factor
            ilu = None
        if ilu is not None:
            x, info = gmres(J, b, M=LinearOperator(J.shape, ilu.solve, dtype=float), rtol=RTOL,
                            atol=0.0, restart=20, maxiter=2)
            if info == 0 and np.all(np.isfinite(x)):
                return x
    return spsolve(J, b)
