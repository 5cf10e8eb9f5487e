"""The compiled port hoop stress (the default engine's sigma'_t at the deformed port).

``finite_strain_kernel.port_hoop`` (through ``CompiledFiniteStrainNewton.hoop_at_port``) finds
the port's radial stretch lambda_r from the traction condition on the deformed cavity wall,
P_rR(lambda_r, lambda_t, P_inj) = -lambda_t P_inj, and returns the Cauchy hoop effective stress
sigma'_tt = [G (lambda_t^2 - 1) + tau(J)] / J, J = lambda_r lambda_t (model/hyperelastic.py,
docs/finite_strain.md). The reference here writes these formulas out by hand, for both
skeleton laws (tau = Lambda ln J; tau = Lambda (1 - J_c) J (J - 1)/(J - J_c)), and solves the
traction condition with ``scipy.optimize.brentq`` to 1e-15 in lambda_r: no package function
enters it. The compiled Newton stops at a step below 1e-14 lambda_r, and sigma'_tt changes by
O(Lambda + G) per unit lambda_r while |sigma'_tt| >~ 0.1 G at these loads, so 1e-9 relative is
far above round-off and far below any wrong factor (e.g. the Kirchhoff stress J sigma'_tt,
J - 1 >= 0.05 here). The whole-run tests do not see this function at this precision: the
hoop peak of a run enters them only through grid-convergence and engine-agreement checks.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from photoporo import Numerics, Parameters
from photoporo.model.finite_strain_compiled import CompiledFiniteStrainNewton
from photoporo.model.time_loop import Simulator


def _tau(J, lam, J_c):
    if J_c is None:
        return lam * math.log(J)
    return lam * (1.0 - J_c) * J * (J - 1.0) / (J - J_c)


def _reference(lt, P, prm, J_c):
    G, lam, b = prm.G, prm.lam, prm.b

    def traction(lr):  # P_rR + lambda_t P_inj, the total first Piola-Kirchhoff stress
        return G * (lr - 1.0 / lr) + _tau(lr * lt, lam, J_c) / lr - b * P * lt + lt * P

    lo = (J_c or 0.0) / lt
    lr = brentq(traction, lo + 1e-9, 10.0, xtol=1e-15, rtol=1e-15)
    J = lr * lt
    return (G * (lt * lt - 1.0) + _tau(J, lam, J_c)) / J


@pytest.mark.parametrize("skeleton", ["neo-hookean", "ehlers-eipper"])
@pytest.mark.parametrize(("lt", "P_over_G"), [(1.05, 0.2), (1.3, 1.0), (1.6, 3.0)])
def test_compiled_port_hoop_is_the_hand_solved_traction_condition(skeleton, lt, P_over_G):
    prm = Parameters.paper()
    num = Numerics(cells=12, mechanics="finite-strain", skeleton=skeleton)
    nw = Simulator(prm, num).stepper.newton
    assert isinstance(nw, CompiledFiniteStrainNewton)  # the default engine's solver
    P = P_over_G * prm.G
    u0 = (lt - 1.0) * nw.X[0]
    got = nw.hoop_at_port(u0, u0, P)  # u1 = u0: the Newton starts from lambda_r = 1
    want = _reference(lt, P, prm, nw.J_c)
    assert abs(want) > 0.1 * prm.G
    assert got == pytest.approx(want, rel=1e-9)
    assert np.isfinite(got)
