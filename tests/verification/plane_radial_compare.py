"""The comparison of a plane run with a radial run of the same equations (the axisymmetric
limit of the plane model, tests of both couplings)."""

from __future__ import annotations

import numpy as np
import pytest

from photoporo.model.time_loop import Simulator
from photoporo.parameters import Numerics, Parameters
from photoporo.plane.run import run_plane
from photoporo.plane.stepper import PlaneStepper


def axisymmetric_runs(coupling: str):
    """(radial record, plane record): the paper case without dispersion, 16 cells (x 4
    sectors), to 2.2 s, both models with ``coupling`` (the plane model's ``plane_coupling``);
    the split measures its error as the radial model does ("flux"), so both take the same
    steps ("water-residual" measures it differently: PlaneStepper.split_error)."""
    prm = Parameters.paper(dispersion_length=0.0)
    kw = dict(cells=16, t_end=2.2, output_interval=0.55, coupling=coupling, engine="numpy")
    radial = Simulator(prm, Numerics(**kw)).run()
    num = Numerics(**kw, geometry="plane", cells_theta=4, plane_coupling=coupling)
    stepper = PlaneStepper(prm, num.resolved(prm), split_estimate="flux")
    return radial, run_plane(prm, num, stepper=stepper)


def assert_plane_equals_radial(radial, plane) -> None:
    """Same steps (and rejections), breakthrough to 1e-9 s, and at every output time P_inj to
    1e-11 relative, S_w to 1e-10 and theta-independent to 1e-12, u_r to 1e-9 relative of the
    largest, u_theta below that."""
    assert plane.steps == radial.steps and plane.rejected_steps == radial.rejected_steps
    assert np.isfinite(radial.breakthrough_time)
    assert abs(plane.breakthrough_time - radial.breakthrough_time) < 1e-9
    n = plane.stepper.grid.size
    for k, st in enumerate(plane.outputs):
        assert st.t == pytest.approx(radial.out_t[k], abs=1e-12)
        assert abs(st.P - radial.out_P[k]) <= 1e-11 * max(abs(radial.out_P[k]), 1.0)
        assert np.max(np.abs(st.S - radial.out_S[k][:, None])) < 1e-10
        assert np.max(np.ptp(st.S, axis=1)) < 1e-12
        ur = st.u[:n].reshape(st.S.shape)
        u_ref = radial.out_u[k][:-1, None]
        assert np.max(np.abs(ur - u_ref)) <= 1e-9 * max(np.max(np.abs(u_ref)), 1e-30)
        assert np.max(np.abs(st.u[n:])) <= 1e-9 * max(np.max(np.abs(u_ref)), 1e-30)
