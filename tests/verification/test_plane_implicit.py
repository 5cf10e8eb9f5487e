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

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from photoporo.model.controller import StepRejected
from photoporo.parameters import Numerics, Parameters
from photoporo.plane.dataset import to_plane_dataset
from photoporo.plane.run import run_plane
from photoporo.plane.stepper import DAMAGE_ITERATIONS, PlaneStepper

sys.path.insert(0, str(Path(__file__).parent))
from plane_radial_compare import assert_plane_equals_radial, axisymmetric_runs  # noqa: E402


@pytest.fixture(scope="module")
def axisymmetric():
    return axisymmetric_runs("implicit")


@pytest.mark.filterwarnings("ignore::photoporo.model.errors.ModelValidityWarning")
def test_plane_implicit_equals_radial_implicit_to_round_off(axisymmetric):
    """Same steps; P_inj to 1e-11 relative, S_w to 1e-10, u_r to 1e-9 relative, breakthrough
    to 1e-9 s. Measured: P_inj 4e-14, S_w 5e-13, breakthrough 4e-13 s (267 steps, 11
    rejected, breakthrough 1.984 s)."""
    radial, plane = axisymmetric
    assert_plane_equals_radial(radial, plane)
    assert plane.coupling_iterations == plane.steps  # one coupled solve a step, no split


def _fracturing_stepper(damage_iterations: int, factor: float = 1.0, t_end: float = 0.15,
                        output_interval: float | None = None):
    """The small heterogeneous fracturing case (12 x 16 cells, sigma_c = 30 kPa), implicit,
    with the step control's targets times ``factor``."""
    prm = Parameters.paper(k0_heterogeneity=0.3, heterogeneity_seed=7, fracture="phase-field",
                           sigma_c=30.0e3)
    base = Numerics()
    num = Numerics(cells=12, cells_theta=16, t_end=t_end,
                   output_interval=output_interval or t_end, geometry="plane",
                   plane_coupling="implicit", dS_max=base.dS_max * factor,
                   dP_rel_max=base.dP_rel_max * factor,
                   coupling_tol=base.coupling_tol * factor).resolved(prm)
    stp = PlaneStepper(prm, num)
    stp.damage_iterations = damage_iterations
    return prm, num, stp


@pytest.fixture(scope="module")
def fracturing():
    """The small fracturing case to 0.12 s (states every 0.02 s), the default iterations."""
    prm, num, stp = _fracturing_stepper(DAMAGE_ITERATIONS, t_end=0.12, output_interval=0.02)
    rec = run_plane(prm, num, stepper=stp)
    return rec, to_plane_dataset(rec)


def test_implicit_balances_bounds_and_irreversibility(fracturing):
    _, run = fracturing
    assert float(np.max(np.abs(run.water_balance_error))) < 1e-10
    assert float(np.max(np.abs(run.volume_balance_error))) < 1e-10
    S = run.S_w.values
    assert S.min() >= 0.0 and S.max() <= 1.0
    d = run.damage.values
    assert np.all(np.diff(d, axis=0) >= 0.0)
    assert d.max() > 0.5  # the case does damage: the checks are not vacuous


def test_implicit_step_ends_at_a_fixed_point_of_the_damage(fracturing):
    """A step's damage is (to coupling_tol) the damage of its own solution: solving the step
    again with that damage's stiffness and permeability gives the same damage back. Checked
    for steps of 2 and 8 ms from the states at 0.06-0.12 s (a step whose converged damage
    would change by more than 0.5 is rejected, as in a run); not vacuous: for some of these
    steps a single staggered update leaves a change above coupling_tol (measured 0.015 and
    0.019-0.046, against at most 0.0024 with the iterations)."""
    rec, _ = fracturing
    stp, tol = rec.stepper, rec.numerics.coupling_tol
    single_above = 0
    for st in rec.outputs[3:]:
        for dt in (2e-3, 8e-3):
            for its in (DAMAGE_ITERATIONS, 1):
                stp.damage_iterations = its
                try:
                    new = stp.step(st, dt)
                except StepRejected:
                    assert its > 1  # only the converged damage can jump that far
                    continue
                stp._use_moduli(replace(st, d=new.d))
                again = stp.implicit.solve(st, dt, stp._phi_star(st), stp.k_cell(new.d))
                change = float(np.max(np.abs(stp._damage(st, again.sol)[0] - new.d)))
                if its > 1:
                    assert change <= tol, (st.t, dt, change)
                else:
                    single_above += change > tol
    stp.damage_iterations = DAMAGE_ITERATIONS
    assert single_above >= 1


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



@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_staggered_iterations_make_the_damage_converge_in_time():
    """The total damage at 0.15 s of the small fracturing case with the step control's targets
    x1, x1/4, x1/16. With the staggered iterations its changes shrink by more than 4 (measured
    7.721, 6.837, 6.760: changes 0.88, 0.078); with one damage update a step they do not
    (11.07, 9.26, 7.15: 1.81, 2.11), the crack's growth lagging by a step (~4 CPU min)."""
    sums = {}
    for its in (10, 1):
        for f in (1.0, 0.25, 0.0625):
            prm, num, stp = _fracturing_stepper(its, f)
            sums[its, f] = float(run_plane(prm, num, stepper=stp).outputs[-1].d.sum())
    for its, converging in ((10, True), (1, False)):
        a, b, c = (sums[its, f] for f in (1.0, 0.25, 0.0625))
        assert (abs(c - b) < 0.25 * abs(b - a)) == converging, (its, a, b, c)
