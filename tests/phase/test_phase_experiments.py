"""Classification of experiments, the confusion table, units of the tables."""

import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from photoporo import phase as pdg

sys.path.insert(0, str(Path(__file__).parent))
from phase_support import experiments_table, fracture_trace  # noqa: E402


def test_classification_of_a_synthetic_table_is_right(rng):
    table = experiments_table(rng, n=80)
    res = pdg.classify(table, law="paper")
    assert res["correct"].all()
    conf = pdg.confusion_table(res)
    n_frac = int((table["regime"] == "fracturing").sum())
    assert conf.loc["fracturing", "fracturing"] == n_frac
    assert conf.loc["fingering", "fingering"] == len(table) - n_frac
    assert conf.loc["fingering", "fracturing"] == 0 and conf.loc["fracturing", "fingering"] == 0
    assert conf.loc["total", "total"] == len(table)
    assert pdg.accuracy(res) == 1.0
    assert 0 < n_frac < len(table)


def test_confusion_table_counts_mistakes():
    df = pd.DataFrame({"regime": ["fingering", "fingering", "fracturing", "fracturing",
                                  "fracturing"],
                       "predicted": ["fingering", "fracturing", "fracturing", "fingering",
                                     "fracturing"]})
    conf = pdg.confusion_table(df)
    assert conf.loc["fingering"].tolist() == [1, 1, 2]
    assert conf.loc["fracturing"].tolist() == [1, 2, 3]
    assert conf.loc["total"].tolist() == [2, 3, 5]
    assert pdg.accuracy(df) == pytest.approx(0.6)


def test_units_in_the_header_are_converted(rng):
    a = pd.DataFrame({"eta_o_kcSt": [300.0], "Q_mL_min": [100.0], "C_percent": [1.2],
                      "regime": ["Fracturing"]})
    b = pd.DataFrame({"eta_o_Pa_s": [291.3], "Q_m3_s": [100 * pdg.ML_PER_MIN], "C": [0.012],
                      "regime": ["fracture"]})
    ra, rb = pdg.classify(a), pdg.classify(b)
    assert ra["q_tilde"][0] == pytest.approx(rb["q_tilde"][0], rel=1e-12)
    assert ra["C"][0] == pytest.approx(0.012)
    assert ra["regime"][0] == rb["regime"][0] == "fracturing"
    # the paper's representative fracturing case (Q = 100 mL/min, 300 kcSt, C = 1.2 %) is
    # predicted to fracture, and its viscous-fingering twin (C = 4.4 %) to finger
    c = pd.DataFrame({"eta_o_kcSt": [300.0, 300.0], "Q_mL_min": [100.0, 100.0],
                      "C_percent": [1.2, 4.4], "regime": ["fracturing", "fingering"]})
    assert pdg.classify(c, law="paper")["correct"].all()


@pytest.mark.parametrize(("table", "match"), [
    ({"Q_mL_min": [1.0], "C": [0.0], "regime": ["fingering"]},
     r"has none of the oil-viscosity columns; give exactly one of eta_o_Pa_s, eta_o_kcSt"),
    ({"eta_o_Pa_s": [1.0], "eta_o_kcSt": [1.0], "Q_mL_min": [1.0], "C": [0.0],
      "regime": ["fingering"]}, r"has several \(eta_o_Pa_s, eta_o_kcSt\)"),
    ({"eta_o_Pa_s": [1.0], "Q_mL_min": [-1.0], "C": [0.0], "regime": ["fingering"]},
     r"Q_mL_min = -1.0 in row 1 of the experiments table is out of range; valid range is"),
    ({"eta_o_Pa_s": [1.0], "Q_mL_min": [1.0], "C": [1.2], "regime": ["fingering"]},
     r"C = 1.2 in the experiments table is out of range; valid range is \[0, 1\) as a "
     r"fraction \(use the column C_percent"),
    ({"eta_o_Pa_s": [1.0], "Q_mL_min": [1.0], "C": [0.0], "regime": ["capillary"]},
     r"regime = 'capillary' is not valid; choose one of fingering, fracturing"),
])
def test_bad_tables_one_line_messages(table, match):
    with pytest.raises(ValueError, match=match):
        pdg.classify(pd.DataFrame(table))


def test_tensile_strengths_and_fit_recover_the_law(rng, tmp_path):
    """Traces whose onset is K (28.23 C + 0.37): the fit recovers alpha, beta in its CI."""
    K = 200e3
    rows = []
    for i, C in enumerate(np.linspace(0.0, 0.046, 12)):
        true = K * (28.23 * C + 0.37) * (1 + 0.03 * rng.standard_normal())
        t, P = fracture_trace(rng, P_f=true, noise=0.005 * true)
        pd.DataFrame({"time_s": t, "pressure_Pa": P}).to_csv(tmp_path / f"e{i}.csv",
                                                             index=False)
        rows.append({"trace": f"e{i}.csv", "C_percent": 100 * C})
    table = pd.DataFrame(rows)
    res = pdg.tensile_strengths(table, K_Pa=K, base_dir=tmp_path)
    assert res["onset_found"].all()
    fit = pdg.fit_linear(res["C"], res["sigma_tilde_c"])
    assert fit.alpha_ci[0] < 28.23 < fit.alpha_ci[1]
    assert fit.beta_ci[0] < 0.37 < fit.beta_ci[1]


@pytest.mark.parametrize("cells", [("true", "True", "TRUE"), ("false", "false", "false")])
def test_read_experiments_rejects_boolean_numbers(tmp_path, cells):
    """A column of true/false is read by pandas as booleans: never taken as 1.0 / 0.0."""
    path = tmp_path / "exp.csv"
    rows = "\n".join(f"{c},10,1,fingering" for c in cells)
    path.write_text(f"eta_o_Pa_s,Q_mL_min,C_percent,regime\n{rows}\n")
    with pytest.raises(ValueError, match=r"^eta_o_Pa_s = (True|False) in row 1 of exp.csv is "
                                         r"not a number; valid range is \(0, inf\)\.$"):
        pdg.read_experiments(path)
    path.write_text("eta_o_Pa_s,Q_mL_min,C_percent,regime\n29.13,10,true,fingering\n")
    with pytest.raises(ValueError, match=r"C_percent = True in row 1 .* valid range is \[0, inf\)"):
        pdg.read_experiments(path)
