"""``photoporo simulate``, ``params`` and ``plot``: files, summary, config files, bad input."""

import json
import subprocess
import sys
import tomllib

import pytest

from photoporo import Numerics
from photoporo.cli import main
from photoporo.results.dataset import SUMMARY_KEYS

SMALL = ["--cells", "20", "--t-end", "0.4", "--set", "output_interval=0.1"]


def test_cli_simulate_writes_files_and_summary(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", *SMALL, "--out", str(out)]) == 0
    for name in ("run.nc", "summary.json", "fig4_pressure_saturation.png",
                 "fig5b_displacement.png", "fig6b_volumetric_strain.png",
                 "fig8b_effective_stress.png"):
        assert (out / name).is_file(), name
    s = json.loads((out / "summary.json").read_text())
    for key in SUMMARY_KEYS:
        assert key in s
    assert s["cells"] == 20
    text = capsys.readouterr().out
    assert "peak injection pressure" in text
    assert main(["plot", str(out / "run.nc"), "--out", str(tmp_path / "figs")]) == 0
    assert (tmp_path / "figs" / "fig4_pressure_saturation.png").is_file()


def test_cli_config_file(tmp_path):
    cfg = tmp_path / "case.toml"
    cfg.write_text("[parameters]\nQ = 5e-7\n[numerics]\ncells = 12\nt_end = 0.2\n")
    out = tmp_path / "o"
    assert main(["simulate", "--config", str(cfg), "--out", str(out), "--quiet",
                 "--no-figures"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["cells"] == 12


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--set", "nu=0.7"], "nu = 0.7 is out of range; valid range is (-1, 0.5)"),
        (["--set", "viscosity=3"], "unknown name viscosity in --set; valid names are"),
        (["--set", "Q"], "is not of the form NAME=VALUE"),
        (["--set", "Q=fast"], "Q = 'fast' is not a valid float"),
        (["--cells", "1"], "cells = 1 is out of range"),
        (["--config", "/nonexistent.toml"], "does not exist"),
    ],
)
def test_cli_bad_input_is_one_line_and_exit_2(args, fragment, tmp_path, capsys):
    code = main(["simulate", *args, "--out", str(tmp_path / "x"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    assert fragment in err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_cli_subprocess_exit_code_and_no_traceback(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "photoporo", "simulate", "--set", "phi=2", "--out",
         str(tmp_path)], capture_output=True, text=True, check=False)
    assert proc.returncode == 2
    assert proc.stderr.strip().startswith("photoporo: error: phi = 2 is out of range")
    assert "Traceback" not in proc.stderr
    proc = subprocess.run([sys.executable, "-m", "photoporo.cli", "simulate"],
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 2 and "--out" in proc.stderr


def test_cli_params_prints_a_valid_template(capsys):
    assert main(["params", "--preset", "paper"]) == 0
    data = tomllib.loads(capsys.readouterr().out)
    assert data["parameters"]["eta_o"] == 291.3
    assert data["numerics"]["cells"] == Numerics().cells


def test_cli_plot_missing_file(capsys):
    assert main(["plot", "/nonexistent/run.nc"]) == 2
    assert "does not exist" in capsys.readouterr().err
