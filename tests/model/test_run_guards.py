"""Runs that cannot finish give up quickly with one line (issue 12 s. 1, issue 13 s. 1).

Crawl guards (ConvergenceError): a step budget ``max_steps``, a wall-time budget
``max_wall_s``, and a crawl floor: every CRAWL_WINDOW accepted steps, the mean step must be at
least (t_end - t) / max_steps, or the run could not reach t_end within its budget at that pace.
Range guards (ModelValidityError): a strain magnitude above ``strain_limit`` (5) or a Biot
pore volume below ``pore_volume_limit`` (-2) stops the run: far outside the linear small-strain
model (the paper case itself reaches a strain of 0.78 and a pore volume of -0.26 at the
drained wall and must run to the end, which test_engines.py checks for both engines).
"""

from __future__ import annotations

import time

import pytest

from photoporo import ConvergenceError, ModelValidityError, Numerics, Parameters
from photoporo.model.time_loop import Simulator

ENGINES = ["numpy", "numba"]


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("K", [200.0, 2.0])
def test_a_kpa_for_pa_modulus_stops_at_once(engine, K):
    """K = 200 Pa (meant as kPa) and K = 2 Pa used to crawl for minutes (26,916 steps in 60 s);
    the pore volume passes -2 (or the strain 5) within the first few hundred steps."""
    t0 = time.process_time()
    with pytest.raises(ModelValidityError, match="left its range by a wide margin") as exc:
        Simulator(Parameters.paper(K=K), Numerics(engine=engine)).run()
    assert time.process_time() - t0 < 30.0
    assert "\n" not in str(exc.value) and "step" in str(exc.value)


def test_the_sequential_split_with_an_impossible_tolerance_gives_up_crawling():
    """coupling_tol = 1e-12 forces steps of ~5e-7 s (the split's error is O(dt)), which would
    take ~1e7 steps to t_end = 6 s: the crawl floor (6 s / 1e6 = 6e-6 s) stops it after the
    first window of 500 steps, naming the likely cause."""
    num = Numerics(coupling="sequential", coupling_tol=1e-12)
    with pytest.raises(ConvergenceError, match="crawling") as exc:
        Simulator(Parameters.paper(), num).run()
    msg = str(exc.value)
    assert "coupling_tol" in msg and "\n" not in msg
    assert exc.value.step == 500 and 0 < exc.value.time < 0.01


@pytest.mark.parametrize("engine", ENGINES)
def test_step_budget(engine):
    with pytest.raises(ConvergenceError, match="max_steps = 40") as exc:
        Simulator(Parameters.paper(), Numerics(engine=engine, max_steps=40)).run()
    assert exc.value.step + 0 <= 40 and exc.value.time > 0


@pytest.mark.parametrize("engine", ENGINES)
def test_wall_time_budget(engine):
    num = Numerics(engine=engine, max_wall_s=1e-3, t_end=50.0)
    with pytest.raises(ConvergenceError, match="max_wall_s"):
        Simulator(Parameters.paper(), num).run()


@pytest.mark.parametrize("engine", ENGINES)
def test_pore_volume_limit(engine):
    """The paper case's pore volume reaches -0.26 at the drained wall: a limit of -0.1 stops
    it, with the pore volume and the place named."""
    num = Numerics(engine=engine, pore_volume_limit=-0.1)
    with pytest.raises(ModelValidityError, match="pore_volume_limit = -0.1") as exc:
        Simulator(Parameters.paper(), num).run()
    assert "r = 0.05" in str(exc.value)  # the last cell, at the drained wall R = 0.053 m


def test_range_limits_are_validated():
    with pytest.raises(ValueError, match="pore_volume_limit"):
        Numerics(pore_volume_limit=0.5)
    with pytest.raises(ValueError, match="max_steps"):
        Numerics(max_steps=0)
    with pytest.raises(ValueError, match="max_wall_s"):
        Numerics(max_wall_s=-1.0)
    with pytest.raises(ValueError, match="engine"):
        Numerics(engine="fortran")


def test_an_end_time_below_the_smallest_step_is_an_input_error():
    """--t-end 1e-13 used to exit 0 with no step and a summary of zeros."""
    with pytest.raises(ValueError, match=r"t_end = 1e-13 s is out of range"):
        Numerics(t_end=1e-13)
