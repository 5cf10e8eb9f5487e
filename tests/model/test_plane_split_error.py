"""The plane split's measure of its saturation error (PlaneStepper.split_error).

"water-residual" is the water balance's residual at the transported saturation
with the re-solved sub-problem 1, over A phi*: zero when the re-solve changes nothing, and the
explicit estimate of the saturation change that re-solving the transport would make, which is
checked here against that change computed by re-solving (an independent computation).
"""

from __future__ import annotations

import numpy as np
import pytest

from photoporo.parameters import Numerics, Parameters
from photoporo.plane.stepper import PlaneStepper


@pytest.fixture(scope="module")
def split_step():
    """One split step of a 8 x 16 heterogeneous case with a moving front, as the stepper's."""
    prm = Parameters.paper(k0_heterogeneity=0.2, heterogeneity_seed=3)
    num = Numerics(cells=8, cells_theta=16, geometry="plane").resolved(prm)
    stp = PlaneStepper(prm, num, split_estimate="water-residual")
    st = stp.initial_state()
    for _ in range(30):
        st = stp.step(st, 2e-3)
    dt = 1e-2
    phi_star = stp._phi_star(st)
    sol, sign_r, sign_t = stp._pressure(st, dt, st.S, st.sign_r, st.sign_t)
    _, _, dzeta = stp._storage_change(st, sol)
    Dr, Dt = stp.transport.dispersion(sol.F_r, sol.F_t, stp.trans, prm.dispersion_length)
    tr = stp.transport.solve(S_old=st.S, F_r=sol.F_r, F_t=sol.F_t, Dr=Dr, Dt=Dt, dt=dt,
                             phi_star=phi_star, dzeta=dzeta)
    sol2, _, _ = stp._pressure(st, dt, tr.S, sign_r, sign_t)
    return stp, st, dt, phi_star, sol, sol2, tr


def test_water_residual_is_zero_without_a_change(split_step):
    """With the fluxes the transport was solved with, the measure is its Newton residual."""
    stp, st, dt, phi_star, sol, _, tr = split_step
    assert tr.converged
    assert stp.split_error(st, dt, sol, sol, tr.S, phi_star) <= 1e-11


def test_water_residual_estimates_the_change_a_re_solve_makes(split_step):
    """Within a factor 2 of max |S(re-solved transport) - S|, and not below it (on the
    fracturing case, 32 x 64 to 1.2 s, the change was 0.39-0.99 times the estimate); the radial
    model's flux measure counts every face's change of the total flux and is larger."""
    stp, st, dt, phi_star, sol, sol2, tr = split_step
    prm = stp.params
    _, _, dzeta2 = stp._storage_change(st, sol2)
    Dr, Dt = stp.transport.dispersion(sol2.F_r, sol2.F_t, stp.trans, prm.dispersion_length)
    again = stp.transport.solve(S_old=st.S, F_r=sol2.F_r, F_t=sol2.F_t, Dr=Dr, Dt=Dt, dt=dt,
                                phi_star=phi_star, dzeta=dzeta2, S_guess=tr.S)
    change = float(np.max(np.abs(again.S - tr.S)))
    est = stp.split_error(st, dt, sol, sol2, tr.S, phi_star)
    assert change > 1e-6  # a step whose split error is measurable
    assert 0.5 * est <= change <= est
    stp.split_estimate = "flux"
    try:
        assert stp.split_error(st, dt, sol, sol2, tr.S, phi_star) > est
    finally:
        stp.split_estimate = "water-residual"


def test_unknown_split_estimate_is_refused():
    prm = Parameters.paper()
    with pytest.raises(ValueError, match="split_estimate"):
        PlaneStepper(prm, Numerics(cells=6, cells_theta=8, geometry="plane").resolved(prm),
                     split_estimate="exact")
