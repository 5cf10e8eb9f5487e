"""The step controller: the one time loop of every model (linear implicit, linear split, finite
strain), with its step control, events, guards, records and every error message.

A *stepper* (:class:`Stepper`) knows one model: how to take one backward-Euler step from a
:class:`State` (raising :class:`StepRejected` when it cannot), the hoop effective stress at the
port, and the model's own validity checks. The controller below knows nothing of the equations:

- the step size is chosen so that the saturation changes by at most ``dS_max`` and the injection
  pressure by at most ``dP_rel_max`` (relative) per step (and, for the split, the splitting
  error by at most ``coupling_tol``); steps that exceed twice that, or fail, are rejected and
  retried smaller;
- steps land exactly on the output times;
- the breakthrough (water mobile in the last cell, S_w > S_wc) is an event located to within
  ``EVENT_TIME_TOL``;
- the guards (``dt_min``, ``max_steps``, ``max_wall_s``, the crawl floor) give up with one-line
  errors from :mod:`.guards`.

What is compiled is each stepper's Newton solve (:mod:`.kernel_numba` for the linear model);
the loop stays in Python, where it and the steppers' bookkeeping cost ~60 us a step beside the
~80 us of the compiled Newton solve (paper case, 200 cells; docs/performance.md, "One engine").
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field

import numpy as np

from ..grid import RadialGrid
from ..parameters import Numerics, Parameters
from .guards import CRAWL_WINDOW, below_dt_min, crawling, gave_up, over_step_budget, over_wall_time

EVENT_TIME_TOL = 1.0e-4  # [s] breakthrough located to within this


@dataclass
class State:
    """The state of a run at time ``t`` (SI units); arrays over the cells (``u`` the nodes)."""

    t: float
    P: float
    p: np.ndarray
    u: np.ndarray
    S: np.ndarray
    eps: np.ndarray
    V_w_produced: float = 0.0  # [m^3]
    V_o_produced: float = 0.0  # [m^3]
    V_w_stored: float = 0.0  # water gained by the pack, as its water equation counts it [m^3]
    V_o_system: float = 0.0  # oil that flowed back into the injection system and stays there [m^3]


@dataclass(kw_only=True)
class LoopRecord:
    """What the controller itself records of every model's run: the scalar series of every
    accepted step, the breakthrough event, the counters, the validity extremes and the times."""

    series_t: list = field(default_factory=list)
    series_P: list = field(default_factory=list)
    series_hoop: list = field(default_factory=list)
    series_dt: list = field(default_factory=list)
    breakthrough_time: float = math.nan
    steps: int = 0
    rejected_steps: int = 0
    coupling_iterations: int = 0
    newton_iterations: int = 0
    min_phi_eff: float = math.inf
    min_phi_eff_where: tuple = (math.nan, math.nan)  # (t [s], r [m])
    max_abs_strain: float = 0.0
    max_abs_strain_where: tuple = (math.nan, math.nan)
    wall_time: float = 0.0  # of the run [s]
    kernel_load_s: float = 0.0  # compiling or loading the compiled kernel, before the run [s]

    def record_series(self, st: State, hoop: float, dt: float) -> None:
        """The scalar series of every accepted step."""
        self.series_t.append(st.t)
        self.series_P.append(st.P)
        self.series_hoop.append(hoop)
        self.series_dt.append(dt)


@dataclass(kw_only=True)
class RunRecord(LoopRecord):
    """Everything the radial models' run records; turned into a Dataset by
    :mod:`photoporo.results.dataset`."""

    params: Parameters
    numerics: Numerics
    grid: RadialGrid
    out_t: list = field(default_factory=list)
    out_P: list = field(default_factory=list)
    out_p: list = field(default_factory=list)
    out_u: list = field(default_factory=list)
    out_S: list = field(default_factory=list)
    out_Vwp: list = field(default_factory=list)
    out_Vop: list = field(default_factory=list)
    out_Vst: list = field(default_factory=list)
    out_Vos: list = field(default_factory=list)

    def record_output(self, st: State) -> None:
        """The fields at an output time."""
        self.out_t.append(st.t)
        self.out_P.append(st.P)
        self.out_p.append(st.p.copy())
        self.out_u.append(st.u.copy())
        self.out_S.append(st.S.copy())
        self.out_Vwp.append(st.V_w_produced)
        self.out_Vop.append(st.V_o_produced)
        self.out_Vst.append(st.V_w_stored)
        self.out_Vos.append(st.V_o_system)


class StepRejected(Exception):
    """A step that failed or broke the step control; retried with ``factor`` times the step."""

    def __init__(self, reason: str, residual: float, factor: float = 0.5) -> None:
        super().__init__(reason)
        self.reason = reason
        self.residual = residual
        self.factor = factor


class Stepper:
    """One model's step, driven by :func:`run`. Subclasses implement :meth:`step` and
    :meth:`hoop_at_port`; the other methods have defaults for the radial models' state.

    ``step(st, dt, sign)`` returns ``(new_state, new_sign, coupling_iterations,
    newton_iterations, splitting_error)``; ``sign`` holds the last flux directions at the faces
    (the split's upwind guess; a stepper that needs none returns ``new_sign = None`` and gets
    ``sign = None``).
    """

    kernel_load_s = 0.0  # [s] spent compiling or loading compiled kernels before the run

    def step(self, st, dt: float, sign):  # pragma: no cover - interface
        raise NotImplementedError

    def hoop_at_port(self, st) -> float:  # pragma: no cover - interface
        raise NotImplementedError

    def initial_state(self, sim):
        """The state at t = 0 (the paper's: at rest, S_w = S_wi)."""
        return initial_state(sim.params, sim.grid.cells)

    def initial_sign(self, sim):
        """The upwind guess of the first step (None: the stepper needs none)."""
        return None

    def new_record(self, sim):
        """The record the run fills."""
        return RunRecord(params=sim.params, numerics=sim.num, grid=sim.grid,
                         kernel_load_s=self.kernel_load_s)

    def outlet_saturation(self, st) -> float:
        """The water saturation whose passing S_wc is the breakthrough: the last cell's."""
        return float(st.S[-1])

    def record_output(self, rec, st) -> None:
        """Record the state at an output time."""
        rec.record_output(st)

    def record_series(self, rec, st, dt: float) -> None:
        """Record the scalar series of an accepted step."""
        rec.record_series(st, self.hoop_at_port(st), dt)

    def check_validity(self, rec, st) -> None:
        """Track the model's range after an accepted step; raise to stop the run."""

    def finish(self, rec) -> None:
        """Complete the record after the last step (e.g. validity at the port and wall nodes)."""


def initial_state(params: Parameters, cells: int) -> State:
    """The paper's initial state: at rest, p = u = 0, S_w = S_wi."""
    N = cells
    return State(t=0.0, P=0.0, p=np.zeros(N), u=np.zeros(N + 1), S=np.full(N, params.S_wi),
                 eps=np.zeros(N))


def run(sim, stepper: Stepper, progress=None) -> RunRecord:
    """Run ``sim``'s case to t_end with ``stepper``; ``progress(t)`` after every step.

    ``sim`` holds the case: ``params``, the resolved ``num``, ``grid`` and ``P_floor`` (the
    smallest injection pressure the relative P_inj control resolves [Pa]); ``sim.prev`` is
    kept as the state before the current one (the steppers' Newton guess extrapolates from it).
    States need ``t``, ``P`` (the injection pressure) and ``S`` (the water saturation).
    """
    num, prm = sim.num, sim.params
    wall0 = _time.perf_counter()
    rec = stepper.new_record(sim)
    sim.prev = None
    st = stepper.initial_state(sim)
    out_times = num.times()
    stepper.record_output(rec, st)
    stepper.record_series(rec, st, 0.0)
    sign = stepper.initial_sign(sim)
    dt_prop = num.dt_initial  # proposed step [s]
    P_max_seen = 0.0
    k_out = 1
    broke = prm.S_wi > prm.S_wc  # water mobile from the start: no breakthrough event
    last_residual = math.nan
    t_end = float(out_times[-1])
    t_window = 0.0  # time at the start of the current crawl window

    def give_up(msg: str):
        return gave_up(msg, num, st.t, rec.steps, last_residual, rec.max_abs_strain,
                       rec.min_phi_eff)

    while k_out < len(out_times):
        t_target = out_times[k_out]
        dt_prop = min(dt_prop, num.dt_max)
        remaining = t_target - st.t
        landing = dt_prop >= remaining or remaining - dt_prop < 1e-3 * dt_prop
        dt = remaining if landing else dt_prop
        if dt < num.dt_min:
            raise give_up(below_dt_min(dt, num))
        if rec.steps + rec.rejected_steps >= num.max_steps:
            raise give_up(over_step_budget(num))
        if num.max_wall_s is not None and _time.perf_counter() - wall0 > num.max_wall_s:
            raise give_up(over_wall_time(num))
        try:
            new, new_sign, k_it, n_newton, split = stepper.step(st, dt, sign)
            # step-size control
            dS = float(np.abs(new.S - st.S).max())
            P_floor = max(1e-3 * P_max_seen, sim.P_floor)
            # the first step may jump from rest (with c_sys = 0 the port pressure jumps at
            # t = 0+ whatever the step): only later steps control P_inj's change
            dP = 0.0 if rec.steps == 0 else abs(new.P - st.P) / max(
                abs(new.P), abs(st.P), P_floor)
            ratio = max(dS / num.dS_max, dP / num.dP_rel_max, split / num.coupling_tol)
            if ratio > 2.0:
                raise StepRejected("step-size control", ratio, max(0.1, 0.8 / ratio))
            s1 = stepper.outlet_saturation(new)
            if not broke and s1 > prm.S_wc:
                if dt > EVENT_TIME_TOL:
                    raise StepRejected("locating breakthrough", ratio, 0.5)
                s0 = stepper.outlet_saturation(st)
                frac = (prm.S_wc - s0) / (s1 - s0) if s1 > s0 else 1.0
                rec.breakthrough_time = st.t + frac * dt
                broke = True
        except StepRejected as rej:
            rec.rejected_steps += 1
            last_residual = rej.residual
            dt_prop = dt * rej.factor
            continue
        # accept
        rec.steps += 1
        rec.coupling_iterations += k_it
        rec.newton_iterations += n_newton
        if new_sign is not None:
            sign = np.where(new_sign == 0, sign, new_sign)
        sim.prev = st
        st = new
        if landing:
            st.t = float(t_target)
        P_max_seen = max(P_max_seen, abs(st.P))
        stepper.check_validity(rec, st)
        if rec.steps % CRAWL_WINDOW == 0:
            floor = (t_end - st.t) / num.max_steps
            if st.t - t_window < CRAWL_WINDOW * floor:
                raise give_up(crawling((st.t - t_window) / CRAWL_WINDOW, floor))
            t_window = st.t
        stepper.record_series(rec, st, dt)
        if progress is not None:
            progress(st.t)
        if landing:
            stepper.record_output(rec, st)
            k_out += 1
        growth = num.dt_growth if ratio <= 0 else min(num.dt_growth, 0.9 / ratio)
        next_dt = dt * growth
        if landing and ratio <= 1.0:
            next_dt = max(next_dt, dt_prop)  # a short landing step does not reset dt
        dt_prop = next_dt
    stepper.finish(rec)
    rec.wall_time = _time.perf_counter() - wall0
    return rec
