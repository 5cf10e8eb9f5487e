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
