"""The hoop effective stress at the port, behind max_hoop_effective_stress_Pa and Fig. 9b.

At r0 the total radial stress is -P_inj and the pore pressure is P_inj, so
sigma'_rr(r0) = -(1 - b) P_inj; writing -P_inj instead (a mutation the suite used to miss)
raises the paper case's value from ~99 to ~348 kPa. Pinned three ways, with b > 0:

1. the formula (photoporo.constitutive.hoop_stress_at_port) on a uniform pore pressure P,
   where the effective stress is exactly the drained cylinder of inner pressure (1 - b) P
   (photoporo.exact.pressurised_cylinder), which the discrete mechanics reproduces to round-off;
2. full runs (both engines) to the steady state of single-phase flow, against the closed form
   built from photoporo.exact.steady_radial_displacement: second order in dr;
3. on the paper case, the port value of every output against an independent quadratic
   extrapolation of the cell-centre sigma'_tt (the Dataset's field) to r0.
"""

from __future__ import annotations

import numpy as np
import pytest

from photoporo import Numerics, Parameters, simulate
from photoporo.constitutive import hoop_stress_at_port
from photoporo.exact import pressurised_cylinder
from photoporo.exact.steady import steady_radial_displacement, steady_radial_injection_pressure
from photoporo.grid import RadialGrid
from photoporo.model.flow_mechanics import FlowMechanics


@pytest.mark.parametrize("b", [0.88, 0.5, 1.0])
def test_port_formula_is_the_drained_cylinder_of_the_effective_traction(b):
    """Uniform p = P: sigma'_tt(r0) equals the drained cylinder's with inner pressure (1-b) P
    to 1e-9 relative (round-off of the static solve); -P_inj in the formula would be off by
    b P, i.e. by 60-180 % here."""
    prm = Parameters.paper(b=b)
    grid = RadialGrid(prm.r0, prm.R, 100)
    P = 5.0e4
    u = FlowMechanics(grid, prm).solve_static(np.full(grid.cells, P), P)
    eps = grid.volumetric_strain(u)
    got = hoop_stress_at_port(eps[0], P, P, prm.lam, prm.G, b)
    exact = pressurised_cylinder(np.array([prm.r0]), P=(1 - b) * P, r0=prm.r0, R=prm.R,
                                 K=prm.K, nu=prm.nu).sigma_tt_eff[0]
    assert got == pytest.approx(exact, rel=1e-9, abs=1e-9 * P)


def _steady_hoop(prm: Parameters) -> float:
    P = steady_radial_injection_pressure(Q=prm.Q, mobility=prm.k0 / prm.eta_w, h=prm.h,
                                         r0=prm.r0, R=prm.R)
    u0 = float(steady_radial_displacement(np.array([prm.r0]), P=P, r0=prm.r0, R=prm.R, K=prm.K,
                                          nu=prm.nu, b=prm.b)[0])
    C = 2 * prm.G * u0 / prm.r0 - P  # (lambda + 2G) eps_kk - b p, uniform
    return prm.lam * (C + prm.b * P) / prm.oedometric_modulus + 2 * prm.G * u0 / prm.r0


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_max_hoop_stress_converges_to_the_steady_closed_form(engine):
    """Single-phase water (S_wi = 1), b = 0.88, c_sys = 0, run to t = 1 s (50 poroelastic
    times of water): max_hoop_effective_stress_Pa against the closed form at 50, 100, 200 cells.
    Measured errors 2.3e-3, 5.8e-4, 1.5e-4 (order 2.0). Asserted: order > 1.8 at each
    refinement and 200 cells within 3e-4; the -P_inj mutation is 70 % off."""
    prm = Parameters.paper(S_wi=1.0, c_sys=0.0, b=0.88)
    exact = _steady_hoop(prm)
    err = []
    for N in (50, 100, 200):
        ds = simulate(prm, Numerics(cells=N, t_end=1.0, output_interval=0.25, engine=engine))
        err.append(abs(ds.attrs["max_hoop_effective_stress_Pa"] / exact - 1))
        assert ds.sigma_tt_eff_port.values[-1] == pytest.approx(exact, rel=3 * err[-1])
    orders = np.log2(np.array(err[:-1]) / np.array(err[1:]))
    assert np.all(orders > 1.8), (err, orders)
    assert err[-1] < 3e-4


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_port_hoop_stress_matches_the_extrapolated_field(engine):
    """Paper case, 200 cells: the quadratic through the first three cell centres' sigma'_tt,
    evaluated at r0, against sigma_tt_eff_port at every output and the step series at the
    output times. Measured agreement 0.32 % of the peak (the O(dr^2) extrapolation error).
    Asserted 1 %; the -P_inj mutation is +267 %."""
    ds = simulate(Parameters.paper(), Numerics(engine=engine))
    r = ds.r.values[:3]
    r0 = Parameters.paper().r0
    s = ds.sigma_tt_eff.values[:, :3]
    extrap = np.array([np.polyval(np.polyfit(r, row, 2), r0) for row in s])
    port = ds.sigma_tt_eff_port.values
    peak = ds.attrs["max_hoop_effective_stress_Pa"]
    assert np.max(np.abs(extrap - port)) < 0.01 * peak
    idx = np.searchsorted(ds.t_series.values, ds.t.values)
    assert np.max(np.abs(ds.sigma_tt_eff_port_series.values[idx] - extrap)) < 0.01 * peak
    assert peak >= port.max() and peak == ds.sigma_tt_eff_port_series.values.max()
