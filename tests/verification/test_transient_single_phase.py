"""The simulator against the semi-analytic transient single-phase solution.

Single-phase water: S_wi = 1 gives k_rw = 1, k_ro = 0, so the saturation never changes and the
model reduces to the linear poroelastic injection problem solved exactly (to ~1e-10) by
:func:`photoporo.exact.transient.single_phase_transient`, itself verified independently of the
simulator in ``test_exact_transient.py``.

Discretisation: backward Euler in time (first order) and second-order finite volumes in space
(cell-centred p, nodal u). Along the refinement path dt = dt_25 (25/N)^2 both error terms scale
as dr^2, so the expected observed order in the number of cells is 2. At late times (steady
state) the time error vanishes and the order is the spatial one, also 2.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from photoporo import Numerics, Parameters, simulate
from photoporo.exact import steady_radial_injection_pressure
from photoporo.exact.transient import single_phase_transient

PAPER = Parameters.paper(Q=1.0e-8, S_wi=1.0)  # Table 1 mechanics; small Q keeps strains ~1e-5
OTHER = Parameters.paper(Q=3.0e-7, k0=2.0e-11, h=1.0e-3, r0=2.0e-3, R=3.0e-2, K=1.0e6, nu=0.25,
                         b=0.6, M=5.0e5, c_sys=0.0, V_sys=1.0e-5, S_wi=1.0)


def _exact_kwargs(p: Parameters) -> dict:
    return dict(Q=p.Q, mobility=p.k0 / p.eta_w, h=p.h, r0=p.r0, R=p.R, K=p.K, nu=p.nu, b=p.b,
                M=p.M, c_sys=p.c_sys, V_sys=p.V_sys)


def _diffusion_time(p: Parameters) -> float:
    """S R^2 / kappa [s] with S = 1/M + b^2/(lambda + 2G)."""
    S = 1.0 / p.M + p.b**2 / p.oedometric_modulus
    return S * p.R**2 / (p.k0 / p.eta_w)


def _errors(p: Parameters, cells: int, dt: float, times: np.ndarray):
    """Relative errors (P_inj, p, u_r) per output time: |P - P_ex|/P_ex,
    max_r |p - p_ex| / P_ex and max_node |u - u_ex| / max|u_ex|."""
    num = Numerics(cells=cells, t_end=float(times[-1]), output_times=tuple(times), dt_max=dt,
                   dt_initial=dt, dP_rel_max=1.0e3)
    ds = simulate(p, num)
    t = ds.t.values
    keep = np.isin(t, times)
    assert keep.sum() == len(times)
    ex_c = single_phase_transient(t[keep], ds.r.values, **_exact_kwargs(p))
    ex_n = single_phase_transient(t[keep], ds.r_node.values, **_exact_kwargs(p))
    P = ds.P_inj.values[keep]
    np.testing.assert_allclose(ds.S_w.values, 1.0, rtol=0, atol=1e-14)  # frozen, to round-off
    eP = np.abs(P / ex_c["P_inj"] - 1.0)
    ep = np.abs(ds.p.values[keep] - ex_c["p"]).max(axis=1) / ex_c["P_inj"]
    eu = (np.abs(ds.u_r.values[keep] - ex_n["u_r"]).max(axis=1)
          / np.abs(ex_n["u_r"]).max(axis=1))
    return eP, ep, eu


@pytest.mark.parametrize(
    ("p", "label"), [(PAPER, "paper, c_sys > 0"), (OTHER, "other moduli, c_sys = 0")])
def test_simulator_matches_semi_analytic_solution(p, label):
    """P_inj(t), p(r, t) and u_r(r, t) at 0.1, 0.3 and 1 diffusion time with 50 cells and
    dt = 1e-3 S R^2/kappa.

    The error is O(dr^2 + dt) (see module docstring); measured for the paper set: 2e-3 (P_inj),
    3.4e-3 (p, largest at the earliest time where the port gradient is steepest) and 2.3e-3
    (u_r). Asserted 1e-2 for each: a first-order spatial error (a missing r in a face area,
    a misplaced boundary condition) would give errors of order dr/R = 2e-2 or larger, and a
    wrong coupling term an O(1) error.
    """
    Td = _diffusion_time(p)
    times = Td * np.array([0.1, 0.3, 1.0])
    eP, ep, eu = _errors(p, 50, 1e-3 * Td, times)
    assert eP.max() < 1e-2, (label, eP)
    assert ep.max() < 1e-2, (label, ep)
    assert eu.max() < 1e-2, (label, eu)


def _orders(errors: list[np.ndarray]) -> np.ndarray:
    e = np.array(errors)
    return np.log2(e[:-1] / e[1:])


def test_observed_order_in_cells_is_two():
    """Cells 25, 50, 100 with dt = 4e-3 S R^2/kappa (25/N)^2, errors at 0.3 and 1 diffusion
    time (the max over the two times). Expected order 2 for P_inj, p and u_r; measured
    1.9-2.0. Asserted 1.75 < order < 2.3 for each refinement (an O(dr) error anywhere would
    show as order ~1)."""
    p = PAPER
    Td = _diffusion_time(p)
    times = Td * np.array([0.3, 1.0])
    res = [_errors(p, n, 4e-3 * Td * (25 / n) ** 2, times) for n in (25, 50, 100)]
    for k, name in enumerate(("P_inj", "p", "u_r")):
        orders = _orders([r[k].max() for r in res])
        assert np.all((orders > 1.75) & (orders < 2.3)), (name, orders)


def test_steady_limit_spatial_order():
    """After 30 diffusion times the run is at its discrete steady state (backward Euler has no
    time error there), so the error against the steady closed form is purely spatial:
    expected order 2 in cells for P_inj; asserted 1.8 < order < 2.2 over 25, 50, 100, 200."""
    p = PAPER
    Td = _diffusion_time(p)
    P_ss = steady_radial_injection_pressure(Q=p.Q, mobility=p.k0 / p.eta_w, h=p.h, r0=p.r0,
                                            R=p.R)
    errs = []
    for n in (25, 50, 100, 200):
        num = Numerics(cells=n, t_end=30 * Td, output_times=(30 * Td,), dt_max=Td,
                       dt_initial=1e-3 * Td, dP_rel_max=1e3, dt_growth=2.0)
        ds = simulate(p, num)
        errs.append(abs(ds.P_inj.values[-1] / P_ss - 1.0))
    orders = _orders(errs)
    assert np.all((orders > 1.8) & (orders < 2.2)), (errs, orders)


@pytest.mark.slow
def test_observed_order_fine_grids():
    """Finer study along dt ~ dr^2: cells 50, 100, 200, 400 (t up to 1 diffusion time, ~1 min).
    Expected order 2; asserted 1.85 < order < 2.15 for P_inj, p and u_r."""
    p = PAPER
    Td = _diffusion_time(p)
    times = Td * np.array([0.1, 0.3, 1.0])
    res = [_errors(p, n, 1e-3 * Td * (50 / n) ** 2, times) for n in (50, 100, 200, 400)]
    for k, name in enumerate(("P_inj", "p", "u_r")):
        orders = _orders([r[k].max() for r in res])
        assert np.all((orders > 1.85) & (orders < 2.15)), (name, orders)


def test_early_time_is_syringe_compression():
    """With c_sys > 0 the injection pressure first grows as Q t/(c_sys V_sys): at t = 1e-3 S
    R^2/kappa (about 1e-4 s) the exact ratio is 0.89; the simulator (50 cells, 100 uniform steps
    to that time) must reproduce P_inj there to 2 % (measured 0.8 %: the port diffusion layer,
    of width sqrt(kappa t/S) ~ 1.7 dr, is barely resolved, but the syringe term dominates)."""
    p = PAPER
    Td = _diffusion_time(p)
    t = 1e-3 * Td
    num = Numerics(cells=50, t_end=t, output_times=(t,), dt_max=t / 100, dt_initial=t / 100,
                   dt_min=1e-12, dP_rel_max=1e3)
    ds = simulate(p, num)
    ex = single_phase_transient([t], ds.r.values, **_exact_kwargs(p))
    cV = p.c_sys * p.V_sys
    assert 0.8 < ex["P_inj"][0] * cV / (p.Q * t) < 0.95
    assert ds.P_inj.values[-1] == pytest.approx(ex["P_inj"][0], rel=2e-2)
    assert math.isfinite(ds.attrs["peak_P_inj_Pa"])
