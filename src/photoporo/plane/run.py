"""A short time loop for the plane stepper, with the radial loop's rules (to be replaced by
the shared step controller, ``model/controller.py``, at merge).

The rules of :meth:`photoporo.model.time_loop.Simulator.run`: the step aims at dS_max and
dP_rel_max (and the splitting error at coupling_tol) and is rejected above twice that; steps
land on the output times; the breakthrough (largest S_w of the wall ring above S_wc) is
located as an event to within EVENT_TIME_TOL; the dt_min, max_steps, max_wall_s and crawl
guards give up with the same one-line messages (:func:`photoporo.model.guards.gave_up`).
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..model.guards import CRAWL_WINDOW, gave_up
from ..model.time_loop import EVENT_TIME_TOL
from ..parameters import Numerics, Parameters
from .stepper import PlaneState, PlaneStepper, StepRejected


@dataclass
class PlaneRecord:
    """What the loop records (outputs at the output times, series at every step)."""

    params: Parameters
    numerics: Numerics
    stepper: PlaneStepper
    outputs: list[PlaneState] = field(default_factory=list)
    series_t: list = field(default_factory=list)
    series_P: list = field(default_factory=list)
    series_hoop: list = field(default_factory=list)
    series_dt: list = field(default_factory=list)
    series_S_out: list = field(default_factory=list)
    breakthrough_time: float = math.nan
    steps: int = 0
    rejected_steps: int = 0
    newton_iterations: int = 0
    wall_time: float = 0.0
    d_decreased: bool = False  # set if the damage ever decreased in a cell (it must not)


def run_plane(params: Parameters, numerics: Numerics,
              progress: Callable[[float], None] | None = None,
              stepper: PlaneStepper | None = None) -> PlaneRecord:
    """Run the plane model to t_end with the radial loop's step control."""
    num = numerics.resolved(params)
    stp = stepper or PlaneStepper(params, num)
    wall0 = _time.perf_counter()
    rec = PlaneRecord(params=params, numerics=num, stepper=stp)
    st = stp.initial_state()
    out_times = num.times()
    rec.outputs.append(st)
    _series(rec, stp, st, 0.0)
    dt_prop = num.dt_initial
    P_max_seen = 0.0
    k_out = 1
    broke = params.S_wi > params.S_wc
    last_residual = math.nan
    t_end = float(out_times[-1])
    t_window = 0.0

    def give_up(msg):
        return gave_up(msg, num, st.t, rec.steps, last_residual, 0.0, math.inf)

    while k_out < len(out_times):
        t_target = out_times[k_out]
        dt_prop = min(dt_prop, num.dt_max)
        remaining = t_target - st.t
        landing = dt_prop >= remaining or remaining - dt_prop < 1e-3 * dt_prop
        dt = remaining if landing else dt_prop
        try:
            if dt < num.dt_min:
                raise give_up(f"time step {dt:.3g} s fell below dt_min = {num.dt_min:.3g} s")
            if rec.steps + rec.rejected_steps >= num.max_steps:
                raise give_up(f"passed the step budget max_steps = {num.max_steps}")
            if num.max_wall_s is not None and _time.perf_counter() - wall0 > num.max_wall_s:
                raise give_up(f"passed the wall-time budget max_wall_s = {num.max_wall_s:g} s")
            new = stp.step(st, dt)
            dS = float(np.max(np.abs(new.S - st.S)))
            P_floor = max(1e-3 * P_max_seen, stp.P_floor)
            dP = 0.0 if rec.steps == 0 else abs(new.P - st.P) / max(abs(new.P), abs(st.P),
                                                                    P_floor)
            ratio = max(dS / num.dS_max, dP / num.dP_rel_max, new.split / num.coupling_tol)
            if ratio > 2.0:
                raise StepRejected("step-size control", ratio, max(0.1, 0.8 / ratio))
            s_out = stp.outlet_saturation(new)
            if not broke and s_out > params.S_wc:
                if dt > EVENT_TIME_TOL:
                    raise StepRejected("locating breakthrough", ratio, 0.5)
                s0 = stp.outlet_saturation(st)
                frac = (params.S_wc - s0) / (s_out - s0) if s_out > s0 else 1.0
                rec.breakthrough_time = st.t + frac * dt
                broke = True
        except StepRejected as rej:
            rec.rejected_steps += 1
            last_residual = rej.residual
            dt_prop = dt * rej.factor
            continue
        rec.steps += 1
        rec.newton_iterations += new.newton_iterations
        if np.any(new.d < st.d):
            rec.d_decreased = True
        st = new
        if landing:
            st.t = float(t_target)
        P_max_seen = max(P_max_seen, abs(st.P))
        if rec.steps % CRAWL_WINDOW == 0:
            floor = (t_end - st.t) / num.max_steps
            if st.t - t_window < CRAWL_WINDOW * floor:
                mean = (st.t - t_window) / CRAWL_WINDOW
                raise give_up(f"crawling: the mean step of the last {CRAWL_WINDOW} steps, "
                              f"{mean:.3g} s, is below the floor (t_end - t)/max_steps = "
                              f"{floor:.3g} s")
            t_window = st.t
        _series(rec, stp, st, dt)
        if progress is not None:
            progress(st.t)
        if landing:
            rec.outputs.append(st)
            k_out += 1
        growth = num.dt_growth if ratio <= 0 else min(num.dt_growth, 0.9 / ratio)
        next_dt = dt * growth
        if landing and ratio <= 1.0:
            next_dt = max(next_dt, dt_prop)
        dt_prop = next_dt
    rec.wall_time = _time.perf_counter() - wall0
    return rec


def _series(rec: PlaneRecord, stp: PlaneStepper, st: PlaneState, dt: float) -> None:
    rec.series_t.append(st.t)
    rec.series_P.append(stp.injection_pressure(st))
    rec.series_hoop.append(stp.hoop_at_port(st))
    rec.series_dt.append(dt)
    rec.series_S_out.append(stp.outlet_saturation(st))
