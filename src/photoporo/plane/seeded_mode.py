"""A seeded angular mode of the plane model's displacement front (issue 18, verification 3).

The reference is the linear stability of a sharp radial front (Paterson 1981,
:mod:`photoporo.exact.radial_stability`). The plane model's front is a Buckley-Leverett shock
from S_wi = 0 to the Welge saturation S_f, followed by a rarefaction. Its sharp-interface limit
is a front at r_f behind which the pore volume holds water at the mean saturation S_f / f_w(S_f)
(Welge), so the *equivalent front radius* of a sector is defined from the sector's content of
the indicator chi = min(S_w / S_f, 1) (1 behind the shock, 0 ahead of it):

.. math:: r_f(\\theta_j)^2 = r_0^2 + 2 \\sum_i V_i\\,\\chi_{ij},

with V_i the radial grid's ring volumes per radian. Being a sum over cells it varies smoothly
as the smeared shock crosses cell boundaries (a threshold crossing does not: its cell-phase
jitter multiplies the mode amplitude by an O(1) factor on coarse grids).

:func:`run_seeded_mode` runs the model axisymmetrically (k0_heterogeneity = 0) until the mean
front reaches ``r_seed``, shifts every sector's saturation profile radially by
eps cos(n theta) (a front displacement of mode n), and continues with steps of a fixed Courant
number of the shock, recording the mean front radius and the mode's amplitude.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..exact.buckley_leverett import welge_front
from ..parameters import Numerics, Parameters
from .grid import PolarGrid
from .stepper import PlaneStepper, StepRejected

MAX_HALVINGS = 6  # a rejected step is retried as two half steps, at most this deep


def front_radii(grid: PolarGrid, S: np.ndarray, S_front: float) -> np.ndarray:
    """Equivalent front radius of each sector [m], shape (M,), from the cells' S_w (N, M).

    Args:
        grid: the polar grid. S: water saturation of the cells [-].
        S_front: the shock (Welge) saturation S_f [-], > 0.
    """
    chi = np.clip(np.asarray(S, dtype=float) / S_front, 0.0, 1.0)
    return np.sqrt(grid.r0**2 + 2.0 * (grid.radial.volume[:, None] * chi).sum(axis=0))


def mode_amplitude(theta: np.ndarray, values: np.ndarray, n: int) -> float:
    """Amplitude |c_n| of the angular Fourier mode n >= 1 of values sampled at theta [same unit]."""
    a = 2.0 / values.size * float(np.sum(values * np.cos(n * theta)))
    b = 2.0 / values.size * float(np.sum(values * np.sin(n * theta)))
    return math.hypot(a, b)


def seed_mode(grid: PolarGrid, S: np.ndarray, n: int, eps: float) -> np.ndarray:
    """S with each sector's radial profile shifted outward by eps cos(n theta_j) [m]."""
    r = grid.radial.r
    delta = eps * np.cos(n * grid.theta)
    out = np.empty_like(S)
    for j in range(grid.M):
        out[:, j] = np.interp(r - delta[j], r, S[:, j])
    return out


@dataclass
class SeededModeRun:
    """The record of :func:`run_seeded_mode` after the seed (SI units)."""

    n: int
    t: np.ndarray  # [s]
    r_front: np.ndarray  # mean equivalent front radius [m]
    amplitude: np.ndarray  # amplitude of mode n of the equivalent front radius [m]
    S_front: float  # Welge shock saturation [-]
    steps: int


def shock_saturation(params: Parameters) -> tuple[float, float]:
    """(S_f, f_w(S_f) / S_f): the Welge shock saturation [-] and its speed factor [-]."""
    S_f, xi_f = welge_front(eta_w=params.eta_w, eta_o=params.eta_o, S_wc=params.S_wc,
                            S_ro=params.S_ro, a_w=params.a_w, a_o=params.a_o, S_i=params.S_wi)
    return S_f, xi_f


def run_seeded_mode(params: Parameters, *, cells: int, cells_theta: int, n: int,
                    r_seed: float, r_end: float, eps: float, courant: float = 1.0,
                    ) -> SeededModeRun:
    """Seed mode n of the front at r_seed [m] with amplitude eps [m] and run to r_end [m].

    Args:
        params: parameters with k0_heterogeneity = 0 and S_wi = 0 (a Welge shock).
        cells, cells_theta: the grid. n: the seeded mode (>= 1).
        r_seed, r_end: mean front radii [m] of the seed and of the end, r0 < r_seed < r_end < R.
        eps: seeded front displacement [m] (small against r_seed / n: the linear regime).
        courant: shock Courant number of the steps, dt = courant dr / V_f(r_f) [-], with
            V_f = Q xi_f / (2 pi h phi r_f) the shock speed.
    """
    if params.k0_heterogeneity != 0.0:
        msg = (f"k0_heterogeneity = {params.k0_heterogeneity!r} is not valid here; the seeded-"
               "mode run needs 0 (an exactly axisymmetric base state)")
        raise ValueError(msg)
    if not params.r0 < r_seed < r_end < params.R:
        msg = (f"r_seed, r_end = {r_seed!r}, {r_end!r} m are not valid; they need "
               f"r0 < r_seed < r_end < R = {params.r0!r} < ... < {params.R!r} m")
        raise ValueError(msg)
    num = Numerics(cells=cells, cells_theta=cells_theta, geometry="plane",
                   coupling="sequential", engine="numpy").resolved(params)
    stp = PlaneStepper(params, num)
    g = stp.grid
    S_f, xi_f = shock_saturation(params)
    dr = float(np.min(g.radial.dr))

    def dt_at(r_f: float) -> float:
        speed = params.Q * xi_f / (2.0 * math.pi * params.h * params.phi * max(r_f, g.r0 + dr))
        return courant * dr / speed

    def advance(st, dt, depth=0):
        try:
            return stp.step(st, dt)
        except StepRejected:
            if depth >= MAX_HALVINGS:
                raise
            return advance(advance(st, 0.5 * dt, depth + 1), 0.5 * dt, depth + 1)

    st = stp.initial_state()
    steps = 0
    while (r_f := float(front_radii(g, st.S, S_f).mean())) < r_seed:
        st = advance(st, dt_at(r_f))
        steps += 1
    st.S = seed_mode(g, st.S, n, eps)
    t, rm, amp = [], [], []
    while True:
        rf = front_radii(g, st.S, S_f)
        t.append(st.t)
        rm.append(float(rf.mean()))
        amp.append(mode_amplitude(g.theta, rf, n))
        if rm[-1] >= r_end:
            break
        st = advance(st, dt_at(rm[-1]))
        steps += 1
    return SeededModeRun(n=n, t=np.array(t), r_front=np.array(rm), amplitude=np.array(amp),
                         S_front=S_f, steps=steps)


def growth_ratio(run: SeededModeRun, params: Parameters, *, r_a: float, r_b: float) -> float:
    """Measured over predicted growth exponent of the mode between mean front radii r_a, r_b [m].

    The least-squares slope of ln(amplitude) against the linear theory's exponent
    Phi(r_f) = ln(eps(r_f) / eps(r_a)) (:func:`photoporo.exact.radial_stability.amplitude_ratio`,
    uniform port pressure as the model's single P_inj, lambda_in = k0 / eta_w the water's
    end-point mobility, lambda_out = k0 / eta_o) over the recorded states with
    r_a <= r_f <= r_b: 1 when the model grows the mode at the theory's rate.
    """
    from ..exact.radial_stability import amplitude_ratio

    w = (run.r_front >= r_a) & (run.r_front <= r_b)
    if np.count_nonzero(w) < 3:
        msg = (f"r_a, r_b = {r_a!r}, {r_b!r} m hold {np.count_nonzero(w)} recorded states; "
               "the fit needs >= 3 (widen the window or refine the steps)")
        raise ValueError(msg)
    phi = np.array([math.log(amplitude_ratio(run.n, r_start=r_a, r_end=float(r), R=params.R,
                                             r0=params.r0, lambda_in=params.k0 / params.eta_w,
                                             lambda_out=params.k0 / params.eta_o,
                                             inner="pressure"))
                    for r in run.r_front[w]])
    slope, _ = np.polyfit(phi, np.log(run.amplitude[w]), 1)
    return float(slope)
