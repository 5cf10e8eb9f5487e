"""The plane model runs in the package's one step controller (issue 17's rule, issue 18 item 1).

Small grids (6 x 8 cells), a few steps each: the guards give up with the controller's own
one-line messages, the outputs land on the output times, the progress callback sees the
simulated time, and the damage-irreversibility flag of the record is set by the loop.
"""

from __future__ import annotations

import numpy as np
import pytest

from photoporo.model.errors import ConvergenceError
from photoporo.parameters import Numerics, Parameters
from photoporo.plane.run import PlaneControl, run_plane
from photoporo.plane.stepper import PlaneStepper


def _case(**num):
    prm = Parameters.paper(k0_heterogeneity=0.2, heterogeneity_seed=3)
    kw = dict(cells=6, cells_theta=8, t_end=0.02, output_interval=0.01, geometry="plane")
    kw.update(num)
    return prm, Numerics(**kw)


def test_plane_run_lands_on_outputs_and_reports_progress():
    prm, num = _case()
    seen: list[float] = []
    rec = run_plane(prm, num, progress=seen.append)
    assert [st.t for st in rec.outputs] == pytest.approx([0.0, 0.01, 0.02], abs=1e-15)
    assert rec.outputs[-1].t == 0.02  # landed exactly
    assert len(seen) == rec.steps and np.all(np.diff(seen) > 0) and seen[-1] == 0.02
    assert len(rec.series_t) == rec.steps + 1 == len(rec.series_S_out)
    assert rec.coupling_iterations == rec.steps
    assert rec.min_phi_eff < np.inf and rec.max_abs_strain > 0.0
    assert not rec.d_decreased


def test_plane_run_gives_up_with_the_controllers_message():
    prm, num = _case(max_steps=3)
    msg = r"^gave up at t = .*: passed the step budget max_steps = 3; "
    with pytest.raises(ConvergenceError, match=msg):
        run_plane(prm, num)


def test_damage_decrease_is_flagged_by_the_loop():
    """A stepper whose damage falls after the first step: the record says so."""
    prm, num = _case()
    num = num.resolved(prm)

    class Healing(PlaneStepper):
        def step(self, st, dt):
            new = super().step(st, dt)
            new.d = np.full_like(new.d, 0.5 if st.t == 0.0 else 0.25)
            return new

    rec = run_plane(prm, num, stepper=Healing(prm, num))
    assert rec.d_decreased


def test_outlet_saturation_is_the_wall_rings_largest():
    prm, num = _case()
    stp = PlaneStepper(prm, num.resolved(prm))
    st = stp.initial_state()
    st.S[-1, 3] = 0.7
    st.S[-2, 0] = 0.9  # not at the wall
    assert PlaneControl(stp).outlet_saturation(st) == 0.7


def test_reused_lu_run_equals_direct_run():
    """A whole run with the reused LU forced on (min_size = 0) against factorising at every
    solve: P_inj at every step within 1e-9 relative, the same steps, balances to 1e-10."""
    from photoporo.plane.dataset import balances

    prm, num = _case(t_end=0.1, output_interval=0.05)
    num = num.resolved(prm)
    recs = []
    for reuse in (True, False):
        stp = PlaneStepper(prm, num)
        stp.fm.solver.reuse, stp.fm.solver.min_size = reuse, 0
        recs.append(run_plane(prm, num, stepper=stp))
        if reuse:
            assert stp.fm.solver.factorisations < stp.fm.solver.solves / 2
    fast, ref = recs
    assert fast.steps == ref.steps
    P, P_ref = np.array(fast.series_P), np.array(ref.series_P)
    assert np.max(np.abs(P - P_ref)) <= 1e-9 * np.max(P_ref)
    water, total = balances(fast)
    assert np.max(np.abs(water)) < 1e-10 and np.max(np.abs(total)) < 1e-10


def _strained_state(stp, d_value):
    """A state whose radial strain is 10 in one cell (one face displacement) with damage
    d_value in the cells that displacement strains; everything else at rest."""
    import dataclasses

    st = stp.initial_state()
    # find the displacement vector that gives that cell a strain of 10: solve Err u = e_j
    Err = stp.ops.Err.tocsr()
    j = Err.shape[0] // 2
    col = Err[j].indices[np.argmax(np.abs(Err[j].data))]
    u = np.zeros_like(st.u)
    u[col] = 10.0 / Err[j, col]
    d = st.d.copy()
    # every cell that displacement strains (the two cells beside its face)
    touched = set(Err[:, col].nonzero()[0]) | set(stp.ops.Ett.tocsr()[:, col].nonzero()[0])
    d.flat[sorted(touched)] = d_value
    return dataclasses.replace(st, u=u, d=d), j


@pytest.mark.parametrize("d_value", [0.0, 0.9])
def test_strain_guard_skips_only_the_crack_band(d_value):
    """Outside the crack band a strain of 10 stops the run (strain_limit = 5); in a cell that
    lost more than half its stiffness (g(d) < 0.5) it is a crack's smeared opening."""
    from photoporo.model.errors import ModelValidityError
    from photoporo.plane.run import PlaneRecord

    prm = Parameters.paper(k0_heterogeneity=0.0, fracture="phase-field", sigma_c=70e3)
    num = Numerics(cells=6, cells_theta=8, geometry="plane").resolved(prm)
    stp = PlaneStepper(prm, num)
    ctl = PlaneControl(stp)
    ctl.initial_state(None)
    st, j = _strained_state(stp, d_value)
    ctl._d_last = st.d  # the damage did not change in this step
    rec = PlaneRecord(params=prm, numerics=num, stepper=stp)
    g = float(stp.damage.g(np.array([d_value]))[0])
    if g >= 0.5:
        with pytest.raises(ModelValidityError, match="strain_limit"):
            ctl.check_validity(rec, st)
    else:
        ctl.check_validity(rec, st)
        assert rec.max_abs_strain < 5.0


@pytest.mark.parametrize("d_value", [0.0, 0.9])
def test_port_hoop_stress_skips_the_crack_band(d_value):
    """A hoop strain of 0.5 in one port cell: its hoop effective stress (plane strain, the
    closed form 4 G (lambda + G) / (lambda + 2 G) eps_tt at P_inj = 0) is the port's maximum
    if the cell is intact, and left out once it is in the crack band (the others are at rest)."""
    import dataclasses

    prm = Parameters.paper(k0_heterogeneity=0.0, fracture="phase-field", sigma_c=70e3)
    num = Numerics(cells=6, cells_theta=8, geometry="plane").resolved(prm)
    stp = PlaneStepper(prm, num)
    st = stp.initial_state()
    u = np.zeros_like(st.u)
    u[3] = 0.5 * stp.grid.r0  # u_r at the port face of angular cell 3
    d = st.d.copy()
    d[0, 3] = d_value
    st = dataclasses.replace(st, u=u, d=d, P=0.0)
    lam, G = prm.lam, prm.G
    expected = 4 * G * (lam + G) / (lam + 2 * G) * 0.5 if d_value == 0.0 else 0.0
    assert stp.hoop_at_port(st) == pytest.approx(expected, rel=1e-12, abs=1e-9)
