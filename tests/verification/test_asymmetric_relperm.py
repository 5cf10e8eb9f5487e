"""Asymmetric residual saturations and Corey exponents (S_wc != S_ro, a_w != a_o).

Every other test used S_wc = S_ro, so swapping them in the mobilities passed the suite. Here
S_wc = 0.1, S_ro = 0.3, a_w = 3, a_o = 2: the laws against hand-computed values, each
engine's own Corey evaluation against photoporo.constitutive, and one transient run against
the radial Buckley-Leverett solution (photoporo.exact.buckley_leverett) with those values.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from photoporo import Numerics, Parameters, simulate
from photoporo.constitutive import drelperm_oil, drelperm_water, relperm_oil, relperm_water
from photoporo.exact.buckley_leverett import breakthrough_time, saturation_profile
from photoporo.model.transport import RelativePermeability

ASYM = dict(S_wc=0.1, S_ro=0.3, a_w=3.0, a_o=2.0)


def test_corey_laws_with_asymmetric_end_points():
    """k_rw((0.55 - 0.1)/0.9 = 1/2) = 1/8, k_ro(1 - 0.35/0.7 = 1/2) = 1/4, by hand; the
    derivatives 3 (1/2)^2 / 0.9 and -2 (1/2) / 0.7; the end points at S_wc and 1 - S_ro."""
    assert relperm_water(0.55, 0.1, 3.0) == pytest.approx(0.125, rel=1e-14)
    assert relperm_oil(0.35, 0.3, 2.0) == pytest.approx(0.25, rel=1e-14)
    assert drelperm_water(0.55, 0.1, 3.0) == pytest.approx(0.75 / 0.9, rel=1e-14)
    assert drelperm_oil(0.35, 0.3, 2.0) == pytest.approx(-1.0 / 0.7, rel=1e-14)
    assert relperm_water(0.1, 0.1, 3.0) == 0.0 and relperm_oil(0.7, 0.3, 2.0) == 0.0
    assert relperm_water(0.05, 0.1, 3.0) == 0.0 and relperm_oil(0.0, 0.3, 2.0) == 1.0


def test_both_engines_evaluate_the_same_asymmetric_mobilities():
    """The numpy engine's RelativePermeability and the compiled kernel's mobilities (which
    compile constitutive.corey) against the constitutive laws, over S in [0, 1] (1e-13)."""
    from photoporo.model import kernel_numba
    from photoporo.model.time_loop import Simulator

    prm = Parameters.paper(**ASYM)
    S = np.linspace(0.0, 1.0, 101)
    cw, co = prm.k0 / prm.eta_w, prm.k0 / prm.eta_o
    expect = (cw * relperm_water(S, 0.1, 3.0), co * relperm_oil(S, 0.3, 2.0),
              cw * drelperm_water(S, 0.1, 3.0), co * drelperm_oil(S, 0.3, 2.0))
    kr = RelativePermeability(prm).mobilities_and_derivatives(S)
    c = Simulator(prm, Numerics(cells=10)).stepper.newton.c
    kn = np.array([kernel_numba.mobilities(s, c) for s in S]).T
    for got in (kr, kn):
        for g, e in zip(got, expect, strict=True):
            assert np.allclose(g, e, rtol=1e-13, atol=1e-13 * np.max(np.abs(e)))


def _rigid() -> Parameters:
    return Parameters.paper(b=0.0, M=1.0e15, c_sys=0.0, K=1.0e12, eta_o=1.0e-2, S_wi=0.0,
                            **ASYM)


def _exact_averages(p: Parameters, rn: np.ndarray, t: float, swap: bool = False):
    kw = dict(eta_w=p.eta_w, eta_o=p.eta_o, S_wc=p.S_ro if swap else p.S_wc,
              S_ro=p.S_wc if swap else p.S_ro, a_w=p.a_w, a_o=p.a_o, S_i=p.S_wi)
    x = (np.arange(64) + 0.5) / 64
    rr = rn[:-1, None] + np.diff(rn)[:, None] * x[None, :]
    S = saturation_profile(rr.ravel(), t, Q=p.Q, h=p.h, phi=p.phi, r0=p.r0, **kw)
    S = S.reshape(rr.shape)
    return (S * rr).sum(axis=1) / rr.sum(axis=1)


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_transient_buckley_leverett_with_asymmetric_curves(engine):
    """Rigid incompressible limit, viscosity ratio 10, t = 0.6 t_bt, 200 cells: L1 error of
    S_w per unit volume against the exact profile. Measured 4.9e-3 (the symmetric case of
    test_buckley_leverett.py measures 3.0e-3 against the same bound, 6e-3: the first-order
    smearing of a front that is here a larger jump). The exact profile with S_wc and S_ro
    swapped is 0.12 away (asserted > 4x the bound), so the swap cannot pass."""
    p = _rigid()
    t = 0.6 * breakthrough_time(Q=p.Q, h=p.h, phi=p.phi, r0=p.r0, R=p.R, eta_w=p.eta_w,
                                eta_o=p.eta_o, S_i=p.S_wi, **ASYM)
    ds = simulate(p, Numerics(cells=200, t_end=t, output_times=(t,), engine=engine))
    S = ds.S_w.values[-1]
    rn = ds.r_node.values
    vol = 0.5 * (rn[1:] ** 2 - rn[:-1] ** 2)
    L1 = float(np.sum(np.abs(S - _exact_averages(p, rn, t)) * vol) / vol.sum())
    L1_swapped = float(np.sum(np.abs(S - _exact_averages(p, rn, t, swap=True)) * vol)
                       / vol.sum())
    assert L1 < 6e-3
    assert L1_swapped > 4 * 6e-3
    assert S.max() <= 1.0 - p.S_ro + 1e-9 and math.isnan(ds.attrs["breakthrough_time_s"])
