"""Sweep TOML files and the ``photoporo sweep`` command."""

import numpy as np
import pandas as pd
import pytest

from photoporo import sweeps as sw
from photoporo.cli import run_command
from photoporo.parameters import ML_PER_MIN

run = run_command


GRID = """
[sweep]
runner = "demo"

[parameters]
K = 150e3

[numerics]
cells = 20
t_end = 0.5

[vary]
eta_o = [29.13, 97.1, 291.3]
Q_mL_min = { logspace = [5.0, 220.0], num = 4 }
"""


def test_grid_config_with_ranges_and_the_mL_min_alias(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(GRID)
    cfg = sw.load_sweep_config(path)
    assert cfg.base.K == 150e3 and cfg.numerics.cells == 20 and cfg.runner == "demo"
    np.testing.assert_allclose(cfg.vary["Q"], np.geomspace(5, 220, 4) * ML_PER_MIN, rtol=1e-15)
    assert cfg.vary["eta_o"] == [29.13, 97.1, 291.3]
    cases = sw.expand_cases(cfg.base, cfg.vary, numerics=cfg.numerics, runner="r")
    assert len(cases) == 12


def test_cases_array_and_base_case_file(tmp_path):
    (tmp_path / "case.toml").write_text("[parameters]\neta_o = 50.0\n[numerics]\ncells = 30\n")
    path = tmp_path / "s.toml"
    path.write_text('[sweep]\nbase = "case.toml"\nmode = "grid"\n'
                    "[[cases]]\nQ_mL_min = 10.0\n[[cases]]\nK = 1e5\nt_end = 1.0\n")
    cfg = sw.load_sweep_config(path)
    assert cfg.base.eta_o == 50.0 and cfg.numerics.cells == 30
    assert cfg.vary == [{"Q": 10.0 * ML_PER_MIN}, {"K": 1e5, "t_end": 1.0}]


@pytest.mark.parametrize(("text", "match"), [
    ("[vary]\netao = [1.0]\n", r"unknown sweep name\(s\) etao; valid names are the parameters "
                              r"Q, eta_w, eta_o"),
    ("[sweeps]\n", r"unknown key\(s\) sweeps in s.toml; valid tables are \[sweep\], "
                   r"\[parameters\]"),
    ("[sweep]\nworkers = 2\n", r"unknown \[sweep\] key\(s\) workers; valid keys are base, mode"),
    ("[parameters]\nKK = 1.0\n", r"unknown Parameters name\(s\) KK; valid names are Q, eta_w"),
    ("[numerics]\ncell = 1\n", r"unknown Numerics name\(s\) cell; valid names are cells"),
    ("[vary]\nQ = { logspace = [0.0, 1.0], num = 3 }\n",
     r"vary.Q.logspace = \[0.0, 1.0\] is out of range; valid range is positive"),
    ("[vary]\nQ = { logspace = [1.0, 2.0] }\n", r"vary.Q.num = None is out of range"),
    ("[vary]\nQ = { start = 1.0 }\n", r"vary.Q = .* is not a valid range; give a list"),
    ("[vary]\nQ = []\n", r"vary.Q = \[\] has no values"),
    ("[vary]\neta_o = [10.0, -1.0]\n", r"eta_o = -1 Pa s is out of range; valid range is"),
    ('[sweep]\nrunner = "fast"\n', r"runner = 'fast' is not valid; choose one of simulate, demo"),
    ('[sweep]\nmode = "cross"\n', r"mode = 'cross' is not valid; choose one of grid, zip"),
    ("[vary\n", r"is not valid TOML"),
])
def test_bad_config_one_line_messages(tmp_path, text, match):
    path = tmp_path / "s.toml"
    path.write_text(text)
    with pytest.raises(ValueError, match=match):
        sw.load_sweep_config(path)


def test_missing_config(tmp_path):
    with pytest.raises(ValueError, match="does not exist; give the path of a sweep TOML file"):
        sw.load_sweep_config(tmp_path / "nope.toml")


def test_example_config_is_valid():
    from pathlib import Path

    path = Path(__file__).parents[2] / "examples" / "sweep.toml"
    cfg = sw.load_sweep_config(path)
    assert cfg.runner == "simulate"
    assert len(sw.expand_cases(cfg.base, cfg.vary, numerics=cfg.numerics, runner="r")) > 1


def test_cli_sweep_runs_and_resumes(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(GRID)
    out = tmp_path / "out"
    assert run(["sweep", "--config", str(path), "--out", str(out), "--workers", "1",
                "--quiet"]) == 0
    first = capsys.readouterr().out
    assert "12 cases, 12 ok, 0 error(s), 0 failed; 0 from earlier runs, 12 computed now" in first
    table = pd.read_csv(out / "results.csv")
    assert len(table) == 12 and table["K"].eq(150e3).all()
    np.testing.assert_allclose(table["sigma_tilde_t_max"], 0.73 * table["q_tilde"] ** 0.17,
                               rtol=1e-12)
    assert run(["sweep", "--config", str(path), "--out", str(out), "--quiet"]) == 0
    assert "12 from earlier runs, 0 computed now" in capsys.readouterr().out


def test_cli_sweep_bad_workers_is_an_argparse_error(tmp_path):
    with pytest.raises(SystemExit):
        run(["sweep", "--config", "x.toml", "--out", str(tmp_path), "--workers", "0"])


def test_the_photoporo_cli_turns_bad_input_into_one_line_and_exit_code_2(tmp_path, capsys):
    cli = pytest.importorskip("photoporo.cli")
    path = tmp_path / "s.toml"
    path.write_text("[vary]\netao = [1.0]\n")
    assert cli.main(["sweep", "--config", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown sweep name(s) etao; valid names are" in err
    assert cli.main(["phase-diagram", "capillary", "--param", "Q_mL_min=100"]) == 0
    assert "Ca* = 1.915e+05" in capsys.readouterr().out
