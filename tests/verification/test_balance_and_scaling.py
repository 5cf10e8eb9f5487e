"""Invariants: water volume balance to round-off, units scaling, split versus implicit."""

import dataclasses
import math

import numpy as np
import pytest

from photoporo import Numerics, Parameters, simulate
from photoporo.grid import RadialGrid


@pytest.mark.parametrize("coupling", ["implicit", "sequential"])
@pytest.mark.parametrize("storage", ["paper", "conservative"])
def test_water_volume_balance_at_every_output_time(coupling, storage):
    """Q t = c_sys V_sys P_inj + water gained by the pack + water produced, to 1e-10.

    And the same for the total fluid (water + oil), whose content is Biot's zeta.
    """
    prm = Parameters.paper()
    num = Numerics(cells=40, t_end=2.4, output_interval=0.2, coupling=coupling,
                   water_storage=storage)
    ds = simulate(prm, num)
    assert np.isfinite(ds.attrs["breakthrough_time_s"])  # production is part of the balance
    assert float(ds.V_w_produced[-1]) > 0
    assert float(ds.V_w_system.max()) > 1e-3 * float(ds.V_w_injected[-1])
    lhs = ds.V_w_injected.values[1:]
    rhs = (ds.V_w_system + ds.V_w_pack - ds.V_w_pack[0] + ds.V_w_produced).values[1:]
    assert np.max(np.abs(lhs - rhs) / lhs) < 1e-10
    assert ds.attrs["water_balance_relative_error"] < 1e-10
    # total fluid: Q t = c_sys V_sys P_inj + sum zeta dV (zeta = b eps_kk + p/M) + produced
    V = RadialGrid(prm.r0, prm.R, num.cells).volume
    zeta = prm.b * ds.eps_kk + ds.p / prm.M
    gained = 2 * math.pi * prm.h * (zeta * V).sum("r")
    total = (ds.V_w_system + gained + ds.V_w_produced + ds.V_o_produced).values[1:]
    assert np.max(np.abs(lhs - total) / lhs) < 1e-10
    if storage == "conservative":
        # the conservative form's water is the Biot pore water sum (phi + zeta) S dV
        np.testing.assert_allclose(ds.V_w_pack, ds.V_w_pore, rtol=1e-10)


def _to_mm_g_s(prm: Parameters) -> Parameters:
    """The same case with lengths in mm, masses in g, time in s (1 Pa = 1 g/(mm s^2))."""
    L = 1e3
    return dataclasses.replace(prm, Q=prm.Q * L**3, k0=prm.k0 * L**2, r0=prm.r0 * L,
                               R=prm.R * L, h=prm.h * L, V_sys=prm.V_sys * L**3)


def test_units_scaling_gives_the_same_dimensionless_answer():
    prm = Parameters.paper()
    num = Numerics(cells=50, t_end=2.5, output_interval=0.5)
    a = simulate(prm, num)
    b = simulate(_to_mm_g_s(prm), num)
    assert b.attrs["breakthrough_time_s"] == pytest.approx(a.attrs["breakthrough_time_s"],
                                                           rel=1e-8)
    np.testing.assert_allclose(b.P_inj, a.P_inj, rtol=1e-8)
    np.testing.assert_allclose(b.u_r / prm.R / 1e3, a.u_r / prm.R,
                               atol=1e-9 * float(np.abs(a.u_r / prm.R).max()))
    np.testing.assert_allclose(b.S_w, a.S_w, atol=1e-8)
    np.testing.assert_allclose(b.delta_sigma_eff, a.delta_sigma_eff,
                               atol=1e-8 * float(np.abs(a.delta_sigma_eff).max()))


def _fixed_step(N, dt, coupling, t_end=1.0):
    num = Numerics(cells=N, t_end=t_end, output_interval=0.5, dS_max=1.0, dP_rel_max=1e9,
                   dt_max=dt, dt_initial=min(dt, 1e-4), dt_growth=2.0, coupling=coupling,
                   coupling_tol=1e9)
    return simulate(Parameters.paper(), num)


def test_time_discretisation_is_first_order():
    """Backward Euler: P_inj(1 s) at fixed steps dt, dt/2, dt/4, dt/8 -> order ~1."""
    Ps = np.array([float(_fixed_step(30, dt, "implicit").P_inj.sel(t=1.0))
                   for dt in (8e-3, 4e-3, 2e-3, 1e-3)])
    d = np.abs(np.diff(Ps))
    orders = np.log2(d[:-1] / d[1:])
    assert np.all((orders > 0.8) & (orders < 1.3)), orders


def test_sequential_split_and_implicit_converge_to_the_same_solution():
    """The difference between the two couplings is a splitting error, O(dt)."""
    diffs = []
    for dt in (4e-3, 2e-3, 1e-3):
        a = float(_fixed_step(30, dt, "implicit").P_inj.sel(t=1.0))
        b = float(_fixed_step(30, dt, "sequential").P_inj.sel(t=1.0))
        diffs.append(abs(a - b) / a)
    diffs = np.array(diffs)
    assert diffs[-1] < 1e-3
    assert np.all(np.log2(diffs[:-1] / diffs[1:]) > 0.7), diffs
