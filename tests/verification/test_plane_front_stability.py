"""Plane model, flow off symmetry (issue 18, test 3): a seeded angular mode of the front grows
at the rate of the linear stability of a sharp radial displacement (Paterson 1981).

The regime, and why the linear theory applies there:

- **rigid, incompressible**: b = 0 (no Biot coupling, so the skeleton does not move the fluid),
  M = 1e12 Pa (no storage) and c_sys = 0 (the port takes exactly Q): the theory's Darcy flow;
- **sharp-interface limit of the regularisation**: dispersion_length = 0 (the plane model's
  finger-width length; its effect is a damping of order alpha n / r_f, 0.6 at the default
  alpha = 2 mm, n = 3, r_f = 1 cm, so it must be off to compare with the sharp theory);
- **a sharp, strongly unstable front**: the paper's fluids (eta_o / eta_w = 2.9e5) with Corey
  exponents a_w = 1.5, a_o = 1. The Buckley-Leverett shock goes from S_w = 0 to the Welge
  saturation S_f = 0.2031, where the total mobility is already 72 times the oil's, and rises
  behind it; so the inner region is nearly equipotential and the theory's bracket
  n (lambda_in - lambda_out) T_in T_out / (lambda_in T_in + lambda_out T_out) - 1 lies
  between its values at lambda_in / lambda_out = 72 and 2.9e5, whose growth exponents over
  14-30 mm differ by 4.1 % for n = 3
  (a_w = 1, the largest contrast, has a kink in f_w at S_wc that stalls the transport Newton;
  the paper's a_w = 2, a_o = 5 leaves 94 % of the invaded area below 100 times the oil's
  mobility, a graded front the sharp theory does not describe);
- **small amplitude**: eps = 1e-9 m. The discrete shock has cells just above S_wc, where
  df_w/dS ~ 1e4, and the cell ahead of them answers a front shift with a saturation change
  ~6000 eps / m: a shift of 1e-5 m is already nonlinear on fine grids (measured: the growth
  exponent over the theory's is 0.57 at eps = 1e-5 m against 0.84 at 1e-9 m on 64 x 32 cells;
  on 32 x 16 cells 1e-7, 1e-9 and 5e-10 m agree to 1e-4), while the round-off of the
  axisymmetric base state is ~1e-16 m;
- **a resolved mode**: n = 3 with 16 to 64 sectors (the angular discretisation error of the
  mode's Laplacian, (n dtheta)^2 / 12, is 11 % to 0.7 %), the walls in the theory (the
  finite-annulus T_in, T_out, uniform port pressure as the model's single P_inj).

The measured quantity is the mode's amplitude of the equivalent front radius per sector
(:func:`photoporo.plane.seeded_mode.front_radii`) and the figure of merit is the slope of its
logarithm against the theory's exponent over 14 mm <= r_f <= 30 mm (1 = the theory's rate).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from photoporo.parameters import Parameters
from photoporo.plane.grid import PolarGrid
from photoporo.plane.seeded_mode import (
    front_radii,
    growth_ratio,
    mode_amplitude,
    run_seeded_mode,
    seed_mode,
)

N_MODE = 3
R_SEED, R_A, R_B = 0.010, 0.014, 0.030  # [m]
EPS = 1e-9  # seeded front displacement [m]


def _params() -> Parameters:
    return Parameters.paper(a_w=1.5, a_o=1.0, b=0.0, M=1e12, c_sys=0.0, dispersion_length=0.0)


def _ratio(cells: int, cells_theta: int, eps: float = EPS) -> float:
    prm = _params()
    run = run_seeded_mode(prm, cells=cells, cells_theta=cells_theta, n=N_MODE, r_seed=R_SEED,
                          r_end=R_B + 0.001, eps=eps, courant=1.0)
    return growth_ratio(run, prm, r_a=R_A, r_b=R_B)


def test_front_radii_and_mode_of_a_shifted_sharp_front():
    """The equivalent radius of a sharp front at r_f(theta) = r_s + eps cos(n theta) is r_f
    to the radial cell's resolution of chi, and its mode-n amplitude is eps (to 1e-9 of r_s).

    A step profile S = S_f behind r_f(theta) is drawn with the cell containing the front
    partly filled in proportion to its area behind the front, so the content is exact.
    """
    g = PolarGrid(0.004, 0.053, 200, 32)
    S_f, r_s, eps = 0.2, 0.02, 2e-4
    rf = r_s + eps * np.cos(N_MODE * g.theta)
    rn = g.radial.r_node
    frac = np.clip((rf[None, :] ** 2 - rn[:-1, None] ** 2)
                   / (rn[1:, None] ** 2 - rn[:-1, None] ** 2), 0.0, 1.0)
    got = front_radii(g, S_f * frac, S_f)
    assert np.max(np.abs(got - rf)) < 1e-9 * r_s
    assert mode_amplitude(g.theta, got, N_MODE) == pytest.approx(eps, rel=1e-6)
    assert mode_amplitude(g.theta, got, N_MODE + 1) < 1e-9 * r_s


def test_seed_mode_shifts_each_sector():
    """seed_mode moves a radial profile by eps cos(n theta) in every sector (linear profile:
    exactly, away from the ends)."""
    g = PolarGrid(0.004, 0.053, 50, 16)
    S = np.repeat((1.0 - g.radial.r / g.R)[:, None], g.M, axis=1)
    out = seed_mode(g, S, 2, 1e-4)
    expect = 1.0 - (g.radial.r[:, None] - 1e-4 * np.cos(2 * g.theta)[None, :]) / g.R
    assert np.max(np.abs(out[1:-1] - expect[1:-1])) < 1e-14


@pytest.mark.filterwarnings("ignore::photoporo.model.errors.ModelValidityWarning")
def test_seeded_mode_grows_linearly_fast():
    """Fast variant on the coarse grid (32 x 16, ~3 s): the mode grows, the run is linear in
    the seed (halving eps halves every amplitude to 1e-4: the slope is the same to 1e-3) and
    the growth exponent is within the coarse grid's band 0.6-1.0 of the theory's (the slow
    test below shows it converging to 1)."""
    r1 = _ratio(32, 16)
    r2 = _ratio(32, 16, eps=0.5 * EPS)
    assert abs(r1 - r2) < 1e-3
    assert 0.6 < r1 < 1.0


@pytest.mark.slow
@pytest.mark.timeout(3600)  # minutes of CPU, above the suite's 300 s default
@pytest.mark.filterwarnings("ignore::photoporo.model.errors.ModelValidityWarning")
def test_seeded_mode_growth_converges_to_paterson():
    """Three grids (32 x 16, 64 x 32, 128 x 64 cells, shock Courant number 1, so dt ~ dr):
    the growth exponent over the theory's approaches 1 at observed order ~1 (the shock is
    smeared over a few cells and the scheme is first-order upwind in space and backward Euler
    in time), and the finest grid is within 10 % of the theory (issue 18's tolerance).

    Measured: 0.7147, 0.8527, 0.9187 with one BLAS thread, 0.9213 with several (errors 0.285,
    0.147, 0.081: orders 0.95, 0.86 against the theory; self-convergence order 1.06),
    Richardson extrapolation 0.979 (0.989), inside the theory's own band [0.959, 1] for an
    inner mobility between 72 lambda_o (the shock) and k0 / eta_w (module docstring). The
    finest grid's third digit depends on round-off: beyond r_f = 28 mm the seed's harmonics
    (modes 24-30, ~3e-5 m) are near the nonlinear regime (over 14-28 mm all runs agree to 1e-3).
    At d6e3308 (a direct solve every time): 0.9155, Richardson 0.968. About 1 min of CPU with
    one BLAS thread (2-4 min with several, which spin in GMRES).
    """
    ratios = [_ratio(32, 16), _ratio(64, 32), _ratio(128, 64)]
    e = [abs(1.0 - r) for r in ratios]
    order = math.log2(e[0] / e[1]), math.log2(e[1] / e[2])
    p = math.log2((ratios[1] - ratios[0]) / (ratios[2] - ratios[1]))
    extrapolated = ratios[2] + (ratios[2] - ratios[1]) / (2.0**p - 1.0)
    msg = (f"ratios {ratios}, errors {e}, observed orders {order}, self-convergence order {p}, "
           f"Richardson {extrapolated}")
    assert e[2] < 0.10, msg
    assert e[0] > e[1] > e[2], msg
    assert 0.6 < order[1] < 2.0 and 0.6 < p < 2.0, msg
    assert 0.95 < extrapolated < 1.02, msg
