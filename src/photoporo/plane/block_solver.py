"""A fixed-stress block preconditioner for sub-problem 1 (issue 18 §4; a measured alternative
to :class:`.linear_solver.ReusedLU`).

The unknowns x = [P_inj, u / s_u, p] split into the flow block f = [P_inj, p] and the elastic
block u. The preconditioner is block lower triangular (flow first, the fixed-stress split):

    y_f = (A_ff + diag(beta))^-1 r_f,        y_u = A_uu^-1 (r_u - A_uf y_f),

with beta = b^2 A_c / K_dr on the pressure rows (the drained 2-D bulk modulus of each cell,
in the equilibrated units: times the row's scale; 0 on the P_inj row), set by the caller
(:class:`.flow.FlowMechanics`). It is the right preconditioner of GMRES on the whole system:
GMRES solves A P^-1 z = r0 for the correction, so its residual is the true residual of x, and
the stopping rule is :class:`.linear_solver.ReusedLU`'s (``rtol`` ||b||, or twice the last direct
solve's backward error times the round-off scale; the first solve and every failed one are
direct, which sets that floor). The flow block (dt and mobilities change at every solve) is
factorised at every solve; the elastic block's factorisation is kept while GMRES needs at most
``refactor_after`` iterations (with ``stale`` False also refreshed when the elastic block
changed): a stale factor is still a fixed linear operator, so GMRES stays valid. With
``flow_reuse`` the flow block's factorisation is kept likewise (refreshed after a solve of more
than ``refactor_after`` iterations).

Measured (issue 18 §4, ``benchmarks/bench_plane.py --solver fixed-stress``, one core, CPU
time, load 2-3): not the default. The README case (``--sigma-c 70e3 --heterogeneity 0.1``)
at 64 x 128 to 0.3 s: 607 CPU s against 741 s (647 s in a second run) with ReusedLU, the same
634 steps, 2193 solves and P_inj; 15.6 GMRES iterations a solve, 89 elastic
factorisations; peak RSS 395 MB against 533 MB. But slower on an imposed damage band
(``--damage 30``: 4 steps, 1.6 against 0.76 s a step at 64 x 128, 9.0 against 3.9 s at
200 x 128; undamaged 200 x 128 0.71 against 0.50 s): there the split needs ~30 iterations
even with fresh inner factorisations (32 on a captured 64 x 128 system), against ~15 on the
fracturing run's state, and an elastic solve costs 0.7 of a full one (4.4e6 against 7.2e6
entries in L + U at 64 x 128). Cost per solve grows as cells^1.55 against cells^1.3.
pyamg, measured on the 64 x 128 blocks: the flow block to 1e-12 costs 50 ms (Ruge-Stuben,
setup 15 ms) against 28 ms for its SuperLU factorisation and solve; smoothed aggregation
on the row-equilibrated elastic block needed 168 iterations to 1e-12.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import LinearOperator, gmres

from .linear_solver import (
    REUSE_MIN_SIZE,
    RTOL,
    counter,
    direct_solve,
    factorise,
    stopping_tolerance,
)

FS_REFACTOR_AFTER = 20  # GMRES iterations above which the elastic block is refactorised
FS_RESTART = 40  # GMRES restart length
FS_MAX_ITERATIONS = 80  # iterations before a solve falls back to a direct factorisation


class FixedStress:
    """Solves sub-problem 1's systems by GMRES with the fixed-stress block preconditioner.

    Args:
        n_u: number of displacement unknowns (rows 1 .. n_u of x) [-].
        rtol: relative residual ||b - A x|| / ||b|| at which a solve stops [-].
        refactor_after: GMRES iterations above which the elastic block is refactorised.
        stale: keep the elastic factorisation over changes of the elastic block (until
            ``refactor_after`` is exceeded); False refactorises it at each change.
        min_size: systems with fewer unknowns are always solved directly.
    """

    def __init__(self, n_u: int, rtol: float = RTOL,
                 refactor_after: int = FS_REFACTOR_AFTER, stale: bool = True,
                 min_size: int = REUSE_MIN_SIZE, flow_reuse: bool = False) -> None:
        self.n_u, self.rtol, self.refactor_after = n_u, rtol, refactor_after
        self.stale, self.min_size, self.flow_reuse = stale, min_size, flow_reuse
        self._lu_f = None
        self.reuse = True  # False: a direct solve every time (as ReusedLU(reuse=False))
        self._lu_u = None
        self._floor = 0.0  # backward error of the last direct solve [-]
        self._changed = True  # the elastic block changed since its factorisation
        self._refresh = True
        self._ready = False  # a direct solve has set the floor
        self.factorisations = 0  # full-system factorisations (counters, read by the benchmark)
        self.elastic_factorisations = 0
        self.flow_factorisations = 0
        self.iterations = 0
        self.solves = 0

    def invalidate(self) -> None:
        """The elastic block changed (called by :meth:`.flow.FlowMechanics.set_moduli`)."""
        self._changed = True
        if not self.stale:
            self._refresh = True

    def solve(self, A: sp.csc_matrix, b: np.ndarray, beta: np.ndarray | None = None):
        """x with A x = b; ``beta`` (n,) the fixed-stress stabilisation on the diagonal
        (equilibrated units, 0 outside the pressure rows) [-]."""
        self.solves += 1
        if not self.reuse or A.shape[0] < self.min_size or not self._ready or beta is None:
            return self._direct(A, b)
        n, nu = A.shape[0], self.n_u
        if self._refresh:
            self._lu_u = factorise(A[1:1 + nu, 1:1 + nu].tocsc())
            self.elastic_factorisations += 1
            self._refresh = self._changed = False
        f = np.concatenate([[0], np.arange(1 + nu, n)])
        if not self.flow_reuse or self._lu_f is None:
            self._lu_f = factorise((A[f][:, f] + sp.diags(beta[f])).tocsc())
            self.flow_factorisations += 1
        lu_f, lu_u = self._lu_f, self._lu_u

        def apply(r):
            y = np.zeros(n)
            y[f] = lu_f.solve(r[f])
            t = r - A @ y
            y[1:1 + nu] = lu_u.solve(t[1:1 + nu])
            return y

        x0 = apply(b)
        r0 = b - A @ x0
        tol = stopping_tolerance(self.rtol, self._floor, A, b, x0)
        if np.linalg.norm(r0) <= tol:
            return x0
        count, counted = counter()
        op = LinearOperator(A.shape, lambda z: A @ apply(z), dtype=float)
        z, _ = gmres(op, r0, rtol=0.0, atol=tol, restart=FS_RESTART,
                     maxiter=FS_MAX_ITERATIONS // FS_RESTART, callback=counted,
                     callback_type="pr_norm")
        x = x0 + apply(z)
        self.iterations += count[0]
        if count[0] > self.refactor_after:
            self._refresh = self._refresh or self._changed
            self._lu_f = None
        if np.linalg.norm(b - A @ x) <= tol:
            return x
        return self._direct(A, b)

    def _direct(self, A, b):
        """A full factorisation and solve; sets the backward-error floor and, on a system
        large enough for the iteration, the elastic factorisation."""
        _, x, floor = direct_solve(A, b)
        self.factorisations += 1
        if floor is not None:
            self._floor = floor
        self._ready = True
        self._refresh = True
        self._lu_f = None
        return x
