"""engine="numba" (the compiled Newton solve) against engine="numpy" (the numpy reference).

Both engines run under the one step controller (:mod:`photoporo.model.controller`) and differ
only in the Newton solve of each step: the same residual and Jacobian, written as loops (numba)
or vectorised (numpy), and two different linear solvers of the same matrix, block Thomas with
pivoting inside the 3 x 3 blocks against LAPACK's banded LU with partial pivoting.

What must be equal, exactly: the counts of accepted and rejected steps and of Newton iterations,
and the output times (steps land exactly on them). A count could only differ if a step's
control ratio fell within round-off of its threshold (2.0), which has probability ~1e-12 a step.

What can only agree to a tolerance, and which one. Both linear solvers and both residual
evaluations are backward stable: what each computes is the exact answer for data perturbed by a
few units of round-off, |delta| <= c eps relative (Higham, *Accuracy and Stability of Numerical
Algorithms*, 2nd ed., chs. 3 and 9: c = gamma_n / eps ~ n, n = 9 the terms of a banded row).
So the two engines can differ by at most what such a perturbation of the data does to the run.
That sensitivity is the run's condition number, and it is measured, not guessed: the numpy run
is repeated with every physical parameter perturbed by delta = 1e-12 relative (random signs),
and s = (field change / field scale) / delta. (The normwise condition numbers of the Newton
matrices, 1e8-6e10 on the paper case, bound the same thing but are 4-6 orders too pessimistic:
the round-off does not excite their worst directions.) The tolerance is then

    tol = C s eps,  C = 2 engines x 9 terms a row x 4 Newton iterations a step = 72,

for each field and for the step sizes (which follow the fields through dt 0.9/ratio). Measured:
the engines differ by 8-16 s eps on both cases below (the paper case: fields ~3e-13, steps
~2e-12; the stiff thin-oil case: steps ~7e-10, where the old fixed 1e-10 failed), so the margin
is 4-9x; one wrong term of relative size 1e-6 is 1e6 times the perturbation and fails at once.
"""

from __future__ import annotations

import numpy as np
import pytest

from photoporo import Numerics, Parameters
from photoporo.model.time_loop import Simulator

ML_MIN = 1e-6 / 60.0
FIELDS = ("out_P", "out_p", "out_u", "out_S", "out_Vst", "out_Vwp", "out_Vop", "out_Vos",
          "series_t", "series_P", "series_hoop", "series_dt")
EPS = np.finfo(float).eps
DELTA = 1.0e-12  # relative perturbation of the parameters that measures the sensitivity
C_ROUNDOFF = 72.0  # see the module docstring


def _both(params: Parameters, **numerics):
    return [Simulator(params, Numerics(engine=e, **numerics)).run() for e in ("numpy", "numba")]


def _sensitivity(params: Parameters, rec, **numerics) -> dict:
    """s of the module docstring for each field: the numpy run with perturbed parameters."""
    rng = np.random.default_rng(20261219)
    names = ("K", "nu", "M", "b", "phi", "k0", "eta_o", "eta_w", "Q", "c_sys", "V_sys", "h")
    changes = {n: getattr(params, n) * (1.0 + DELTA * rng.choice([-1.0, 1.0])) for n in names}
    other = Simulator(params.replace(**changes), Numerics(engine="numpy", **numerics)).run()
    assert (other.steps, other.rejected_steps) == (rec.steps, rec.rejected_steps)
    return {name: _relative_difference(rec, other, name) / DELTA for name in FIELDS}


def _relative_difference(a, b, name: str) -> float:
    x, y = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
    assert x.shape == y.shape, name
    return float(np.max(np.abs(x - y))) / max(float(np.max(np.abs(x))), 1e-300)


def _assert_same(params: Parameters, a, b, **numerics) -> None:
    """Assert the module docstring's equalities and tolerances."""
    assert (a.steps, a.rejected_steps, a.newton_iterations) == (
        b.steps, b.rejected_steps, b.newton_iterations)
    assert a.out_t == b.out_t
    s = _sensitivity(params, a, **numerics)
    for name in FIELDS:
        tol = C_ROUNDOFF * s[name] * EPS
        assert tol < 1e-6, name  # else round-off could hide a wrong term
        assert _relative_difference(a, b, name) <= tol, (name, _relative_difference(a, b, name),
                                                         tol)
    tol = C_ROUNDOFF * max(s.values()) * EPS
    for name in ("breakthrough_time", "min_phi_eff", "max_abs_strain"):
        x, y = getattr(a, name), getattr(b, name)
        assert (np.isnan(x) and np.isnan(y)) or abs(x - y) <= tol * abs(x), name
    assert a.min_phi_eff_where == pytest.approx(b.min_phi_eff_where, rel=tol)
    assert a.max_abs_strain_where == pytest.approx(b.max_abs_strain_where, rel=tol)


def test_engines_agree_on_the_paper_case():
    a, b = _both(Parameters.paper())
    _assert_same(Parameters.paper(), a, b)
    assert b.out_t[-1] == Numerics().t_end and np.isfinite(b.breakthrough_time)
    assert b.steps > 1000


def test_engines_agree_on_another_oil_rate_and_stiffness():
    """30 kcSt oil, 60 mL/min, a 5x stiffer pack: another front speed and pressure scale."""
    prm = Parameters.paper(eta_o=29.13, Q=60 * ML_MIN, K=1.0e6)
    a, b = _both(prm, t_end=8.0)
    _assert_same(prm, a, b, t_end=8.0)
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
    is left out: it tests round-off amplification, not the equations.)
    """
    prm = Parameters.paper(S_wc=0.1, S_ro=0.3, a_w=3.0, a_o=2.5, **changes)
    a, b = _both(prm, cells=60, t_end=1.0, **options)
    _assert_same(prm, a, b, cells=60, t_end=1.0, **options)


def test_the_tolerance_tells_a_wrong_term_from_round_off(monkeypatch):
    """The bound of the module docstring is far below what one wrong term does: the numba
    engine with the Biot coefficient of its storage term off by 1e-6 relative fails it."""
    from photoporo.model import engine_numba
    from photoporo.model import kernel_numba as kn

    prm = Parameters.paper()
    a, _ = _both(prm, cells=60, t_end=1.0)
    constants = engine_numba.constants

    def wrong(ref):
        c = constants(ref)
        c[kn.C_B] *= 1.0 + 1e-6
        return c

    monkeypatch.setattr(engine_numba, "constants", wrong)
    b = Simulator(prm, Numerics(engine="numba", cells=60, t_end=1.0)).run()
    with pytest.raises(AssertionError):
        _assert_same(prm, a, b, cells=60, t_end=1.0)


def test_without_numba_the_numba_engine_falls_back_to_numpy(monkeypatch):
    """If the compiled engine cannot be imported, one RuntimeWarning and the numpy solve."""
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


def test_one_controller_drives_every_model():
    """The engine is only the Newton backend of the implicit stepper; the split and finite
    strain have their own steppers; all run under controller.run."""
    from photoporo.model.coupled import CoupledNewton
    from photoporo.model.engine_numba import NumbaNewton
    from photoporo.model.finite_strain_step import FiniteStrainStepper
    from photoporo.model.linear_steps import ImplicitStep, SplitStep

    prm = Parameters.paper()
    sim = Simulator(prm, Numerics(engine="numba", cells=20))
    assert isinstance(sim.stepper, ImplicitStep) and isinstance(sim.stepper.newton, NumbaNewton)
    sim = Simulator(prm, Numerics(engine="numpy", cells=20))
    assert isinstance(sim.stepper, ImplicitStep) and isinstance(sim.stepper.newton, CoupledNewton)
    assert isinstance(Simulator(prm, Numerics(coupling="sequential", cells=20)).stepper, SplitStep)
    fs = Simulator(prm, Numerics(mechanics="finite-strain", cells=20)).stepper
    assert isinstance(fs, FiniteStrainStepper)
