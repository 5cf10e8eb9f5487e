"""Drained finite-strain Lame problem: pressurised annulus, fixed outer wall, both skeletons.

The Ehlers-Eipper law is checked against a reference written from the stored energy alone
(:func:`drained_annulus_from_energy`: the Euler-Lagrange equation with complex-step
derivatives of W, ``solve_bvp`` to 1e-9), itself checked on the neo-Hookean law against the
stress-based reference below (agreement 1e-8 relative, the two tolerances and the 1e-12 error
of its numerical second derivatives).

Reference: :func:`photoporo.exact.finite_strain.drained_annulus` (``solve_bvp`` to 1e-10),
itself checked against shooting (:func:`drained_annulus_shooting`, rtol 1e-13) and against the
linear closed form at small load. The finite volumes are second order in the cell size (the
nonlinear remainder N/X is integrated with cell-constant N), so the nodal displacement error
is asserted to fall with an observed order > 1.9 over four refinements and to be below
4e-4 (P = 100 kPa, port stretch lambda_t ~ 4) at 200 cells.
"""

import numpy as np
import pytest

from photoporo import Numerics, Parameters, pressurised_cylinder
from photoporo.exact.finite_strain import (
    drained_annulus,
    drained_annulus_from_energy,
    drained_annulus_shooting,
)
from photoporo.grid import RadialGrid
from photoporo.model.finite_strain import FiniteStrainNewton
from photoporo.model.transport import RelativePermeability

PRM = Parameters.paper()


@pytest.mark.parametrize("P", [1.0e3, 3.0e4, 1.0e5])
def test_reference_agrees_with_shooting(P):
    """Two independent solutions of the same BVP: agreement to 1e-10 relative in u(r0)."""
    ref = drained_annulus(P=P, r0=PRM.r0, R=PRM.R, lam=PRM.lam, G=PRM.G)
    u0 = drained_annulus_shooting(P=P, r0=PRM.r0, R=PRM.R, lam=PRM.lam, G=PRM.G)
    assert abs(ref.u[0] - u0) <= 1e-10 * abs(u0)


def test_reference_tends_to_the_linear_lame_solution():
    """|u_fs - u_lin| / |u_lin| at the port is proportional to P (slope 1 +- 0.05)."""
    diffs = []
    loads = [1e1, 1e2, 1e3]
    for P in loads:
        ref = drained_annulus(P=P, r0=PRM.r0, R=PRM.R, lam=PRM.lam, G=PRM.G)
        lin = pressurised_cylinder(ref.X[:1], P=P, r0=PRM.r0, R=PRM.R, K=PRM.K, nu=PRM.nu)
        diffs.append(abs(ref.u[0] - lin.u_r[0]) / abs(lin.u_r[0]))
    slopes = np.diff(np.log(diffs)) / np.diff(np.log(loads))
    assert np.all(np.abs(slopes - 1.0) < 0.05), slopes


def _discrete(N, P, skeleton="neo-hookean"):
    g = RadialGrid(PRM.r0, PRM.R, N)
    nw = FiniteStrainNewton(g, PRM, Numerics(skeleton=skeleton), RelativePermeability(PRM),
                            None)
    return g, nw.static_displacement(np.zeros(N), P)


@pytest.mark.parametrize("P", [1.0e4, 1.0e5])
def test_finite_volumes_converge_at_second_order(P):
    ref = drained_annulus(P=P, r0=PRM.r0, R=PRM.R, lam=PRM.lam, G=PRM.G)
    errs = []
    for N in (25, 50, 100, 200):
        g, u = _discrete(N, P)
        ue, _, _ = ref.at(g.r_node)
        errs.append(np.max(np.abs(u - ue)) / np.max(np.abs(ue)))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders[1:] > 1.9), orders
    assert orders[0] > 1.7
    assert errs[-1] < 4e-4


def test_port_traction_is_balanced_in_the_current_configuration():
    """The port stress from the discrete solution: Cauchy sigma_rr(r_port) = -P to 1e-3."""
    from photoporo.model.finite_strain_step import port_radial_stretch
    from photoporo.model.hyperelastic import cauchy_effective

    P = 1.0e5
    ref = drained_annulus(P=P, r0=PRM.r0, R=PRM.R, lam=PRM.lam, G=PRM.G)
    lt = 1.0 + ref.u[0] / PRM.r0
    lr = port_radial_stretch(lt, P, PRM.lam, PRM.G, 0.0)
    assert lr == pytest.approx(1.0 + ref.du[0], rel=1e-8)
    assert cauchy_effective(lr, lt, PRM.lam, PRM.G)[0] == pytest.approx(-P, rel=1e-10)


J_C = 1.0 - PRM.phi / PRM.b  # the Ehlers-Eipper compaction point of Table 1 (0.545)


@pytest.mark.parametrize("P", [1.0e3, 3.0e4])
def test_energy_reference_is_the_stress_reference_for_neo_hookean(P):
    a = drained_annulus(P=P, r0=PRM.r0, R=PRM.R, lam=PRM.lam, G=PRM.G)
    b = drained_annulus_from_energy(P=P, r0=PRM.r0, R=PRM.R, lam=PRM.lam, G=PRM.G)
    ua, _, _ = a.at(a.X)
    ub, _, _ = b.at(a.X)
    assert np.max(np.abs(ua - ub)) <= 1e-8 * np.max(np.abs(ua))


def test_ehlers_eipper_finite_volumes_converge_at_second_order():
    """P = 50 kPa (J down to 0.93): nodal error order > 1.9 (three refinements), < 4e-4."""
    P = 5.0e4
    ref = drained_annulus_from_energy(P=P, r0=PRM.r0, R=PRM.R, lam=PRM.lam, G=PRM.G, J_c=J_C)
    errs = []
    for N in (25, 50, 100, 200):
        g, u = _discrete(N, P, "ehlers-eipper")
        ue, _, _ = ref.at(g.r_node)
        errs.append(np.max(np.abs(u - ue)) / np.max(np.abs(ue)))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders[1:] > 1.9), orders
    assert errs[-1] < 4e-4


def test_the_two_skeletons_differ_where_the_pack_is_compacted():
    """Same load, same grid: EE is stiffer in compaction, so the port moves less (a finding
    of the law, 1e-4 to 1e-1 relative at 50 kPa, not a tuned number)."""
    _, u_nh = _discrete(100, 5.0e4, "neo-hookean")
    _, u_ee = _discrete(100, 5.0e4, "ehlers-eipper")
    d = (u_nh[0] - u_ee[0]) / u_nh[0]
    assert 1e-4 < d < 1e-1, d
