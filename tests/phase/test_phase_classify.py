"""Classification of experiments, the confusion table, and the phase-diagram commands."""

import json
import sys
from pathlib import Path

import matplotlib
import numpy as np
import pandas as pd
import pytest

from photoporo import phase_diagram as pdg
from photoporo import phase_plots
from photoporo.cli import run_command

sys.path.insert(0, str(Path(__file__).parent))
from phase_support import experiments_table, fingering_trace, fracture_trace  # noqa: E402

run = run_command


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


def test_classify_command_prints_confusion_and_draws_fig10(rng, tmp_path, capsys):
    table = experiments_table(rng, n=30)
    path = tmp_path / "experiments.csv"
    table.to_csv(path, index=False)
    assert run(["phase-diagram", "classify", str(path), "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    assert "(38.67 C + 0.51)^6.0" in out
    assert "accuracy: 1.000 (30 of 30)" in out
    assert "observed" in out and "predicted" in out
    res = pd.read_csv(tmp_path / "o" / "experiments_classified.csv")
    assert res["correct"].all()
    assert (tmp_path / "o" / "experiments_phase_diagram.png").stat().st_size > 1000


def test_classify_with_fit_files_uses_their_crossover(rng, tmp_path, capsys):
    table = experiments_table(rng, n=30)
    path = tmp_path / "experiments.csv"
    table.to_csv(path, index=False)
    q = np.geomspace(0.05, 20, 10)
    pw = pdg.fit_power_law(q, 0.73 * q**0.17 * np.exp(0.01 * rng.standard_normal(10)))
    C = np.linspace(0, 0.046, 8)
    lin = pdg.fit_linear(C, 28.23 * C + 0.37 + 0.01 * rng.standard_normal(8))
    (tmp_path / "p.json").write_text(json.dumps({"fit": pw.to_dict()}))
    (tmp_path / "l.json").write_text(json.dumps({"fit": lin.to_dict()}))
    assert run(["phase-diagram", "classify", str(path), "--power-fit", str(tmp_path / "p.json"),
                "--linear-fit", str(tmp_path / "l.json")]) == 0
    out = capsys.readouterr().out
    a, b, n = pdg.crossover_coefficients(lin, pw)
    assert f"crossover (fits): q~* = ({a:.4g} C + {b:.4g})^{n:.4g}" in out
    res = pd.read_csv(tmp_path / "experiments_classified.csv")
    np.testing.assert_allclose(res["q_tilde_crossover"], pdg.crossover(res["C"], lin, pw),
                               rtol=1e-12)


def test_tensile_command_fits_synthetic_traces(rng, tmp_path, capsys):
    K = 200e3
    rows = []
    for i, C in enumerate(np.linspace(0.0, 0.046, 8)):
        P_f = K * (28.23 * C + 0.37)
        t, P = fracture_trace(rng, P_f=P_f, noise=0.005 * P_f)
        pd.DataFrame({"t": t, "p": P}).to_csv(tmp_path / f"e{i}.csv", index=False)
        rows.append({"trace": f"e{i}.csv", "C": C})
    t, P = fingering_trace(rng)
    pd.DataFrame({"t": t, "p": P}).to_csv(tmp_path / "finger.csv", index=False)
    rows.append({"trace": "finger.csv", "C": 0.04})
    pd.DataFrame(rows).to_csv(tmp_path / "tensile.csv", index=False)
    assert run(["phase-diagram", "tensile", str(tmp_path / "tensile.csv"), "--out",
                str(tmp_path / "o"), "--time-column", "t", "--pressure-column", "p",
                "--plot-onsets"]) == 0
    out = capsys.readouterr().out
    assert "1 trace(s) without a fracture onset" in out
    fit = json.loads((tmp_path / "o" / "linear_fit.json").read_text())["fit"]
    # no scatter between experiments here, only the onset detector's error (<= 2 % of each
    # P^frac, a bias of about -0.5 %), so alpha and beta are within 2 % of the truth
    assert fit["alpha"] == pytest.approx(28.23, rel=0.02)
    assert fit["beta"] == pytest.approx(0.37, rel=0.02)
    assert fit["n"] == 8
    assert len(list((tmp_path / "o" / "onsets").glob("*.png"))) == 9


def test_capillary_command(capsys):
    assert run(["phase-diagram", "capillary", "--param", "Q_mL_min=100", "--gamma",
                "0.035"]) == 0
    out = capsys.readouterr().out
    ca = pdg.capillary_number(291.3, 100 * pdg.ML_PER_MIN, 0.106, 0.035, 1.92e-3, 2e-3)
    assert f"Ca* = {ca:.4g}" in out
    with pytest.raises(ValueError, match=r"unknown Parameters name QQ; valid names are"):
        run(["phase-diagram", "capillary", "--param", "QQ=1"])


def test_figures_draw_the_laws():
    matplotlib.use("Agg")
    q = np.geomspace(0.05, 20, 6)
    table = pd.DataFrame({"q_tilde": q, "sigma_tilde_t_max": 0.5 * q**0.2,
                          "eta_o": [29.13] * 3 + [291.3] * 3})
    fit = pdg.fit_power_law(table["q_tilde"], table["sigma_tilde_t_max"])
    fig = phase_plots.plot_hoop_stress(table, fit)
    ax = fig.axes[0]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    paper = [ln for ln in ax.get_lines() if ln.get_label().startswith("paper")][0]
    x, y = paper.get_data()
    np.testing.assert_allclose(y, 0.73 * x**0.17, rtol=1e-12)
    fitted = [ln for ln in ax.get_lines() if ln.get_label().startswith("fit")][0]
    x, y = fitted.get_data()
    np.testing.assert_allclose(y, 0.5 * x**0.2, rtol=1e-9)
    res = pd.DataFrame({"C": [0.0, 0.02, 0.04], "q_tilde": [1.0, 2.0, 3.0],
                        "regime": ["fracturing", "fingering", "fingering"],
                        "correct": [True, True, False]})
    fig = phase_plots.plot_phase_diagram(res, fit_lin=(28.23, 0.37), fit_pow=(0.73, 0.17))
    ax = fig.axes[0]
    assert ax.get_yscale() == "log"
    labels = [ln.get_label() for ln in ax.get_lines()]
    assert {"fingering", "fracturing", "misclassified"} <= set(labels)
    paper = [ln for ln in ax.get_lines() if ln.get_label().startswith("paper")][0]
    x, y = paper.get_data()
    np.testing.assert_allclose(y, (38.67 * x / 100 + 0.51) ** 6.0, rtol=1e-12)
