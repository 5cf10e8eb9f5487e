"""Plane model, ``plane_coupling = "implicit"`` (one Newton solve of p, u, P_inj, S_w a step).

1. The axisymmetric limit: with k0_heterogeneity = 0, fracture = "off" and no dispersion, the
   plane model's fully implicit equations on each ray are the radial model's
   ``coupling = "implicit"`` (an independent implementation: the radial model's compiled or
   banded Newton on its own unknowns), so the runs take the same steps and agree to round-off.
2. The invariants (issue 18, test 5) on a heterogeneous, dispersive, fracturing run: water and
   total balances to 1e-10, 0 <= S_w <= 1, damage never decreasing.
3. Its time discretisation converges at first order (backward Euler) to the same solution as
   the split's: the difference between the two couplings shrinks with the step.
"""

from __future__ import annotations

import numpy as np
import pytest

from photoporo import simulate
from photoporo.model.time_loop import Simulator
from photoporo.parameters import Numerics, Parameters
from photoporo.plane.run import run_plane


@pytest.fixture(scope="module")
def axisymmetric():
    prm = Parameters.paper(dispersion_length=0.0)
    kw = dict(cells=16, t_end=2.2, output_interval=0.55, coupling="implicit", engine="numpy")
    radial = Simulator(prm, Numerics(**kw)).run()
    plane = run_plane(prm, Numerics(**kw, geometry="plane", cells_theta=4,
                                    plane_coupling="implicit"))
    return radial, plane


@pytest.mark.filterwarnings("ignore::photoporo.model.errors.ModelValidityWarning")
def test_plane_implicit_equals_radial_implicit_to_round_off(axisymmetric):
    """Same steps; P_inj to 1e-11 relative, S_w to 1e-10, u_r to 1e-9 relative, breakthrough
    to 1e-9 s. Measured: P_inj 4e-14, S_w 5e-13, breakthrough 4e-13 s (267 steps, 11
    rejected, breakthrough 1.984 s)."""
    radial, plane = axisymmetric
    assert plane.steps == radial.steps and plane.rejected_steps == radial.rejected_steps
    assert np.isfinite(radial.breakthrough_time)
    assert abs(plane.breakthrough_time - radial.breakthrough_time) < 1e-9
    n = plane.stepper.grid.size
    for k, st in enumerate(plane.outputs):
        assert st.t == pytest.approx(radial.out_t[k], abs=1e-12)
        assert abs(st.P - radial.out_P[k]) <= 1e-11 * max(abs(radial.out_P[k]), 1.0)
        assert np.max(np.abs(st.S - radial.out_S[k][:, None])) < 1e-10
        u_ref = radial.out_u[k][:-1, None]
        ur = st.u[:n].reshape(st.S.shape)
        assert np.max(np.abs(ur - u_ref)) <= 1e-9 * max(np.max(np.abs(u_ref)), 1e-30)
        assert np.max(np.abs(st.u[n:])) <= 1e-9 * max(np.max(np.abs(u_ref)), 1e-30)
        assert np.max(np.ptp(st.S, axis=1)) < 1e-12  # theta-independent
    assert plane.coupling_iterations == plane.steps  # one coupled solve a step, no split


@pytest.fixture(scope="module")
def fracturing():
    prm = Parameters.paper(k0_heterogeneity=0.3, heterogeneity_seed=7, fracture="phase-field",
                           sigma_c=30.0e3)
    num = Numerics(cells=12, cells_theta=16, t_end=0.15, output_interval=0.05,
                   geometry="plane", plane_coupling="implicit")
    return simulate(prm, num)


def test_implicit_balances_bounds_and_irreversibility(fracturing):
    run = fracturing
    assert float(np.max(np.abs(run.water_balance_error))) < 1e-10
    assert float(np.max(np.abs(run.volume_balance_error))) < 1e-10
    S = run.S_w.values
    assert S.min() >= 0.0 and S.max() <= 1.0
    d = run.damage.values
    assert np.all(np.diff(d, axis=0) >= 0.0)
    assert d.max() > 0.5  # the case does damage: the checks are not vacuous


@pytest.fixture(scope="module")
def fixed_steps():
    """P_inj and S_w at 0.24 s of a heterogeneous 8 x 16 run with fixed steps of 8, 4, 2 ms,
    by both couplings (the step control switched off: dS_max = 1, dP_rel_max = 1e3)."""
    prm = Parameters.paper(k0_heterogeneity=0.3, heterogeneity_seed=3)
    out = {}
    for coupling in ("implicit", "sequential"):
        for dt in (8e-3, 4e-3, 2e-3):
            num = Numerics(cells=8, cells_theta=16, geometry="plane", t_end=0.24,
                           output_interval=0.24, dt_initial=dt, dt_max=dt, dS_max=1.0,
                           dP_rel_max=1e3, coupling_tol=1e3, plane_coupling=coupling)
            rec = run_plane(prm, num)
            assert rec.steps == round(0.24 / dt) and rec.rejected_steps == 0
            st = rec.outputs[-1]
            out[coupling, dt] = (st.P, st.S)
    return out


def test_implicit_time_error_is_first_order_with_the_splits_limit(fixed_steps):
    """Backward Euler of the coupled system: the observed order of P_inj(0.24 s) and of S_w
    is 1 (within 0.1), and the Richardson limits of the two couplings agree to 1e-4 relative
    (their first-order errors at 2 ms are 4e-4 (implicit) and 2e-3 (split): the two converge
    to the same time-continuous solution). Measured: orders 1.001 (P_inj), 0.95 (S_w); the
    limits 81810.6 and 81808.7 Pa, 2.3e-5 apart."""
    r = fixed_steps
    P = [r["implicit", dt][0] for dt in (8e-3, 4e-3, 2e-3)]
    S = [r["implicit", dt][1] for dt in (8e-3, 4e-3, 2e-3)]
    order_P = np.log2(abs(P[1] - P[0]) / abs(P[2] - P[1]))
    order_S = np.log2(np.max(np.abs(S[1] - S[0])) / np.max(np.abs(S[2] - S[1])))
    assert abs(order_P - 1.0) < 0.1 and abs(order_S - 1.0) < 0.1
    Pq = [r["sequential", dt][0] for dt in (4e-3, 2e-3)]
    lim_implicit, lim_split = 2.0 * P[2] - P[1], 2.0 * Pq[1] - Pq[0]
    assert abs(lim_implicit - lim_split) < 1e-4 * lim_implicit
    # and the implicit's time error is the smaller one at the same step
    assert abs(P[2] - lim_implicit) < abs(Pq[1] - lim_split)
