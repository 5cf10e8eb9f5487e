"""Plane model, ``plane_coupling = "hybrid"``: the split until the breakthrough, the implicit
coupling after it.

1. It is the two couplings, switched at the breakthrough: until then its steps are the split's
   (the same series, bit for bit), after it a step from a given state is the implicit's.
2. Its time discretisation converges at first order to an independent solution: the radial
   model's ``coupling = "implicit"`` on the same radial grid (the axisymmetric limit, where
   both plane couplings equal the radial ones: test_plane_implicit.py, test_plane_model.py),
   Richardson-extrapolated from targets / 8 and / 16. The error is measured at t = 3 s, a
   second after the breakthrough (1.97 s), with the step control's targets (dS_max,
   dP_rel_max, coupling_tol) times 1, 1/2, 1/4.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from photoporo.model.time_loop import Simulator
from photoporo.parameters import Numerics, Parameters
from photoporo.plane.run import run_plane
from photoporo.plane.stepper import PlaneStepper

pytestmark = pytest.mark.filterwarnings("ignore::photoporo.model.errors.ModelValidityWarning")

T_END = 3.0  # [s]; the breakthrough is at 1.97 s
FACTORS = (1.0, 0.5, 0.25)


def _numerics(factor: float, coupling: str, **extra) -> dict:
    base = Numerics()
    return dict(cells=16, t_end=T_END, output_interval=T_END / 4, coupling=coupling,
                engine="numpy", dS_max=base.dS_max * factor,
                dP_rel_max=base.dP_rel_max * factor, coupling_tol=base.coupling_tol * factor,
                max_steps=10**8, **extra)


def _plane(prm: Parameters, factor: float, coupling: str):
    num = Numerics(**_numerics(factor, "sequential"), geometry="plane", cells_theta=4,
                   plane_coupling=coupling)
    return run_plane(prm, num, stepper=PlaneStepper(prm, num.resolved(prm),
                                                    split_estimate="flux"))


@pytest.fixture(scope="module")
def runs():
    """The paper case without dispersion on 16 (x 4) cells: the hybrid at three targets, the
    split at the default ones, and the radial reference (P_inj and S_w at T_END)."""
    prm = Parameters.paper(dispersion_length=0.0)
    fine = [Simulator(prm, Numerics(**_numerics(f, "implicit"))).run() for f in (1 / 8, 1 / 16)]
    P_ref = 2.0 * fine[1].out_P[-1] - fine[0].out_P[-1]
    S_ref = 2.0 * fine[1].out_S[-1] - fine[0].out_S[-1]
    hybrid = {f: _plane(prm, f, "hybrid") for f in FACTORS}
    return prm, hybrid, _plane(prm, 1.0, "sequential"), P_ref, S_ref


def test_hybrid_is_the_split_until_breakthrough_then_the_implicit(runs):
    prm, hybrid, split, _, _ = runs
    hyb = hybrid[1.0]
    assert hyb.breakthrough_time == split.breakthrough_time  # the same steps until then
    k = int(np.searchsorted(split.series_t, split.breakthrough_time))
    assert 10 < k < len(split.series_t) - 10
    assert np.array_equal(hyb.series_t[:k], split.series_t[:k])
    assert np.array_equal(hyb.series_P[:k], split.series_P[:k])
    assert hyb.steps < split.steps  # longer steps after it
    # a step from a state before / after the breakthrough is the split's / the implicit's
    stp = hyb.stepper
    before, after = hyb.outputs[1], hyb.outputs[-1]
    assert not stp.uses_implicit(before) and stp.uses_implicit(after)
    num = stp.num
    for st, coupling in ((before, "sequential"), (after, "implicit")):
        ref = PlaneStepper(prm, replace(num, plane_coupling=coupling), split_estimate="flux")
        a, b = stp.step(st, 2e-3), ref.step(st, 2e-3)
        assert a.P == b.P and np.array_equal(a.S, b.S) and np.array_equal(a.u, b.u)


def test_hybrid_time_error_is_first_order_against_the_radial_implicit(runs):
    """Measured: P_inj errors 6.7e-3, 3.7e-3, 1.9e-3 (orders 0.85, 0.97), S_w 8.5e-4, 4.8e-4,
    2.4e-4 (0.82, 0.99), in 325, 556, 1037 steps; the split at the default targets 6.6e-3 and
    9.6e-4 in 442 steps."""
    _, hybrid, split, P_ref, S_ref = runs
    eP = [abs(hybrid[f].outputs[-1].P - P_ref) / P_ref for f in FACTORS]
    eS = [float(np.max(np.abs(hybrid[f].outputs[-1].S - S_ref[:, None]))) for f in FACTORS]
    for e in (eP, eS):
        orders = np.log2(np.array(e[:-1]) / np.array(e[1:]))
        assert np.all((orders > 0.75) & (orders < 1.3)), (e, orders)
    assert eP[0] < 1e-2 and eS[0] < 2e-3
    # as accurate as the split at the same targets (within a tenth), in fewer steps
    assert eP[0] < 1.1 * abs(split.outputs[-1].P - P_ref) / P_ref
    assert eS[0] < 1.1 * float(np.max(np.abs(split.outputs[-1].S - S_ref[:, None])))
