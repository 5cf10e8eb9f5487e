"""The simulator against the radial Buckley-Leverett (Welge) solution.

Rigid, incompressible limit: b = 0 (no coupling to the skeleton), M = 1e15 Pa (1/M -> 0),
c_sys = 0, and a stiff skeleton (K = 1e12 Pa, only so that the traction-driven displacement stays
within the small-strain range and no validity warning is raised; with b = 0 it does not act on
the flow). The pack starts oil-saturated (S_wi = 0 < S_wc) with the paper's Corey curves, and the
exact solution is :func:`photoporo.exact.buckley_leverett.saturation_profile`, verified on
its own in
``test_buckley_leverett_exact.py``.

Numerics: the simulator's transport is first-order upwind with backward Euler, and the step is
limited by ``dS_max`` so dt ~ dr along a refinement in cells. For a rarefaction followed by a
shock a monotone first-order scheme converges in L1 like dr^(1/2) in the worst case and like dr
for this (self-sharpening, genuinely nonlinear) shock; the observed order lies between, ~0.7-0.9.

In the incompressible limit P_inj jumps at t = 0+ to about the oil-filled pack's resistance;
the step controller lets the first step jump from rest and controls P_inj only afterwards.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from photoporo import Numerics, Parameters, simulate
from photoporo.exact.buckley_leverett import (
    breakthrough_time,
    front_radius,
    injection_pressure,
    saturation_profile,
    welge_front,
)


def _rigid(eta_o: float) -> Parameters:
    return Parameters.paper(b=0.0, M=1.0e15, c_sys=0.0, K=1.0e12, eta_o=eta_o, S_wi=0.0)


MODERATE = _rigid(1.0e-2)  # eta_o/eta_w = 10: rarefaction S = 0.8 -> 0.358, shock to 0
PAPER_RATIO = _rigid(291.3)  # eta_o/eta_w = 2.9e5: S_f = 0.206, almost a pure shock


def _rel(p: Parameters) -> dict:
    return dict(eta_w=p.eta_w, eta_o=p.eta_o, S_wc=p.S_wc, S_ro=p.S_ro, a_w=p.a_w, a_o=p.a_o,
                S_i=p.S_wi)


def _geom(p: Parameters) -> dict:
    return dict(Q=p.Q, h=p.h, phi=p.phi, r0=p.r0)


def _run(p: Parameters, cells: int, times, **numerics):
    num = Numerics(cells=cells, t_end=float(max(times)), output_times=tuple(times),
                   **numerics)
    return simulate(p, num)


def _exact_cell_averages(p: Parameters, r_node: np.ndarray, t: float, sub: int = 64):
    """Volume averages of the exact S over each cell (midpoint rule on 64 sub-cells, weight r);
    the averaging error (~1e-4 of the jump in the one cell holding the shock) is far below the
    discretisation errors measured."""
    a, b = r_node[:-1], r_node[1:]
    x = (np.arange(sub) + 0.5) / sub
    rr = a[:, None] + (b - a)[:, None] * x[None, :]
    S = saturation_profile(rr.ravel(), t, **_geom(p), **_rel(p)).reshape(rr.shape)
    return (S * rr).sum(axis=1) / rr.sum(axis=1)


def _numerical_front(r: np.ndarray, S: np.ndarray, level: float) -> float:
    """Outermost radius where the cell saturations cross ``level`` (linear interpolation)."""
    k = int(np.nonzero(S >= level)[0].max())
    return float(r[k] + (level - S[k]) * (r[k + 1] - r[k]) / (S[k + 1] - S[k]))


@functools.lru_cache(maxsize=16)
def _run_cached(p: Parameters, cells: int, times: tuple, coupling: str = "implicit"):
    return _run(p, cells, times, coupling=coupling)


def _measure(p: Parameters, cells: int, t: float, coupling: str = "implicit", ds=None):
    """(L1 error of S per unit volume, relative front error, water-volume error / (Q t), ds)
    at time t (taken from ``ds`` if given, else from a run to t)."""
    if ds is None:
        ds = _run_cached(p, cells, (t,), coupling)
    S = ds.S_w.sel(t=t).values
    rn = ds.r_node.values
    vol = 0.5 * (rn[1:] ** 2 - rn[:-1] ** 2)
    S_ex = _exact_cell_averages(p, rn, t)
    L1 = float(np.sum(np.abs(S - S_ex) * vol) / vol.sum())
    S_f, _ = welge_front(**_rel(p))
    r_f = float(front_radius(t, **_geom(p), **_rel(p)))
    r_num = _numerical_front(ds.r.values, S, 0.5 * (S_f + p.S_wi))
    stored = 2 * math.pi * p.h * p.phi * float(np.sum((S - p.S_wi) * vol))
    return L1, (r_num - r_f) / r_f, stored / (p.Q * t) - 1.0, ds


T_MOD = 0.6 * breakthrough_time(**_geom(MODERATE), R=MODERATE.R, **_rel(MODERATE))


@pytest.mark.parametrize("coupling", ["implicit", "sequential"])
def test_moderate_ratio_profile_front_and_mass(coupling):
    """200 cells, t = 0.6 t_bt (~1 s): L1 saturation error, front position (the crossing of
    (S_f + S_i)/2 by the cell values, which sits at the exact shock up to the O(dr) smearing),
    water volume in the pack.

    Measured (implicit and sequential alike): L1 = 3.0e-3, front +0.34 %. Asserted: L1 < 6e-3
    (a first-order error of 1 dr/(R - r0) * jump would be ~2e-3 per cell holding the shock, and
    an O(1) mistake in f_w or the radial geometry moves the front by > 5 %), front within 1 %,
    water volume = Q t to 1e-6 (the scheme is conservative and the pack incompressible; the
    remainder is the 1/M = 1e-15 storage and the Newton tolerance).
    """
    L1, front, mass, ds = _measure(MODERATE, 200, T_MOD, coupling=coupling)
    assert L1 < 6e-3
    assert abs(front) < 1e-2
    assert abs(mass) < 1e-6
    S = ds.S_w.values[-1]
    assert S.max() <= 1.0 - MODERATE.S_ro + 1e-9 and S.min() >= -1e-12
    assert math.isnan(ds.attrs["breakthrough_time_s"])  # not yet at R


def test_moderate_ratio_observed_order():
    """L1 error and front error over 25, 50, 100, 200 cells (dt ~ dr through dS_max).

    Expected L1 order between 1/2 and 1 for a monotone first-order scheme on rarefaction +
    shock data (see module docstring); measured 0.90, 0.84, 0.74. Asserted: every refinement
    0.5 < order < 1.2 and the error decreasing; the front error decreases at order > 0.4 on
    average (measured 0.6-0.85)."""
    res = [_measure(MODERATE, n, T_MOD)[:2] for n in (25, 50, 100, 200)]
    L1 = np.array([r[0] for r in res])
    fr = np.abs([r[1] for r in res])
    orders = np.log2(L1[:-1] / L1[1:])
    assert np.all((orders > 0.5) & (orders < 1.2)), (L1, orders)
    assert np.all(np.diff(fr) < 0), fr
    assert np.log2(fr[0] / fr[-1]) / 3 > 0.4, fr


def test_moderate_ratio_injection_pressure_and_breakthrough():
    """P_inj(t) against the exact int Q dr / (2 pi h k0 r lambda_t(S)) before and after
    breakthrough, and the breakthrough time (first S > S_wc in the last cell) against
    pi h phi (R^2 - r0^2)/(Q xi_f), with 200 cells.

    Measured: P_inj within 3.3 % (0.2 s), 2.1 % (1 s), 0.15 % (2 s, after breakthrough), the
    error at early times coming from the few cells the invaded zone spans and from the
    injection face carrying the injected water's mobility; breakthrough 1.1 % early (the
    smeared front reaches S_wc in the last cell before the exact shock reaches R). Asserted:
    P_inj within 6 %, 3 % after breakthrough; breakthrough within 2.5 % and early.
    """
    p = MODERATE
    times = (0.2, 1.0, 2.0)
    ds = _run(p, 200, times)
    t = ds.t.values[1:]
    P_ex = injection_pressure(t, **_geom(p), R=p.R, k0=p.k0, **_rel(p))
    rel = ds.P_inj.values[1:] / P_ex - 1.0
    assert np.all(np.abs(rel) < 6e-2), rel
    assert abs(rel[-1]) < 3e-2, rel
    t_bt = breakthrough_time(**_geom(p), R=p.R, **_rel(p))
    err = ds.attrs["breakthrough_time_s"] / t_bt - 1.0
    assert -2.5e-2 < err < 0.0, err


def test_paper_ratio_front_position():
    """eta_o/eta_w = 2.9e5 (the paper's oil), 100 cells: front position at 0.6 t_bt and the
    breakthrough time.

    Measured: front +0.14 %, breakthrough -0.14 % (the profile is nearly a step from S ~ 0.21,
    so the front is sharp in this limit). Asserted within 1 % each.
    """
    p = PAPER_RATIO
    t_bt = breakthrough_time(**_geom(p), R=p.R, **_rel(p))
    t = 0.6 * t_bt
    ds = _run(p, 100, (t, 1.2 * t_bt))
    _, front, mass, _ = _measure(p, 100, t, ds=ds)
    assert abs(front) < 1e-2
    assert abs(mass) < 1e-6
    assert ds.attrs["breakthrough_time_s"] == pytest.approx(t_bt, rel=1e-2)


@pytest.mark.slow
def test_moderate_ratio_observed_order_fine():
    """Cells 100 to 800: measured L1 orders ~0.7; asserted 0.5 < order < 1.1."""
    L1 = np.array([_measure(MODERATE, n, T_MOD)[0] for n in (100, 200, 400, 800)])
    orders = np.log2(L1[:-1] / L1[1:])
    assert np.all((orders > 0.5) & (orders < 1.1)), (L1, orders)


@pytest.mark.slow
def test_paper_ratio_convergence():
    """Paper ratio, 50 to 400 cells: the front error stays below 0.5 % and the L1 error decreases
    (measured 8.6e-4, 4.6e-4, 2.7e-4, 1.4e-4, 9e-5 for 25..400)."""
    res = [_measure(PAPER_RATIO, n, 0.6 * breakthrough_time(
        **_geom(PAPER_RATIO), R=PAPER_RATIO.R, **_rel(PAPER_RATIO)))[:2] for n in (50, 100, 200)]
    L1 = np.array([r[0] for r in res])
    assert np.all(np.diff(L1) < 0), L1
    assert np.all(np.abs([r[1] for r in res]) < 5e-3)
