"""Drained pressurised cylinder with a fixed outer wall (the paper's calibration case).

Closed form: :func:`photoporo.exact.pressurised_cylinder`. The discrete force balance uses the
exact cell volume change as eps_kk, so nodal displacements of the Lame solution u = A r + B/r
are reproduced to round-off; cell-centre strains and stresses are midpoint values, second
order in the cell size.
"""

import numpy as np
import pytest

from photoporo import Numerics, Parameters, pressurised_cylinder, simulate
from photoporo.grid import RadialGrid
from photoporo.model.flow_mechanics import FlowMechanics

P = 1.0e4  # [Pa]


def _static(N, prm):
    g = RadialGrid(prm.r0, prm.R, N)
    fm = FlowMechanics(g, prm)
    u = fm.solve_static(np.zeros(N), P)
    eps_kk = fm.volumetric_strain(u)
    eps_rr = np.diff(u) / g.dr
    eps_tt = 0.5 * (u[1:] + u[:-1]) / g.r
    s_rr = prm.lam * eps_kk + 2 * prm.G * eps_rr
    s_tt = prm.lam * eps_kk + 2 * prm.G * eps_tt
    return g, u, s_rr, s_tt


def _errors(N, prm):
    g, u, s_rr, s_tt = _static(N, prm)
    ex_n = pressurised_cylinder(g.r_node, P=P, r0=prm.r0, R=prm.R, K=prm.K, nu=prm.nu)
    ex_c = pressurised_cylinder(g.r, P=P, r0=prm.r0, R=prm.R, K=prm.K, nu=prm.nu)
    d_ex = ex_c.delta_sigma_eff
    d_num = np.where(np.abs(s_tt) > np.abs(s_rr), np.abs(s_tt - s_rr), -np.abs(s_tt - s_rr))
    return (np.max(np.abs(u - ex_n.u_r)) / np.max(np.abs(ex_n.u_r)),
            np.max(np.abs(s_rr - ex_c.sigma_rr_eff)) / P,
            np.max(np.abs(s_tt - ex_c.sigma_tt_eff)) / P,
            np.max(np.abs(d_num - d_ex)) / P)


def test_closed_form_satisfies_its_own_boundary_conditions():
    prm = Parameters.paper()
    ex = pressurised_cylinder(np.array([prm.r0, prm.R]), P=P, r0=prm.r0, R=prm.R, K=prm.K,
                              nu=prm.nu)
    assert ex.sigma_rr_eff[0] == pytest.approx(-P, rel=1e-14)
    assert ex.u_r[1] == pytest.approx(0.0, abs=1e-20)
    # hoop tension at the port for the paper's geometry, but |sigma'_rr| = P is larger there,
    # so the paper's sign rule makes delta sigma' = sigma'_r - sigma'_t < 0 at the port
    assert ex.sigma_tt_eff[0] > 0
    assert ex.delta_sigma_eff[0] == pytest.approx(ex.sigma_rr_eff[0] - ex.sigma_tt_eff[0])


def test_nodal_displacement_is_exact():
    prm = Parameters.paper()
    for N in (5, 17, 64):
        err_u, *_ = _errors(N, prm)
        assert err_u < 1e-12


def test_stresses_converge_at_second_order():
    """Cell-centre stresses: observed order over 4 grids >= 1.7 (asymptotically 2)."""
    prm = Parameters.paper()
    Ns = (40, 80, 160, 320)
    errs = np.array([_errors(N, prm)[1:] for N in Ns])  # (grid, [rr, tt, delta])
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all(orders[-1] > 1.8), orders
    assert np.all(orders > 1.5), orders
    assert np.all(errs[-1] < 1e-3), errs[-1]


@pytest.mark.filterwarnings("ignore::photoporo.ModelValidityWarning")
def test_full_simulator_reproduces_the_cylinder_when_decoupled():
    """With b = 0 the skeleton sees only the total traction sigma_rr(r0) = -P_inj(t).

    At every output time, u_r from the time loop equals the closed form for that P_inj to
    round-off, whatever the flow does.
    """
    prm = Parameters.paper(b=0.0)
    ds = simulate(prm, Numerics(cells=40, t_end=0.3, output_interval=0.1))
    for k in range(1, ds.sizes["t"]):
        Pk = float(ds.P_inj[k])
        ex = pressurised_cylinder(ds.r_node.values, P=Pk, r0=prm.r0, R=prm.R, K=prm.K,
                                  nu=prm.nu)
        np.testing.assert_allclose(ds.u_r[k].values, ex.u_r, rtol=1e-10,
                                   atol=1e-12 * np.max(np.abs(ex.u_r)))
