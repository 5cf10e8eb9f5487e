"""The fixed-stress block preconditioner of the plane model's sub-problem 1
(photoporo.plane.block_solver), on the model's own systems: a 10 x 24 grid (forced past the
size below which every solve is direct), the spectral split, a damaged state (a band of
damage 0.9 along one sector and random damage elsewhere, strains of a real step, so the
elastic block is anisotropic). Every solution equals a direct sparse solve (spsolve) to 1e-11
relative, with GMRES iterations and the elastic factorisation reused over solves.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.sparse.linalg import spsolve

from photoporo.parameters import Numerics, Parameters
from photoporo.plane.stepper import PlaneStepper


def _damaged_systems(rng):
    prm = Parameters.paper(fracture="phase-field", damage_split="spectral", sigma_c=70e3,
                           k0_heterogeneity=0.1)
    num = Numerics(cells=10, cells_theta=24, geometry="plane").resolved(prm)
    stp = PlaneStepper(prm, num)
    stp.fm.use_solver("fixed-stress")
    solver = stp.fm.solver
    solver.min_size = 0
    systems = []
    solve = solver.solve

    def recorded(A, b, beta=None):
        x = solve(A, b, beta)
        systems.append((A.copy(), b.copy(), x))
        return x

    solver.solve = recorded
    st = stp.initial_state()
    for _ in range(2):
        st = stp.step(st, 1e-3)
    d = 0.3 * rng.random(st.d.shape)
    d[:, 5] = 0.9
    st = dataclasses.replace(st, d=d)
    systems.clear()
    stp.step(st, 1e-3)
    return solver, systems


def test_fixed_stress_matches_direct_solves_on_a_damaged_state(rng):
    solver, systems = _damaged_systems(rng)
    assert systems
    for A, b, x in systems:
        x_ref = spsolve(A, b)
        nu = 2 * (A.shape[0] - 1) // 3
        assert abs(x[0] - x_ref[0]) <= 1e-11 * abs(x_ref[0])  # P_inj
        for blk in (slice(1, 1 + nu), slice(1 + nu, None)):  # u / s_u, p
            assert np.max(np.abs(x[blk] - x_ref[blk])) <= 1e-11 * np.max(np.abs(x_ref[blk]))
    assert solver.iterations > 0
    assert solver.flow_factorisations > 0
    assert solver.elastic_factorisations < solver.flow_factorisations  # reused
