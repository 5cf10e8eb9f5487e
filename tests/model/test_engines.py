"""engine="numba" (compiled step loop) against engine="numpy" (the reference time loop).

The compiled loop is a transcription of the numpy one: same equations, step control, landing,
events and guards. The two differ only in round-off (loop sums instead of numpy's pairwise
sums, the LU written out instead of LAPACK's), so they must take exactly the same steps and
give the same fields. Measured: fields agree to ~4e-13 relative on the paper case. Asserted:
identical step, rejection and Newton counts and fields to 1e-10 relative (round-off growing
over ~1,500 steps of a stiff problem stays far below; a wrong term anywhere gives >= 1e-6).
"""

from __future__ import annotations

import numpy as np
import pytest

from photoporo import Numerics, Parameters
from photoporo.model.time_loop import Simulator

ML_MIN = 1e-6 / 60.0
FIELDS = ("out_t", "out_P", "out_p", "out_u", "out_S", "out_Vst", "out_Vwp", "out_Vop",
          "out_Vos", "series_t", "series_P", "series_hoop", "series_dt")


def _both(params: Parameters, **numerics):
    return [Simulator(params, Numerics(engine=e, **numerics)).run() for e in ("numpy", "numba")]


def _assert_same(a, b, tol=1e-10):
    assert (a.steps, a.rejected_steps, a.newton_iterations) == (
        b.steps, b.rejected_steps, b.newton_iterations)
    for name in FIELDS:
        x, y = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
        assert x.shape == y.shape, name
        scale = max(float(np.max(np.abs(x))), 1e-300)
        assert np.max(np.abs(x - y)) <= tol * scale, (name, np.max(np.abs(x - y)) / scale)
    for name in ("breakthrough_time", "min_phi_eff", "max_abs_strain"):
        x, y = getattr(a, name), getattr(b, name)
        assert (np.isnan(x) and np.isnan(y)) or abs(x - y) <= tol * abs(x), name
    assert a.min_phi_eff_where == pytest.approx(b.min_phi_eff_where, rel=tol)
    assert a.max_abs_strain_where == pytest.approx(b.max_abs_strain_where, rel=tol)


def test_engines_agree_on_the_paper_case():
    a, b = _both(Parameters.paper())
    _assert_same(a, b)
    assert b.out_t[-1] == Numerics().t_end and np.isfinite(b.breakthrough_time)
    assert b.steps > 1000


def test_engines_agree_on_another_oil_rate_and_stiffness():
    """30 kcSt oil, 60 mL/min, a 5x stiffer pack: another front speed and pressure scale."""
    prm = Parameters.paper(eta_o=29.13, Q=60 * ML_MIN, K=1.0e6)
    a, b = _both(prm, t_end=8.0)
    _assert_same(a, b)
    assert np.isfinite(b.breakthrough_time)


@pytest.mark.parametrize(("changes", "options"), [
    (dict(S_wi=0.15), dict(injection_mobility="cell", water_storage="conservative")),
    (dict(S_wi=0.05, c_sys=0.0), dict(dS_max=0.1, dP_rel_max=0.02, dt_growth=2.0)),
])
def test_engines_agree_on_the_other_options(changes, options):
    """The 'cell' injection mobility, the conservative storage, a compressionless system,
    asymmetric Corey curves and other step-control settings, on a short coarse run.

    (With the 'cell' mobility and an immobile initial water, S_wi < S_wc, the port sees the
    oil's mobility and the steps collapse to ~1e-5 s at t ~ 0.32 s; there the two engines'
    round-off, 1e-15 relative, grows until the step sequences part after ~190 steps. That case
    is left out: it tests round-off amplification, not the transcription.)
    """
    prm = Parameters.paper(S_wc=0.1, S_ro=0.3, a_w=3.0, a_o=2.5, **changes)
    a, b = _both(prm, cells=60, t_end=1.0, **options)
    _assert_same(a, b)


def test_without_numba_the_numba_engine_falls_back_to_numpy(monkeypatch):
    """If the compiled engine cannot be imported, one RuntimeWarning and the numpy loop."""
    import sys

    from photoporo.model import time_loop

    monkeypatch.setitem(sys.modules, "photoporo.model.engine_numba", None)
    monkeypatch.setattr(time_loop, "_NUMBA_MISSING_WARNED", False)
    prm = Parameters.paper()
    with pytest.warns(RuntimeWarning, match="numba is unavailable") as record:
        a = Simulator(prm, Numerics(engine="numba", cells=40, t_end=0.2)).run()
        Simulator(prm, Numerics(engine="numba", cells=40, t_end=0.2)).run()
    assert len([w for w in record if "numba" in str(w.message)]) == 1
    b = Simulator(prm, Numerics(engine="numpy", cells=40, t_end=0.2)).run()
    assert a.steps == b.steps and np.array_equal(np.array(a.out_p), np.array(b.out_p))


def test_a_subclass_with_its_own_step_runs_the_python_loop():
    """The Python loop is the generic driver: a model that overrides a step method is never
    replaced by the compiled linear loop, whatever Numerics.engine says."""
    calls = []

    class Other(Simulator):
        def step_implicit(self, st, dt, sign):
            calls.append(dt)
            return super().step_implicit(st, dt, sign)

    rec = Other(Parameters.paper(), Numerics(engine="numba", cells=20, t_end=0.05)).run()
    assert len(calls) == rec.steps + rec.rejected_steps > 0
