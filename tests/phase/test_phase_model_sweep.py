"""The Fig. 9b analysis of a sweep table (synthetic tables with a known law)."""

import numpy as np
import pandas as pd
import pytest

from photoporo import phase as pdg
from photoporo.parameters import Parameters


def _table(rng, law):
    p = Parameters.paper()
    rows = []
    for case in pdg.model_cases(q_points=6):
        q = pdg.q_tilde(case["eta_o"], case["Q"], p.k0, p.M, p.R)
        rows.append({**case, "q_tilde": float(q), "status": "ok",
                     "sigma_tilde_t_max": law(case["eta_o"], case["Q"], q)
                     * float(np.exp(0.01 * rng.standard_normal())),
                     "max_hoop_effective_stress_time_s": 0.3 * case["t_end"]})
    return pd.DataFrame(rows)


def test_model_cases_cover_the_experiments_range():
    cases = pdg.model_cases(q_points=8)
    assert len(cases) == 24
    Q = sorted({c["Q"] for c in cases})
    assert Q[0] == pytest.approx(5 * pdg.ML_PER_MIN) and Q[-1] == pytest.approx(
        220 * pdg.ML_PER_MIN)
    assert sorted({c["eta_o"] for c in cases}) == pytest.approx([29.13, 97.1, 291.3])
    for c in cases:  # t_end = 2.5 (100 mL/min / Q) s
        assert c["t_end"] == pytest.approx(2.5 * 100 * pdg.ML_PER_MIN / c["Q"])
    with pytest.raises(ValueError, match=r"q_points = 1 is out of range"):
        pdg.model_cases(q_points=1)


def test_analysis_recovers_a_law_in_q_tilde_and_calls_it_a_collapse(rng):
    df = _table(rng, lambda eta, Q, q: 0.73 * q**0.17)
    res = pdg.analyse_hoop_stress(df)
    assert res.fit.A_ci[0] < 0.73 < res.fit.A_ci[1]
    assert res.fit.B_ci[0] < 0.17 < res.fit.B_ci[1]
    assert res.collapse.collapses
    assert len(res.fits_by_eta) == 3


def test_analysis_detects_a_law_in_Q_alone(rng):
    df = _table(rng, lambda eta, Q, q: 0.5 * (Q / 1e-6) ** 0.2)
    res = pdg.analyse_hoop_stress(df)
    assert not res.collapse.collapses
    assert res.collapse.b_Q_ci[0] < 0.2 < res.collapse.b_Q_ci[1]
    for fit in res.fits_by_eta.values():
        assert fit.B_ci[0] < 0.2 < fit.B_ci[1]


def test_analysis_excludes_failed_runs_and_maxima_at_the_end(rng):
    df = _table(rng, lambda eta, Q, q: 0.73 * q**0.17)
    df.loc[0, "status"] = "error"
    df.loc[0, "sigma_tilde_t_max"] = np.nan
    df.loc[1, "max_hoop_effective_stress_time_s"] = df.loc[1, "t_end"]
    res = pdg.analyse_hoop_stress(df)
    assert len(res.used) == len(df) - 2
    assert list(res.excluded["reason"]) == [
        "run failed", "maximum at the end of the run (t_end too short)"]
    d = res.to_dict()
    assert d["paper"] == {"A": 0.73, "B": 0.17} and d["cases_excluded"] == 2
