"""The phase-diagram commands (classify, tensile, capillary)."""

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from photoporo import phase as pdg
from photoporo.cli import run_command

sys.path.insert(0, str(Path(__file__).parent))
run = run_command
from phase_support import experiments_table, fingering_trace, fracture_trace  # noqa: E402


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


@pytest.mark.parametrize("Cs", [[0.01], [0.02, 0.02]])
def test_a_refused_tensile_table_leaves_no_file(rng, tmp_path, Cs):
    """One trace, or two at the same C: refused (exit 2 in the CLI) before anything is written."""
    rows = []
    for i, C in enumerate(Cs):
        P_f = 200e3 * (28.23 * C + 0.37)
        t, P = fracture_trace(rng, P_f=P_f, noise=0.005 * P_f)
        pd.DataFrame({"t": t, "p": P}).to_csv(tmp_path / f"e{i}.csv", index=False)
        rows.append({"trace": f"e{i}.csv", "C": C})
    pd.DataFrame(rows).to_csv(tmp_path / "tensile.csv", index=False)
    out = tmp_path / "o"
    with pytest.raises(ValueError, match="fracture onsets"):
        run(["phase-diagram", "tensile", str(tmp_path / "tensile.csv"), "--out", str(out),
             "--time-column", "t", "--pressure-column", "p"])
    assert not out.exists() or list(out.iterdir()) == []


def test_classify_on_a_full_disk_leaves_no_partial_table_and_names_the_folder(
        rng, tmp_path, monkeypatch, capsys):
    from photoporo.cli import main

    experiments_table(rng).to_csv(tmp_path / "experiments.csv", index=False)

    def full(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("matplotlib.figure.Figure.savefig", full)
    out = tmp_path / "o"
    assert main(["phase-diagram", "classify", str(tmp_path / "experiments.csv"), "--out",
                 str(out)]) == 1
    err = capsys.readouterr().err
    assert "No space left on device" in err and str(out) in err and err.count("\n") == 1
    assert list(out.iterdir()) == []  # neither the table nor a stage


def test_capillary_command(capsys):
    assert run(["phase-diagram", "capillary", "--param", "Q_mL_min=100", "--gamma",
                "0.035"]) == 0
    out = capsys.readouterr().out
    ca = pdg.capillary_number(291.3, 100 * pdg.ML_PER_MIN, 0.106, 0.035, 1.92e-3, 2e-3)
    assert f"Ca* = {ca:.4g}" in out
    with pytest.raises(ValueError, match=r"unknown Parameters name QQ; valid names are"):
        run(["phase-diagram", "capillary", "--param", "QQ=1"])
