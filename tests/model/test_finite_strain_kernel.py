"""The compiled finite-strain Newton against its numpy reference (model/finite_strain_kernel.py).

- The compiled residual is the reference's residual: the same formulas evaluated in another
  order, so they agree to a few ulps of the largest term that enters a row (asserted: 1e-12 of
  the largest |row|, which is ~1e4 larger than the 1e-16 that summation order can cost).
- The analytic Jacobian against central differences of the compiled residual, with the upwind
  directions frozen as in one Newton iteration. Step h = 1e-5 relative (scaled unknowns of
  size ~1): truncation error ~ h^2 |R'''| ~ 1e-10, round-off ~ eps |R| / h ~ 1e-11 |R|; the
  assertion, 1e-6 of the row's largest entry, sits far above both and far below the size of
  any missing term (every entry is a product of O(1) factors).
- Whole runs: the two engines accept and reject the same steps and find the same
  breakthrough (equal step counts); the fields differ only by what the Newton tolerance lets
  each converged step differ: per step |dx| <= ||J^-1||_inf (|R_a| + |R_b|) <= 2 tol
  ||J^-1||_inf in the scaled unknowns, accumulated over at most ``steps`` steps (backward Euler
  does not amplify them). ||J^-1||_inf is measured at the final state.
"""

import numpy as np
import pytest

from photoporo import Numerics, Parameters
from photoporo.model import finite_strain_compiled as fc
from photoporo.model import finite_strain_kernel as fk
from photoporo.model.time_loop import Simulator
from photoporo.results.dataset import to_dataset

N = 12


def _newton(skeleton, permeability, injection_mobility="water", cells=N):
    num = Numerics(cells=cells, mechanics="finite-strain", skeleton=skeleton,
                   permeability=permeability, injection_mobility=injection_mobility)
    sim = Simulator(Parameters.paper(), num)
    return sim.stepper.newton


def _state(nw, rng, P_sign=1.0, out_sign=1.0):
    n = nw.N
    u = np.zeros(n + 1)
    u[:n] = 3e-4 * np.linspace(1.0, 0.1, n) * (1.0 + 0.2 * rng.random(n))
    p = out_sign * np.linspace(2e4, 1e3, n) * (1.0 + 0.3 * rng.random(n))
    p[n // 2] *= 1.5  # a reversed face: upwind from the right
    S = np.clip(np.linspace(0.9, 0.0, n) + 0.1 * rng.random(n), 0.0, 1.0)
    P = P_sign * 3e4
    return nw.pack(P, u, p, S)


def _assemble(nw, x, inj_scale=-1.0):
    n, N_ = x.size, nw.N
    c = nw._c
    X, dX, sX, V0, ll, lr_ = nw._geometry
    p = x[nw.ip]
    dpf = np.concatenate([[x[0] - p[0]], p[:-1] - p[1:], [p[-1]]])
    cells = np.arange(N_)
    up = np.concatenate([[0], np.where(dpf[1:N_] >= 0.0, cells[:-1], cells[1:]), [N_ - 1]])
    phiL_old = np.full(N_, 0.4)
    S_old = np.linspace(0.5, 0.0, N_)
    wscale = V0 * phiL_old
    R, ab = np.empty(n), np.empty((n, fk.WIDTH))
    F, Fw, J = np.empty(N_ + 1), np.empty(N_ + 1), np.empty(N_)
    kw = dict(dt=1e-3, P_old=1e4, r0_old=nw.X[0], phiL_old=phiL_old, S_old=S_old,
              up=up, inj_in=bool(dpf[0] >= 0), out_in=bool(dpf[-1] >= 0), steady=False)
    _, isc = fc.assemble(x, 1e4, nw.X[0], phiL_old, S_old, up.astype(np.int64),
                         kw["inj_in"], kw["out_in"], 1e-3, 1.0, inj_scale, wscale, c, X, dX,
                         sX, V0, ll, lr_, R, ab, F, Fw, J)
    return R, ab, isc, kw, wscale


CASES = [("ehlers-eipper", "kozeny-carman", "water", 1.0, 1.0),
         ("neo-hookean", "constant", "water", -1.0, 1.0),
         ("ehlers-eipper", "constant", "cell", 1.0, -1.0),
         ("neo-hookean", "kozeny-carman", "cell", -1.0, -1.0)]


@pytest.mark.parametrize(("skeleton", "perm", "inj", "P_sign", "out_sign"), CASES)
def test_compiled_residual_is_the_reference_residual(skeleton, perm, inj, P_sign, out_sign,
                                                     rng):
    nw = _newton(skeleton, perm, inj)
    x = _state(nw, rng, P_sign, out_sign)
    R, _, isc, kw, wscale = _assemble(nw, x)
    R_inj, R_m, R_p, R_w, *_ = nw.residual(x[None, :], **kw)
    R_ref = nw._flat(R_inj, R_m, R_p, R_w, isc, wscale)[0]
    assert np.max(np.abs(R - R_ref)) <= 1e-12 * np.max(np.abs(R_ref))


@pytest.mark.parametrize(("skeleton", "perm", "inj", "P_sign", "out_sign"), CASES)
def test_analytic_jacobian_matches_central_differences(skeleton, perm, inj, P_sign, out_sign,
                                                       rng):
    nw = _newton(skeleton, perm, inj)
    x = _state(nw, rng, P_sign, out_sign)
    n = x.size
    _, ab, isc, _, _ = _assemble(nw, x)
    A = np.zeros((n, n))
    for i in range(n):
        for j in range(max(0, i - fk.KL), min(n, i + fk.KU + 1)):
            A[i, j] = ab[i, j - i + fk.KL]
    D = np.zeros((n, n))
    for j in range(n):
        h = 1e-5 * max(1.0, abs(x[j]))
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        D[:, j] = (_assemble(nw, xp, isc)[0] - _assemble(nw, xm, isc)[0]) / (2 * h)
    scale = np.max(np.abs(D), axis=1, keepdims=True)
    assert np.all(np.abs(A - D) <= 1e-6 * scale)
    assert np.all(D[np.abs(np.subtract.outer(np.arange(n), np.arange(n))) > fk.KL] == 0.0)


def test_band_solve_matches_a_dense_solve(rng):
    """Partial pivoting on a random band (no diagonal dominance): residual at round-off."""
    n = 61
    A = np.zeros((n, n))
    ab = np.zeros((n, fk.WIDTH))
    for i in range(n):
        for j in range(max(0, i - fk.KL), min(n, i + fk.KU + 1)):
            A[i, j] = ab[i, j - i + fk.KL] = rng.standard_normal()
    b = rng.standard_normal(n)
    x = b.copy()
    assert fk.band_solve(ab, x) == 0
    assert np.max(np.abs(x - np.linalg.solve(A, b))) <= 1e-10 * np.linalg.cond(A, np.inf)


@pytest.mark.parametrize("skeleton", ["ehlers-eipper", "neo-hookean"])
def test_compiled_and_numpy_runs_agree(skeleton):
    prm = Parameters.paper()
    num = Numerics(cells=30, t_end=2.5, output_interval=0.25, mechanics="finite-strain",
                   permeability="kozeny-carman", skeleton=skeleton)
    runs = {}
    for engine in ("numba", "numpy"):
        sim = Simulator(prm, num.replace(engine=engine))
        runs[engine] = (sim, to_dataset(sim.run()))
    (sim_c, a), (sim_n, b) = runs["numba"], runs["numpy"]
    assert type(sim_c.stepper.newton).__name__ == "CompiledFiniteStrainNewton"
    assert type(sim_n.stepper.newton).__name__ == "FiniteStrainNewton"
    assert a.attrs["steps"] == b.attrs["steps"]
    assert a.attrs["rejected_steps"] == b.attrs["rejected_steps"]
    assert np.isfinite(a.attrs["breakthrough_time_s"])
    # ||J^-1||_inf of the scaled system at the final state
    nw = sim_c.stepper.newton
    x = nw.pack(float(a.P_inj[-1]), a.u_r.values[-1], a.p.values[-1], a.S_w.values[-1])
    _, ab, *_ = _assemble(nw, x)
    n = x.size
    A = np.zeros((n, n))
    for i in range(n):
        for j in range(max(0, i - fk.KL), min(n, i + fk.KU + 1)):
            A[i, j] = ab[i, j - i + fk.KL]
    bound = a.attrs["steps"] * 2 * num.newton_tol * np.linalg.norm(np.linalg.inv(A), np.inf)
    assert abs(a.attrs["breakthrough_time_s"] - b.attrs["breakthrough_time_s"]) <= 1e-4
    xa = np.array([nw.pack(P, u, p, S) for P, u, p, S in
                   zip(a.P_inj.values, a.u_r.values, a.p.values, a.S_w.values, strict=True)])
    xb = np.array([nw.pack(P, u, p, S) for P, u, p, S in
                   zip(b.P_inj.values, b.u_r.values, b.p.values, b.S_w.values, strict=True)])
    scale = np.maximum(np.abs(xb).max(axis=0), 1.0)  # P, p [Pa] and scaled u are not O(1)
    assert np.max(np.abs(xa - xb) / scale) <= bound, bound
