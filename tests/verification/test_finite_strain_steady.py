"""Steady single-phase injection into a constrained poroelastic annulus, finite strain.

The problem of Auton & MacMinn (2017, Proc. R. Soc. A 473:20160753): fluid injected at the
port of an annulus whose outer wall is fixed and drained, steady state, incompressible
constituents (b = 1, 1/M -> 0), with constant and with (normalised Kozeny-Carman)
deformation-dependent permeability. Reference: the ODE boundary-value problem derived in
docs/finite_strain.md, solved by ``solve_bvp`` to 1e-10
(:func:`photoporo.exact.finite_strain.steady_injection`) and checked here against the linear
closed forms at small load. The discrete steady state is the finite-strain Newton solve with
the storage terms dropped; P_inj and u are second order in the cell size (observed order
asserted > 1.9; error < 5e-4 at 200 cells for a load with port hoop strain u0/r0 ~ 0.4).
"""

import numpy as np
import pytest

from photoporo import Numerics, Parameters
from photoporo.exact import steady_radial_displacement, steady_radial_injection_pressure
from photoporo.exact.finite_strain import steady_injection
from photoporo.grid import RadialGrid
from photoporo.model.finite_strain import FiniteStrainNewton
from photoporo.model.transport import RelativePermeability
from photoporo.parameters import ML_PER_MIN

BASE = dict(S_wi=1.0, b=1.0, M=1e30, k0=1e-12)


def _ref(prm, law):
    return steady_injection(Q=prm.Q, h=prm.h, r0=prm.r0, R=prm.R, lam=prm.lam, G=prm.G,
                            b=prm.b, phi0=prm.phi, M=prm.M, k0=prm.k0, eta=prm.eta_w,
                            permeability=law)


def _discrete(prm, N, law):
    g = RadialGrid(prm.r0, prm.R, N)
    kr = RelativePermeability(prm)
    nw = FiniteStrainNewton(g, prm, Numerics(max_newton_iterations=100, skeleton="neo-hookean"), kr,
                            float(kr.mobility_total(1.0)), permeability=law)
    res = nw.solve(dt=1.0, P_old=0.0, u_old=np.zeros(N + 1), p_old=np.zeros(N),
                   S_old=np.ones(N), steady=True, fixed_S=True)
    assert res.converged
    return g, res


@pytest.mark.parametrize("law", ["constant", "kozeny-carman"])
def test_reference_tends_to_the_linear_closed_form(law):
    """Relative difference from linear steady flow + linear displacement ~ load (slope 1)."""
    diffs, loads = [], [0.01, 0.1, 1.0]
    for q in loads:
        prm = Parameters.paper(**BASE, Q=q * 1e-3 * ML_PER_MIN)
        ref = _ref(prm, law)
        P_lin = steady_radial_injection_pressure(Q=prm.Q, mobility=prm.k0 / prm.eta_w,
                                                 h=prm.h, r0=prm.r0, R=prm.R)
        u_lin = steady_radial_displacement(ref.X[:1], P=P_lin, r0=prm.r0, R=prm.R, K=prm.K,
                                           nu=prm.nu, b=prm.b)
        diffs.append(max(abs(ref.P_inj / P_lin - 1.0), abs(ref.u[0] / u_lin[0] - 1.0)))
    slopes = np.diff(np.log(diffs)) / np.diff(np.log(loads))
    assert np.all(np.abs(slopes - 1.0) < 0.05), slopes


@pytest.mark.parametrize("law", ["constant", "kozeny-carman"])
def test_discrete_steady_state_converges_to_the_reference(law):
    prm = Parameters.paper(**BASE, Q=10.0 * ML_PER_MIN)
    ref = _ref(prm, law)
    assert 0.2 < ref.u[0] / prm.r0 < 1.0  # a large deformation
    errs = []
    for N in (25, 50, 100, 200):
        g, res = _discrete(prm, N, law)
        ue, _, _ = ref.at(g.r_node)
        errs.append(max(abs(res.P_inj - ref.P_inj) / ref.P_inj,
                        np.max(np.abs(res.u - ue)) / np.max(np.abs(ue))))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders[1:] > 1.9), orders
    assert errs[-1] < 5e-4, errs


def test_kozeny_carman_changes_the_answer_where_the_pack_deforms():
    """Dilation at the port raises k there: KC needs a lower injection pressure (> 1 %)."""
    prm = Parameters.paper(**BASE, Q=10.0 * ML_PER_MIN)
    P_c, P_kc = _ref(prm, "constant").P_inj, _ref(prm, "kozeny-carman").P_inj
    assert P_kc < 0.99 * P_c
