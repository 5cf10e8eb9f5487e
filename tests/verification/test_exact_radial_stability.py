"""The finite-annulus growth rate of a radial displacement front, checked independently.

:func:`photoporo.exact.radial_stability.growth_rate` is what the two-dimensional model's
fingering is verified against (issue 18, item 2.3). Here it is checked against

- Paterson's (1981) unbounded formula, written out below, in the limit r0 -> 0, R -> inf;
- the known behaviour of n = 0 (area conservation: -U / r_f in any geometry and for any
  mobilities), of equal mobilities (a passive front: -U / r_f for every n) and of n = 1
  (always stable in the unbounded cell, neutral as lambda_out / lambda_in -> 0);
- a finite-difference solution of the linearised perturbation problem: the radial ODE
  P'' + P'/r - n^2 P / r^2 = 0 in each fluid on a uniform grid (second order), with the
  inner no-flux condition, P(R) = 0, the pressure jump and flux continuity at the front, and
  the growth rate read from the kinematic condition; its error must fall at order 2 over
  three grids (both port conditions, with and without a front tension);
- with a front tension, Paterson's Hele-Shaw formula with its surface-tension term.
"""

import math

import numpy as np
import pytest
from scipy.sparse import lil_array
from scipy.sparse.linalg import spsolve

from photoporo import Parameters
from photoporo.exact.radial_stability import (
    amplitude_ratio,
    front_radius,
    front_speed,
    growth_rate,
    most_unstable_mode,
)

PRM = Parameters.paper()
GEOM = {"Q": PRM.Q, "h": PRM.h, "phi": PRM.phi}
LAM_OUT = PRM.k0 / PRM.eta_o  # [m^2/(Pa s)]
LAM_IN = 5.0 * LAM_OUT  # a moderate mobility ratio, where the walls matter


def _paterson(n, r_f, lam_in, lam_out):
    """Paterson (1981): sigma_n = (U / r_f) [n (lam_in - lam_out)/(lam_in + lam_out) - 1]."""
    U = PRM.Q / (2.0 * math.pi * r_f * PRM.h * PRM.phi)
    return U / r_f * (n * (lam_in - lam_out) / (lam_in + lam_out) - 1.0)


@pytest.mark.parametrize("n", [0, 1, 2, 5, 20])
def test_paterson_limit(n):
    """r0 = 0, R = inf is Paterson's formula to round-off. With r0 = r_f / s and R = s r_f the
    wall factors are T_in = 1 - 2 s^{-2n} + ..., T_out = 1 + 2 s^{-2n} + ..., so the growth
    rate approaches Paterson's at the observed order 2n in s (within 0.2, from s with
    s^{-2n} = 1e-2 doubled twice); at n = 20 and s = 2 the walls are already below 1e-10."""
    r_f = 0.02
    args = {"r_front": r_f, "lambda_in": LAM_IN, "lambda_out": LAM_OUT} | GEOM
    exact = _paterson(n, r_f, LAM_IN, LAM_OUT)
    assert growth_rate(n, R=math.inf, r0=0.0, **args) == pytest.approx(exact, rel=1e-14)
    s0 = 10.0 ** (1.0 / max(n, 1))
    errors = np.array([abs(growth_rate(n, R=r_f * s, r0=r_f / s, **args) - exact) / abs(exact)
                       for s in (s0, 2.0 * s0, 4.0 * s0, 2.0)])
    if n == 0:
        assert np.max(errors) < 1e-14
    elif n == 20:
        assert errors[-1] < 1e-10
    else:
        orders = np.log2(errors[:2] / errors[1:3])
        assert np.all(np.abs(orders - 2 * n) < 0.2), orders


def test_n0_and_equal_mobilities_decay_like_one_over_r_front():
    """n = 0 is a uniform shift of the front: d(eps)/dt = -U eps / r_f whatever the walls and
    mobilities; with equal mobilities the front is a passive line in the source flow and every
    mode decays at that rate."""
    for r_f in (0.006, 0.02, 0.05):
        U = front_speed(r_f, **GEOM)
        args = {"r_front": r_f, "R": PRM.R, "r0": PRM.r0} | GEOM
        assert growth_rate(0, lambda_in=LAM_IN, lambda_out=LAM_OUT, **args) == pytest.approx(
            -U / r_f, rel=1e-14)
        for n in (1, 2, 7):
            assert growth_rate(n, lambda_in=LAM_OUT, lambda_out=LAM_OUT, **args) == (
                pytest.approx(-U / r_f, rel=1e-14))


def test_n1_is_stable_unbounded_and_neutral_for_an_immobile_outer_fluid():
    """n = 1 (a translation of the bubble) in the unbounded cell has sigma_1 = -2 (U/r_f)
    lam_out / (lam_in + lam_out) < 0 at any mobility ratio, -> 0 when lam_out / lam_in -> 0; a
    finite outer wall destabilises it (the near side has less resistance) and a finite port
    stabilises it."""
    r_f = 0.02
    U = front_speed(r_f, **GEOM)
    for ratio in (1e-3, 0.5, 2.0, 1e3, 1e6):
        lam_in = ratio * LAM_OUT
        s1 = growth_rate(1, r_front=r_f, R=math.inf, r0=0.0, lambda_in=lam_in,
                         lambda_out=LAM_OUT, **GEOM)
        assert s1 == pytest.approx(-2.0 * U / r_f / (1.0 + ratio), rel=1e-12)
        assert s1 < 0.0
    kw = {"r_front": r_f, "lambda_in": 1e6 * LAM_OUT, "lambda_out": LAM_OUT} | GEOM
    walled = growth_rate(1, R=PRM.R, r0=0.0, **kw)
    assert walled > 0.0
    assert growth_rate(1, R=PRM.R, r0=PRM.r0, **kw) < walled


def test_port_condition_matters_near_the_port_only():
    """A uniform port pressure (T_in = coth) destabilises more than a uniform flux (tanh):
    with a front at 1.5 r0 the n = 2 rates differ by more than 10 %, at 10 r0 by < 1e-3
    (coth - tanh = 1 / (sinh x cosh x) ~ 4 (r0 / r_f)^{2n} = 4e-4 there)."""
    def rate(r_f, inner):
        return growth_rate(2, r_front=r_f, R=PRM.R, r0=PRM.r0, lambda_in=LAM_IN,
                           lambda_out=LAM_OUT, inner=inner, **GEOM)
    near = (rate(1.5 * PRM.r0, "pressure"), rate(1.5 * PRM.r0, "flux"))
    far = (rate(10 * PRM.r0, "pressure"), rate(10 * PRM.r0, "flux"))
    assert near[0] > near[1] and (near[0] - near[1]) > 0.1 * abs(near[1])
    assert abs(far[0] - far[1]) < 1e-3 * abs(far[1])


def _finite_difference(n, cells, *, r_f, R, r0, lam_in, lam_out, inner="flux", gamma=0.0):
    """sigma_n [1/s] from the perturbation problem on uniform grids in each fluid.

    The shorter fluid region gets `cells` intervals and the longer one an integer multiple, so
    that the two spacings are within a factor of two and halve together under refinement.
    """
    q = PRM.Q / (2.0 * math.pi * PRM.h)
    k = max(1, round((R - r_f) / (r_f - r0)))
    N, M = (cells, k * cells) if R - r_f >= r_f - r0 else (
        max(1, round((r_f - r0) / (R - r_f))) * cells, cells)
    ri, hi = np.linspace(r0, r_f, N + 1), (r_f - r0) / N
    ro, ho = np.linspace(r_f, R, M + 1), (R - r_f) / M
    A = lil_array((N + M + 2, N + M + 2))
    b = np.zeros(N + M + 2)

    def laplace(row, col, r, dr):  # P'' + P'/r - n^2 P/r^2 at an interior node
        A[row, col - 1] = 1.0 / dr**2 - 1.0 / (2.0 * dr * r)
        A[row, col] = -2.0 / dr**2 - n**2 / r**2
        A[row, col + 1] = 1.0 / dr**2 + 1.0 / (2.0 * dr * r)

    if inner == "flux" or n == 0:  # dP/dr(r0) = 0 (n = 0: the total rate is fixed)
        for col, w in enumerate((-3.0, 4.0, -1.0)):
            A[0, col] = w / (2.0 * hi)
    else:  # uniform port pressure: P(r0) = 0 for n >= 1
        A[0, 0] = 1.0 / hi
    for i in range(1, N):
        laplace(i, i, ri[i], hi)
    d_in = np.zeros(N + M + 2)
    d_in[N - 2:N + 1] = np.array([1.0, -4.0, 3.0]) / (2.0 * hi)  # dP_in/dr at the front
    d_out = np.zeros(N + M + 2)
    d_out[N + 1:N + 4] = np.array([-3.0, 4.0, -1.0]) / (2.0 * ho)
    A[N, N], A[N, N + 1] = 1.0, -1.0  # pressure jump at the front, for eps = 1 m
    b[N] = q / r_f * (1.0 / lam_in - 1.0 / lam_out) + gamma * (n * n - 1) / r_f**2
    for col in range(N - 2, N + 4):  # flux continuity
        A[N + 1, col] = (lam_in * d_in[col] - lam_out * d_out[col]) / lam_out
    for j in range(1, M):
        laplace(N + 1 + j, N + 1 + j, ro[j], ho)
    A[N + M + 1, N + M + 1] = 1.0  # P(R) = 0
    P = spsolve(A.tocsc(), b)
    return (-q / r_f**2 - lam_in * (d_in @ P)) / PRM.phi


CASES = [  # (n, r_f [m], lam_in / lam_out): front near the port, mid-cell, near the wall,
    (2, 0.008, 5.0), (3, 0.02, 5.0), (4, 0.045, 0.2), (1, 0.03, 50.0), (8, 0.02, 1e3),
    (2, 0.03, PRM.mobility_ratio), (0, 0.02, 5.0)]  # eta_o / eta_w: the paper's fluids


@pytest.mark.parametrize("inner", ["flux", "pressure"])
@pytest.mark.parametrize(("n", "r_f", "ratio"), CASES)
def test_finite_difference_perturbation_problem_converges_at_order_two(n, r_f, ratio, inner):
    """Three grids (40, 80, 160 intervals in the shorter fluid region): the second-order
    stencils and one-sided derivatives give an observed order in [1.85, 2.15] (measured 1.89
    to 2.00), and the Richardson extrapolation of the two finest grids agrees with the closed
    form to 1e-4 relative (measured 8e-9 to 5e-5; the finest grid alone is within 1e-3: the
    extrapolation removes the h^2 term, so what is left is O(h^3) plus any error in the
    closed form, which an O(1) mistake in a wall factor or a jump would exceed). n = 0 has
    P' = 0 exactly and so no discretisation error: it is checked to 1e-10."""
    kw = {"r_f": r_f, "R": PRM.R, "r0": PRM.r0, "lam_in": ratio * LAM_OUT, "lam_out": LAM_OUT,
          "inner": inner}
    exact = growth_rate(n, r_front=r_f, R=PRM.R, r0=PRM.r0, lambda_in=kw["lam_in"],
                        lambda_out=LAM_OUT, inner=inner, **GEOM)
    sigma = np.array([_finite_difference(n, c, **kw) for c in (40, 80, 160)])
    errors = np.abs(sigma - exact) / abs(exact)
    if n == 0:
        assert np.max(errors) < 1e-10
        return
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all((orders > 1.85) & (orders < 2.15)), (errors, orders)
    richardson = (4.0 * sigma[2] - sigma[1]) / 3.0
    assert abs(richardson - exact) < 1e-4 * abs(exact)


GAMMA = 1.0e4  # an effective front tension [N/m]: the fastest mode at r_f = 1 cm is n = 10


@pytest.mark.parametrize("inner", ["flux", "pressure"])
@pytest.mark.parametrize("n", [0, 1, 3, 12])
def test_front_tension_against_the_finite_difference_problem(n, inner):
    """With a front tension the jump gains gamma (n^2 - 1) eps / r_f^2: the finite-difference
    problem with that jump converges to the closed form at order 2 (within 0.15) and its
    Richardson extrapolation to 1e-4; n = 0 and n = 1 are unchanged by the tension (a uniform
    shift is fixed by the rate, a translation does not bend the front)."""
    r_f = 0.01
    kw = {"r_f": r_f, "R": PRM.R, "r0": PRM.r0, "lam_in": LAM_IN, "lam_out": LAM_OUT,
          "inner": inner, "gamma": GAMMA}
    exact = growth_rate(n, r_front=r_f, R=PRM.R, r0=PRM.r0, lambda_in=LAM_IN,
                        lambda_out=LAM_OUT, inner=inner, gamma=GAMMA, **GEOM)
    bare = growth_rate(n, r_front=r_f, R=PRM.R, r0=PRM.r0, lambda_in=LAM_IN,
                       lambda_out=LAM_OUT, inner=inner, **GEOM)
    if n <= 1:
        assert exact == bare
        return
    assert exact < bare
    sigma = np.array([_finite_difference(n, c, **kw) for c in (40, 80, 160)])
    errors = np.abs(sigma - exact) / abs(exact)
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(np.abs(orders - 2.0) < 0.15), (errors, orders)
    assert abs((4.0 * sigma[2] - sigma[1]) / 3.0 - exact) < 1e-4 * abs(exact)


def test_front_tension_is_patersons_hele_shaw_term_and_selects_a_mode():
    """Unbounded Hele-Shaw cell (lambda = b^2 / (12 eta), phi = 1, h = b): Paterson's (1981)
    rate with tension, (U/r)[n A - 1] - b^2 T n (n^2 - 1) / (12 (eta_in + eta_out) r^3),
    to 1e-13; its fastest mode is the integer next to the maximum of that cubic."""
    b, eta_in, eta_out, T, r_f, Q = 1e-3, 1e-3, 0.1, 0.03, 0.02, 1e-5
    lam_in, lam_out = b * b / (12 * eta_in), b * b / (12 * eta_out)
    U = Q / (2 * math.pi * r_f * b)
    A = (eta_out - eta_in) / (eta_out + eta_in)

    def paterson(n):
        return U / r_f * (n * A - 1) - b * b * T * n * (n * n - 1) / (
            12 * (eta_in + eta_out) * r_f**3)

    kw = {"r_front": r_f, "R": math.inf, "r0": 0.0, "Q": Q, "h": b, "phi": 1.0,
          "lambda_in": lam_in, "lambda_out": lam_out, "gamma": T}
    for n in (2, 5, 30):
        assert growth_rate(n, **kw) == pytest.approx(paterson(n), rel=1e-13, abs=1e-13)
    n_best, rate = most_unstable_mode(**kw)
    cubic = [paterson(n) for n in range(200)]
    assert n_best == int(np.argmax(cubic))
    assert rate == pytest.approx(max(cubic), rel=1e-13)
    assert 3 < n_best < 100


def test_front_radius_and_amplitude_ratio():
    """r_f(t) holds the injected volume; the amplitude of a mode integrates sigma_n along it:
    unbounded it is (r_end / r_start)^{n A - 1} (closed form, rtol 1e-10 for the quadrature),
    equal mobilities give r_start / r_end in the annulus, and a time-stepped product of
    exp(sigma dt) along r_f(t) agrees with it (midpoint rule, O(dt^2): rtol 1e-4)."""
    t = np.linspace(0.0, 10.0, 11)
    r = front_radius(t, r_start=PRM.r0, **GEOM)
    np.testing.assert_allclose(math.pi * (r**2 - PRM.r0**2) * PRM.h * PRM.phi, PRM.Q * t,
                               rtol=1e-12, atol=1e-20)
    A = (LAM_IN - LAM_OUT) / (LAM_IN + LAM_OUT)
    for n in (1, 3, 8):
        got = amplitude_ratio(n, r_start=0.01, r_end=0.04, R=math.inf, r0=0.0,
                              lambda_in=LAM_IN, lambda_out=LAM_OUT)
        assert got == pytest.approx(4.0 ** (n * A - 1.0), rel=1e-10)
        same = amplitude_ratio(n, r_start=0.01, r_end=0.04, R=PRM.R, r0=PRM.r0,
                               lambda_in=LAM_OUT, lambda_out=LAM_OUT)
        assert same == pytest.approx(0.25, rel=1e-10)
    # time stepping in the bounded annulus: the front from 0.01 m to 0.04 m
    t0 = math.pi * (0.01**2 - PRM.r0**2) * PRM.h * PRM.phi / PRM.Q
    t1 = math.pi * (0.04**2 - PRM.r0**2) * PRM.h * PRM.phi / PRM.Q
    ts = np.linspace(t0, t1, 2001)
    mids = front_radius(0.5 * (ts[1:] + ts[:-1]), r_start=PRM.r0, **GEOM)
    log_growth = sum(growth_rate(3, r_front=rm, R=PRM.R, r0=PRM.r0, lambda_in=LAM_IN,
                                 lambda_out=LAM_OUT, **GEOM) * dt
                     for rm, dt in zip(mids, np.diff(ts), strict=True))
    expected = amplitude_ratio(3, r_start=0.01, r_end=0.04, R=PRM.R, r0=PRM.r0,
                               lambda_in=LAM_IN, lambda_out=LAM_OUT)
    assert math.exp(log_growth) == pytest.approx(expected, rel=1e-4)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"n": -1}, "n = -1 is not valid"),
    ({"n": 2.0}, "n = 2.0 is not valid"),
    ({"r_front": 0.001}, "r_front = 0.001 m"),
    ({"R": 0.01}, "R = 0.01 m"),
    ({"r0": -1.0}, "r0 = -1.0 m"),
    ({"Q": 0.0}, "Q = 0.0 m"),
    ({"phi": 1.5}, "phi = 1.5 is not valid"),
    ({"lambda_out": float("nan")}, "lambda_out = nan"),
    ({"inner": "wall"}, "inner = 'wall' is not valid"),
    ({"gamma": -1.0}, "gamma = -1.0 N/m"),
])
def test_bad_input_names_the_parameter(kwargs, match):
    args = {"n": 2, "r_front": 0.02, "R": PRM.R, "r0": PRM.r0, "lambda_in": LAM_IN,
            "lambda_out": LAM_OUT} | GEOM | kwargs
    n = args.pop("n")
    with pytest.raises(ValueError, match=match):
        growth_rate(n, **args)
