"""The step controller on a toy stepper whose solution is known in closed form.

The toy model has S_w = S_wi + a t in every cell and P_inj = b t, so that

- the breakthrough (S_w > S_wc in the last cell) happens at t* = (S_wc - S_wi) / a exactly;
- once the step control settles, the accepted step is dS_max / a (the saturation limit) or
  dP_rel_max t (the relative pressure limit), whichever is smaller, and never larger than dt_max;
- the outputs land exactly on the output times.

These are properties of the controller alone (no equations are solved), so every assertion
below is exact or bounded by the controller's own stated tolerances.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from photoporo import Numerics, Parameters
from photoporo.model.controller import (
    EVENT_TIME_TOL,
    State,
    Stepper,
    StepRejected,
    run,
)
from photoporo.model.time_loop import Simulator


class Toy(Stepper):
    def __init__(self, sim, a: float, b: float, fail_below: float = -1.0) -> None:
        self.sim, self.a, self.b, self.fail_below = sim, a, b, fail_below
        self.calls = 0

    def _state(self, t: float) -> State:
        N = self.sim.grid.cells
        prm = self.sim.params
        S = np.full(N, prm.S_wi + self.a * t)
        return State(t=t, P=self.b * t, p=np.zeros(N), u=np.zeros(N + 1), S=S, eps=np.zeros(N))

    def step(self, st, dt, sign):
        self.calls += 1
        if dt > self.fail_below >= 0:
            raise StepRejected("toy failure", 1.0, 0.5)
        return self._state(st.t + dt), None, 1, 1, 0.0

    def hoop_at_port(self, st) -> float:
        return 0.0


def _sim(**num) -> Simulator:
    prm = Parameters()
    base = dict(t_end=3.0, output_interval=0.5, dt_max=0.05)
    base.update(num)
    return Simulator(prm, Numerics(cells=8, **base))


def test_breakthrough_event_and_outputs_are_exact():
    sim = _sim()
    prm = sim.params
    a = 0.01  # saturation rate [1/s]
    t_star = 2.0
    prm = dataclasses.replace(prm, S_wi=prm.S_wc - a * t_star)
    sim.params = prm
    toy = Toy(sim, a=a, b=1.0e4)
    rec = run(sim, toy)
    assert abs(rec.breakthrough_time - t_star) <= EVENT_TIME_TOL
    np.testing.assert_array_equal(rec.out_t, sim.num.times())
    # the saturation of every output is the closed form at the output time
    for t, S in zip(rec.out_t, rec.out_S, strict=True):
        np.testing.assert_allclose(S, prm.S_wi + a * t, rtol=0, atol=1e-14)
    # away from the event and the landings, the step is what the limits allow
    dts = np.asarray(rec.series_dt[1:])
    ts = np.asarray(rec.series_t[1:])
    late = (ts > 2.5) & (ts < 2.99)
    expected = np.minimum(sim.num.dS_max / a, sim.num.dP_rel_max * (ts[late] - dts[late]))
    expected = np.minimum(expected, sim.num.dt_max)
    assert np.all(dts[late] <= 2.0 * expected * (1 + 1e-12))
    assert np.all(dts[late] >= 0.2 * expected)


def test_saturation_limit_sets_the_step():
    # a fast saturation rate: dS_max / a is far below dt_max and the pressure limit
    sim = _sim(dt_max=1.0)
    a = 0.5 * sim.num.dS_max / 1.0e-3  # dS_max reached in 2 ms
    prm = dataclasses.replace(sim.params, S_wi=0.0, S_wc=0.0)  # no event: water mobile at t=0
    sim.params = prm
    rec = run(sim, Toy(sim, a=a, b=0.0))
    dts = np.asarray(rec.series_dt[5:-1])
    limit = sim.num.dS_max / a
    # the controller accepts ratio <= 2 and then grows by at most 0.9/ratio: the step settles
    # between 0.9 and 2 times the limit
    landing = np.isin(np.round(np.asarray(rec.series_t[5:-1]), 12), np.round(sim.num.times(), 12))
    assert np.all(dts[~landing] <= 2.0 * limit * (1 + 1e-12))
    assert np.median(dts[~landing]) >= 0.9 * limit


def test_gives_up_below_dt_min_with_one_line():
    sim = _sim(dt_min=1e-6, dt_initial=1e-4)
    toy = Toy(sim, a=0.0, b=0.0, fail_below=0.0)  # every step fails
    with pytest.raises(Exception) as err:
        run(sim, toy)
    msg = str(err.value)
    assert "dt_min" in msg and "\n" not in msg.strip()
    # 1e-4 halved until below 1e-6: 1e-4 / 2^k < 1e-6 first at k = 7, so 7 tries
    assert toy.calls == 7


def test_gives_up_at_the_step_budget():
    sim = _sim(max_steps=20)
    toy = Toy(sim, a=0.0, b=0.0)
    with pytest.raises(Exception) as err:
        run(sim, toy)
    assert "max_steps" in str(err.value)
    assert toy.calls == 20
