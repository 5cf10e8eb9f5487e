"""The default step limit dt_max = None: a fraction of the case's injection time V_pore / Q.

It replaces a fixed 0.05 s, which bound the slow (low-Q) runs of the Fig. 9b sweep to many more
steps than the fast ones. The test runs a reduced Fig. 9b sweep (two oils x three rates over
5-220 mL/min, 60 cells as in ``phase-diagram model``) both ways and asserts that the Fig. 9b
quantity sigma'_t,max / K, its power-law fit A q~^B, and the breakthrough time at the paper's
rates (Q >= 33 mL/min, where 0.05 s did not bind) move by less than 0.2 %. Measured on the full
24-case sweep with dS_max = 0.03: sigma'_t,max 0.008 %, A 0.0006 %, B 0.004 %, breakthrough
<= 0.024 % from 15 mL/min up but 0.46 % at 5 mL/min, where the fixed 0.05 s had resolved time
20 times finer than at the paper's rate (1.2 % with the former dS_max = 0.05; see
docs/sweeps.md: against a time-converged run the saturation control dS_max, not dt_max, sets
the accuracy at every rate).
"""

import math
import warnings

import numpy as np
import pytest

from photoporo import phase as pdg
from photoporo import sweeps as sw
from photoporo.parameters import DT_MAX_FRACTION, ML_PER_MIN, Numerics, Parameters


def test_resolved_dt_max_is_the_fraction_of_the_injection_time():
    p = Parameters.paper()
    pore = math.pi * (p.R**2 - p.r0**2) * p.h * p.phi  # [m^3]
    assert DT_MAX_FRACTION == 1 / 80
    got = Numerics().resolved(p).dt_max
    assert got == pytest.approx(pore / p.Q / 80, rel=1e-14)
    assert 0.05 < got < 0.051  # about the former fixed default at Table 1's rate
    assert Numerics(dt_max=0.01).resolved(p).dt_max == 0.01  # explicit values stay
    fast = Numerics().resolved(p.replace(Q=1e-3))  # 60 L/min: dt_initial lowered to dt_max
    assert fast.dt_max == pytest.approx(pore / 1e-3 / 80, rel=1e-14) and fast.dt_max < 1e-4
    assert fast.dt_initial == fast.dt_max
    assert Numerics(dt_initial=1.0).resolved(p).dt_initial == got  # never above dt_max
    assert Numerics().dt_max is None and Numerics().resolved(p).resolved(p).dt_max == got
    with pytest.raises(ValueError, match=r"dt_initial = 1 s is out of range; valid range is "
                                         r"\[dt_min, dt_max\] = \[1e-10, 0.05\] s"):
        Numerics(dt_initial=1.0, dt_max=0.05)


def test_fig9b_quantity_and_breakthrough_do_not_move():
    cases = pdg.model_cases(q_points=3, eta_o_Pa_s=(29.13, 291.3))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        new = sw.sweep(Parameters.paper(), cases, numerics=Numerics(cells=60), workers=1,
                       quiet=True)
        old = sw.sweep(Parameters.paper(), cases, numerics=Numerics(cells=60, dt_max=0.05),
                       workers=1, quiet=True)
    assert (new["status"] == "ok").all() and (old["status"] == "ok").all()
    assert new["steps"].sum() < 0.9 * old["steps"].sum()  # the point of the change
    np.testing.assert_allclose(new["sigma_tilde_t_max"], old["sigma_tilde_t_max"], rtol=2e-3)
    fit_new = pdg.analyse_hoop_stress(new).fit
    fit_old = pdg.analyse_hoop_stress(old).fit
    assert fit_new.A == pytest.approx(fit_old.A, rel=2e-3)
    assert fit_new.B == pytest.approx(fit_old.B, rel=2e-3)
    paper_rates = new["Q"] >= 30 * ML_PER_MIN
    assert paper_rates.sum() == 4
    np.testing.assert_allclose(new.loc[paper_rates, "breakthrough_time_s"],
                               old.loc[paper_rates, "breakthrough_time_s"], rtol=2e-3)
