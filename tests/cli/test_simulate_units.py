"""``photoporo simulate``: units in --set, did-you-mean, the pre-run plausibility warning, the
paper's values beside the summary, and no "and figures" with --no-figures."""

import json
import math

import pytest

from photoporo import ML_PER_MIN, read_run
from photoporo.cli import main

SMALL = ["--cells", "10", "--set", "output_interval=0.05", "--no-figures"]


def test_set_with_units_is_converted_to_si(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", *SMALL, "--set", "Q=50 mL/min", "--set", "K=0.2 MPa",
                 "--set", "t_end=100 ms", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    q = 291.3 * 50 * ML_PER_MIN / (2 * math.pi * 1e-10 * 1.49e6 * 0.053)
    assert s["q_tilde"] == pytest.approx(q, rel=1e-14)
    nc = read_run(out / "run.nc")
    assert nc.attrs["K"] == 200e3 and nc.attrs["Q"] == pytest.approx(50e-6 / 60, rel=1e-15)
    assert nc.t.values[-1] == 0.1
    err = capsys.readouterr().err
    assert "did you mean" not in err  # a plausible case: no pre-run warning


def test_set_wrong_dimension_and_misspelt_name(tmp_path, capsys):
    assert main(["simulate", "--set", "K=200 mL/min", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "K = '200 mL/min' has the wrong dimension" in err and "expected a quantity in Pa" in err
    assert main(["simulate", "--set", "eta_0=3", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.rstrip().endswith("Did you mean eta_o?")
    assert main(["simulate", "--set", "Q_mL_min=100", "--out", str(tmp_path / "o")]) == 2
    assert 'Did you mean Q? (give Q="100 mL/min")' in capsys.readouterr().err


def test_plausibility_warning_before_the_run(tmp_path, capsys):
    """--set Q=100 (meant as mL/min): the warning names the likely unit, before the run; the run
    then stops at once, with one line, when the model leaves its range (exit code 1)."""
    assert main(["simulate", "--cells", "6", "--set", "Q=100", "--set", "t_end=1e-4",
                 "--set", "dt_initial=1e-5", "--set", "output_interval=1e-4", "--no-figures",
                 "--quiet", "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.splitlines()
    assert "left its range by a wide margin" in err[-1] and err[-1].startswith("photoporo: error")
    assert err[0].startswith("photoporo: warning: Q = 100 m^3/s is 6e+09 mL/min")
    assert err[0].endswith("did you mean 100 mL/min = 1.667e-06 m^3/s?")
    assert sum("did you mean" in line for line in err) == 1  # printed once, not again by simulate


def test_paper_values_beside_the_summary_and_no_figures_wording(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", *SMALL, "--t-end", "0.1", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "(paper's law 0.73 q~^0.17 = 1.08)" in text  # 0.73 * 9.785^0.17 = 1.077
    assert "docs/reproduction.md" in text and "not agreement" in text
    assert "figures" not in text.splitlines()[-1]
    assert text.splitlines()[-1] == f"wrote {out / 'run.nc'} and {out / 'summary.json'}"
    # a changed case: no paper values
    assert main(["simulate", *SMALL, "--t-end", "0.1", "--set", "Q=50 mL/min",
                 "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "paper's" not in text and "reproduction.md" not in text
