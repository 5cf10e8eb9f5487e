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
    ("[vary]\nQ = { logspace = [1e-7, inf], num = 3 }\n",
     r"vary.Q.logspace = \[1e-07, inf\] is out of range; valid range is finite start and stop"),
    ("[vary]\nK = { linspace = [nan, 1e6], num = 3 }\n",
     r"vary.K.linspace = \[nan, 1000000.0\] is out of range; valid range is finite start"),
    ("[vary]\nQ = { start = 1.0 }\n", r"vary.Q = .* is not a valid range; give a list"),
    ("[vary]\nQ = []\n", r"vary.Q = \[\] has no values"),
    ("[vary]\neta_o = [10.0, -1.0]\n", r"eta_o = -1 Pa s is out of range; valid range is"),
    ('[sweep]\nrunner = "fast"\n', r"runner = 'fast' is not valid; choose one of simulate, demo"),
    ('[sweep]\nmode = "cross"\n', r"mode = 'cross' is not valid; choose one of grid, zip"),
    ("[vary\n", r"is not valid TOML"),
    # issue 12: booleans are not numbers, and TOML values of the wrong type name their key
    ("[parameters]\nQ_mL_min = true\n",
     r"^Q_mL_min = true in \[parameters\] is not valid; give a number \(true and false are "
     r"not numbers\)\.$"),
    ("[vary]\nQ_mL_min = [true, 5.0]\n", r"^Q_mL_min = true in \[vary\] is not valid"),
    ("[[cases]]\nQ_mL_min = true\n", r"^Q_mL_min = true in \[\[cases\]\] number 1 is not valid"),
    ("[numerics]\ncells = true\n", r"^cells = true in \[numerics\] is not valid; give a number"),
    ("sweep = 5\n", r"^sweep = 5 in s.toml is not valid; give a table \[sweep\]"),
    ("parameters = 5\n", r"^parameters = 5 in s.toml is not valid; give a table \[parameters\]"),
    ("numerics = 5\n", r"^numerics = 5 in s.toml is not valid; give a table \[numerics\]"),
    ("[[parameters]]\nK = 1.0\n", r"^parameters = \[\{ K = 1.0 \}\] in s.toml is not valid; "
                                   r"give a table \[parameters\]"),
    ("vary = [1, 2]\n", r"^vary = \[1, 2\] in s.toml is not valid; give a table \[vary\]"),
    ("cases = [1, 2]\n", r"^cases = \[1, 2\] in s.toml is not valid; give \[\[cases\]\] tables"),
    ("[vary]\nQ_mL_min = [[1]]\n", r"^Q_mL_min = \[1\] in \[vary\] is not valid; give a number"),
    ("[parameters]\nQ_mL_min = [[1]]\n",
     r"^Q_mL_min = \[\[1\]\] in \[parameters\] is not valid; give a number"),
    ("[vary]\nQ = { values = 5 }\n", r"^vary.Q.values = 5 is not valid; give a list of values"),
    ("[sweep]\nbase = '.'\n", r"^base = '.' is not valid; give \"paper\" or the path of a case"),
    ("[sweep]\nbase = 5\n", r"^base = 5 is not valid; give \"paper\""),
    ("[numerics]\noutput_times = 0.5\n",
     r"^output_times = 0.5 in \[numerics\] is not valid; give a list of times \[s\]"),
    ("[numerics]\noutput_times = [[0.1]]\n", r"^output_times = \[\[0.1\]\] in \[numerics\]"),
    ("[numerics]\ncoupling = 5\n", r"^coupling = 5 in \[numerics\] is not valid; give a text"),
    ("[sweep]\ndemo_delay_s = 'x'\n", r"^demo_delay_s = 'x' is out of range; valid range is"),
    ("[sweep]\nrunner = 5\n", r"^runner = 5 is not valid; choose one of simulate, demo"),
    ("[sweep]\nmode = 5\n", r"^mode = 5 is not valid; choose one of grid, zip"),
])
def test_bad_config_one_line_messages(tmp_path, text, match):
    path = tmp_path / "s.toml"
    path.write_text(text)
    with pytest.raises(ValueError, match=match) as info:
        sw.load_sweep_config(path)
    assert "\n" not in str(info.value)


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


def test_lists_of_output_times_and_texts_are_accepted(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('[numerics]\nt_end = 0.5\ncoupling = "sequential"\n'
                    "[vary]\noutput_times = [[0.1, 0.2], [0.3]]\n")
    cfg = sw.load_sweep_config(path)
    assert cfg.numerics.coupling == "sequential"
    cases = sw.expand_cases(cfg.base, cfg.vary, numerics=cfg.numerics, runner="r")
    assert [c.numerics.output_times for c in cases] == [(0.1, 0.2), (0.3,)]


def test_cli_sweep_without_scheduler_imports_no_dask(tmp_path):
    """A ``photoporo sweep`` process on local processes blocks xarray's import of dask (0.6 s
    of CPU, in the parent and in every forked worker); with --scheduler it needs dask."""
    import subprocess
    import sys

    path = tmp_path / "s.toml"
    path.write_text(GRID)
    code = ("import sys\nfrom photoporo.cli import main\n"
            f"sys.argv = ['photoporo', 'sweep', '--config', {str(path)!r}, '--out', "
            f"{str(tmp_path / 'o')!r}, '--quiet', '--workers', '2']\n"
            "assert main() == 0\n"
            "print(sorted(m for m in ('dask', 'distributed') if sys.modules.get(m) is not None))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"
    assert len(pd.read_csv(tmp_path / "o" / "results.csv")) == 12
    from photoporo.cli import build_parser

    args = build_parser().parse_args(["sweep", "--config", "s", "--out", "o", "--scheduler",
                                      "local"])
    assert args.without_dask is False


def test_a_sweep_whose_cases_all_fail_exits_1_and_prints_the_error_and_its_hint(tmp_path,
                                                                               capsys):
    """``vary Q = [100]`` (m^3/s, a unit mistake): the error, its count and the precheck's
    did-you-mean are printed, exit 1; the folder stays a valid, resumable sweep."""
    from photoporo.cli import main

    path = tmp_path / "s.toml"
    path.write_text("[numerics]\ncells = 8\nt_end = 0.05\n[vary]\nQ = [100, 200]\n")
    out = tmp_path / "out"
    assert main(["sweep", "--config", str(path), "--out", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "2 case(s) failed with ModelValidityError" not in err  # two kinds: two messages
    assert err.count("failed with ModelValidityError") == 2
    assert "did you mean 100 mL/min" in err
    assert "no case of the sweep succeeded" in err
    table = pd.read_csv(out / "results.csv")
    assert list(table["status"]) == ["error", "error"]
    assert main(["sweep", "--config", str(path), "--out", str(out), "--quiet"]) == 1
    assert "2 from earlier runs" in capsys.readouterr().out  # resumable


def test_error_summary_groups_by_kind_commonest_first():
    from photoporo.cli.sweep import error_summary

    table = pd.DataFrame({"status": ["error", "ok", "error", "error", "failed"],
                          "error_type": ["A", None, "B", "B", "C"],
                          "error_message": ["a", None, "b", "b", "c"],
                          "warnings": [None, None, "W: x; Y: z", None, None]})
    lines = error_summary(table)
    assert lines[0] == "2 case(s) failed with B: b"
    assert lines[1] == "  warning of the first such case: W: x; Y: z"
    assert lines[2:] == ["1 case(s) failed with A: a", "1 case(s) failed with C: c"]
