"""photoporo.checks.plausibility: warnings before a run for cases far outside the experiments.

The expected numbers are computed by hand from the parameters (e.g. 100 m^3/s = 100 * 6e7
mL/min = 6e9 mL/min), and the envelope of the groups from the paper's stated ranges.
"""

import math
import warnings

import pytest

from photoporo import Numerics, Parameters, PlausibilityWarning, plausibility, simulate
from photoporo.checks.plausibility import (
    drained_injection_pressure,
    expected_port_strain,
    experiment_envelope,
    groups,
)
from photoporo.model.errors import ModelValidityError


def test_the_paper_case_and_the_experiments_range_are_plausible():
    assert plausibility(Parameters.paper()) == []
    for eta_o in (29.13, 97.1, 291.3):
        for q in ("5 mL/min", "220 mL/min", "2 mL/min"):  # the calibration run's 2 mL/min
            assert plausibility(Parameters.paper(Q=q, eta_o=eta_o)) == [], (eta_o, q)


def test_q_100_meant_as_ml_min():
    msgs = plausibility(Parameters.paper(Q=100))
    assert msgs[0] == ("Q = 100 m^3/s is 6e+09 mL/min, far above any granular-pack experiment "
                       "(0.05 to 2.2e+04 mL/min; the paper: 100 mL/min); did you mean "
                       "100 mL/min = 1.667e-06 m^3/s?")
    assert "q~ = 5.871e+08" in msgs[1]  # 9.785 * 6e7
    assert all("\n" not in m for m in msgs)


def test_k_200_meant_as_kpa():
    msgs = plausibility(Parameters.paper(K=200))
    assert msgs[0].startswith("K = 200 Pa is 0.2 kPa, far below any granular-pack experiment")
    assert msgs[0].endswith("did you mean 200 kPa = 2e+05 Pa?")
    # drained water pressure 3572 Pa against K = 200 Pa; hoop strain P_d / (2 G), G = 42.86 Pa
    pd_ = 1e-3 * (100e-6 / 60) / (2 * math.pi * 1e-10 * 1.92e-3) * math.log(53 / 4)
    G = 1.5 * 200 * (1 - 0.8) / 1.4
    assert f"P_d / K = {pd_ / 200:.4g}" in msgs[1]
    assert f"expected strain at the port >= {pd_ / (2 * G):.4g}" in msgs[1]


@pytest.mark.parametrize(("changes", "suggestion"), [
    ({"M": 1490}, "did you mean 1490 kPa = 1.49e+06 Pa?"),
    ({"eta_o": 300000}, "did you mean 3e+05 mPa s = 300 Pa s?"),
    ({"V_sys": 30}, "did you mean 30 mL = 3e-05 m^3?"),
    ({"R": 53, "r0": 4}, "did you mean 53 mm = 0.053 m?"),
    ({"h": 1.92, "R": 53, "r0": 4}, "did you mean 1.92 mm = 0.00192 m?"),
    ({"c_sys": 6e-5}, "did you mean 6e-05 1/kPa = 6e-08 1/Pa?"),
    ({"k0": 100}, "did you mean 100 um^2 = 1e-10 m^2?"),
])
def test_likely_unit_mistakes_are_named(changes, suggestion):
    msgs = plausibility(Parameters.paper(**changes))
    assert any(m.endswith(suggestion) for m in msgs), msgs


def test_groups_by_hand():
    p = Parameters.paper()
    pd_ = 1e-3 * (100e-6 / 60) / (2 * math.pi * 1e-10 * 1.92e-3) * math.log(53 / 4)
    assert drained_injection_pressure(p) == pytest.approx(pd_, rel=1e-12)
    G = 1.5 * 200e3 * (1 - 0.8) / 1.4
    assert expected_port_strain(p) == pytest.approx(pd_ / (2 * G), rel=1e-12)
    t_fill = math.pi * (0.053**2 - 0.004**2) * 1.92e-3 * 0.4 / (100e-6 / 60)
    g = groups(p)
    assert g["T_pe / t_fill"] == pytest.approx(p.T_pe / t_fill, rel=1e-12)
    assert g["q~"] == pytest.approx(p.q_tilde, rel=1e-15)
    env = experiment_envelope()
    # q~ over 5-220 mL/min x 29.13-291.3 Pa s: the paper's range (reproduction.md: 0.049-21.5)
    q1 = 29.13 * 5e-6 / 60 / (2 * math.pi * 1e-10 * 1.49e6 * 0.053)
    assert env["q~"][0] == pytest.approx(q1, rel=1e-12)
    assert env["q~"][1] == pytest.approx(q1 * 10 * 44, rel=1e-12)


def test_simulate_warns_before_running_and_the_paper_case_does_not():
    # the warning comes before the run, which then stops at once: the model left its range
    with pytest.warns(PlausibilityWarning, match="did you mean 100 mL/min"), \
            pytest.raises(ModelValidityError, match="left its range by a wide margin"):
        simulate(Parameters.paper(Q=100), Numerics(cells=8, t_end=1e-4, dt_initial=1e-5,
                                                   output_interval=1e-4))
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        simulate(Parameters.paper(), Numerics(cells=8, t_end=0.01, output_interval=0.01))
