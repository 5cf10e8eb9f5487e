"""The reused-LU solver of the plane model's sub-problem 1 (photoporo.plane.linear_solver).

A sequence of nearby matrices (a fixed sparse pattern, a random diagonal block scaled by a
growing factor, as a step dt grows): every solution equals a direct sparse solve to 1e-12
relative, the solver reuses one factorisation while GMRES converges in few iterations, and
factorises afresh after a solve that needed more than refactor_after iterations.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from photoporo.plane.linear_solver import ReusedLU


def _matrix(n: int, rng, scale: float) -> sp.csc_matrix:
    lap = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n, n))
    coupling = sp.random(n, n, density=3.0 / n, random_state=1) * 0.1
    pattern = (coupling + coupling.T + lap).tocsc()
    d = sp.diags(1.0 + scale * rng.random(n))
    return (pattern + d).tocsc()


def test_reused_lu_matches_direct_solves(rng):
    n = 300
    solver = ReusedLU(min_size=0)
    b = rng.standard_normal(n)
    for k in range(8):
        A = _matrix(n, np.random.default_rng(k), 1.0 + 0.5 * k)
        x = solver.solve(A, b)
        x_ref = spsolve(A, b)
        assert np.max(np.abs(x - x_ref)) <= 1e-12 * np.max(np.abs(x_ref))
    assert solver.solves == 8
    assert solver.factorisations < solver.solves  # the LU was reused
    assert solver.iterations > 0


def test_refactorises_after_a_slow_solve(rng):
    n = 200
    solver = ReusedLU(refactor_after=0, min_size=0)  # any GMRES iteration marks the LU stale
    b = rng.standard_normal(n)
    for k in range(4):
        solver.solve(_matrix(n, np.random.default_rng(k), 1.0 + k), b)
    # factorise, iterate (stale), factorise, iterate
    assert solver.factorisations == 2


def test_direct_mode_factorises_every_solve(rng):
    solver = ReusedLU(reuse=False)
    b = rng.standard_normal(50)
    for k in range(3):
        solver.solve(_matrix(50, np.random.default_rng(k), 1.0), b)
    assert solver.factorisations == 3 and solver.iterations == 0


def test_small_systems_are_always_direct(rng):
    solver = ReusedLU(min_size=100)
    b = rng.standard_normal(50)
    for k in range(3):
        solver.solve(_matrix(50, np.random.default_rng(k), 1.0), b)
    assert solver.factorisations == 3 and solver.iterations == 0


def test_iterative_target_is_the_round_off_of_this_system(rng):
    """The floor carried from a direct solve is its backward error, not its residual relative
    to ||b||: after a system whose ||b|| is small against |A| |x| (its direct residual is 1e-7
    of ||b||, all round-off), the next system, with ||b|| ~ |A| |x|, is solved to its own
    direct residual, not left at 2e-7 of ||b|| (which gave 1e-3 relative error here, and
    the seeded-mode run of issue 18 test 3 its grid-scale noise)."""
    n = 300
    main = np.full(n, 2.0)
    main[0] = main[-1] = 1.0
    lap = sp.diags([-np.ones(n - 1), main, -np.ones(n - 1)], [-1, 0, 1])  # singular (Neumann)
    A1 = (lap + 1e-9 * sp.identity(n)).tocsc()
    A2 = (lap + 1.5e-9 * sp.identity(n)).tocsc()
    solver = ReusedLU(min_size=0)
    b1 = A1 @ (1e7 + 1e-3 * rng.standard_normal(n))  # large x, small b
    x1 = solver.solve(A1, b1)
    assert np.linalg.norm(b1 - A1 @ x1) > 1e-9 * np.linalg.norm(b1)  # the case in question
    b2 = A2 @ rng.standard_normal(n)
    x2 = solver.solve(A2, b2)
    x_ref = spsolve(A2, b2)
    assert solver.factorisations == 1 and solver.iterations > 0  # GMRES ran on the old LU
    assert np.linalg.norm(b2 - A2 @ x2) <= 4.0 * max(np.linalg.norm(b2 - A2 @ x_ref),
                                                     1e-16 * np.linalg.norm(b2))
    assert np.max(np.abs(x2 - x_ref)) <= 1e-7 * np.max(np.abs(x_ref))
