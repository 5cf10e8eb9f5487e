"""Single-phase steady radial flow and the displacement it drives.

S_wi = 1 makes the pack water-filled (k_rw = 1, k_ro = 0); after ~25 poroelastic times the
run is steady: p = P ln(R/r)/ln(R/r0) with P = Q ln(R/r0)/(2 pi h k0/eta_w), and u_r from
:func:`photoporo.exact.steady_radial_displacement`. Two-point fluxes on the radial grid are
second order; the observed order over 4 grids must approach 2.
"""

import numpy as np

from photoporo import Numerics, Parameters, simulate
from photoporo.exact import (
    steady_radial_displacement,
    steady_radial_injection_pressure,
    steady_radial_pressure,
)


def _errors(N):
    prm = Parameters.paper(S_wi=1.0, c_sys=0.0)
    ds = simulate(prm, Numerics(cells=N, t_end=2.0, output_interval=1.0))
    P = steady_radial_injection_pressure(Q=prm.Q, mobility=prm.k0 / prm.eta_w, h=prm.h,
                                         r0=prm.r0, R=prm.R)
    p_ex = steady_radial_pressure(ds.r.values, P=P, r0=prm.r0, R=prm.R)
    u_ex = steady_radial_displacement(ds.r_node.values, P=P, r0=prm.r0, R=prm.R, K=prm.K,
                                      nu=prm.nu, b=prm.b)
    last = ds.isel(t=-1)
    return np.array([abs(float(last.P_inj) - P) / P,
                     np.max(np.abs(last.p.values - p_ex)) / P,
                     np.max(np.abs(last.u_r.values - u_ex)) / np.max(np.abs(u_ex))])


def test_steady_radial_flow_converges_at_second_order():
    errs = np.array([_errors(N) for N in (25, 50, 100, 200)])
    orders = np.log2(errs[:-1] / errs[1:])
    # the max-norm pressure error is pre-asymptotic on coarse grids (the ln r profile is
    # steepest at the port): the last order must be >= 1.85, all of them >= 1.6
    assert np.all(orders[-1] > 1.85), orders
    assert np.all(orders > 1.6), orders
    assert np.all(errs[-1] < 3e-4), errs[-1]


def test_closed_form_displacement_satisfies_the_force_balance():
    """Independent check of the closed form: finite differences of u give (H eps - b p) = C."""
    prm = Parameters.paper()
    P = 3.0e3
    r = np.linspace(prm.r0, prm.R, 20001)
    u = steady_radial_displacement(r, P=P, r0=prm.r0, R=prm.R, K=prm.K, nu=prm.nu, b=prm.b)
    p = steady_radial_pressure(r, P=P, r0=prm.r0, R=prm.R)
    eps_kk = np.gradient(r * u, r) / r
    H = prm.lam + 2 * prm.G
    C = H * eps_kk - prm.b * p
    assert np.ptp(C[5:-5]) < 1e-6 * P
    sigma_rr0 = H * eps_kk[0] - 2 * prm.G * u[0] / r[0] - prm.b * P
    assert abs(sigma_rr0 + P) < 1e-3 * P
    assert u[-1] == 0.0 or abs(u[-1]) < 1e-18
