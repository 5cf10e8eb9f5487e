"""The run Dataset, summary.json, atomic files, validity reporting, errors, and the CLI."""

import json
import math
import subprocess
import sys
import tomllib

import numpy as np
import pytest

from photoporo import (
    ConvergenceError,
    ModelValidityWarning,
    Numerics,
    Parameters,
    read_run,
    simulate,
    summary,
    write_run,
)
from photoporo.cli import main
from photoporo.results import SUMMARY_KEYS

SMALL = ["--cells", "20", "--t-end", "0.4", "--set", "output_interval=0.1"]


@pytest.fixture(scope="module")
def small_run():
    return simulate(Parameters.paper(), Numerics(cells=20, t_end=2.5, output_interval=0.5))


def test_dataset_is_self_describing(small_run):
    ds = small_run
    assert set(ds.coords) >= {"t", "r", "r_node"}
    for name in ("p", "S_w", "u_r", "eps_kk", "sigma_rr_eff", "sigma_tt_eff", "delta_sigma_eff",
                 "P_inj", "V_w_injected", "V_w_pack", "V_w_produced", "V_o_produced"):
        assert name in ds
    for name, var in {**ds.data_vars, **ds.coords}.items():
        assert var.attrs.get("units") is not None, name
        assert var.attrs.get("long_name"), name
    assert ds.u_r.dims == ("t", "r_node") and ds.p.dims == ("t", "r")
    assert json.loads(ds.attrs["parameters"])["eta_o"] == 291.3
    assert json.loads(ds.attrs["numerics"])["cells"] == 20
    assert ds.attrs["photoporo_version"]
    assert math.isfinite(ds.attrs["breakthrough_time_s"])
    # boundary conditions hold in the output
    assert np.all(ds.u_r.isel(r_node=-1) == 0.0)
    assert float(ds.S_w.isel(t=0).max()) == 0.0


def test_effective_stress_consistency(small_run):
    """sigma' from the stored strains (eq. 12) and sigma'_t > sigma'_r everywhere."""
    prm = Parameters.paper()
    ds = small_run.isel(t=slice(1, None))
    np.testing.assert_allclose(ds.eps_kk, ds.eps_rr + ds.eps_tt, rtol=1e-10, atol=1e-14)
    s_rr = prm.lam * ds.eps_kk + 2 * prm.G * ds.eps_rr
    np.testing.assert_allclose(ds.sigma_rr_eff, s_rr, rtol=1e-10, atol=1e-9)
    assert bool((ds.sigma_tt_eff > ds.sigma_rr_eff).all())


def test_summary_keys(small_run):
    s = summary(small_run)
    for key in SUMMARY_KEYS:
        assert key in s
    assert s["peak_P_inj_Pa"] == pytest.approx(float(small_run.P_inj_series.max()))
    assert s["max_hoop_effective_stress_Pa"] == pytest.approx(
        float(small_run.sigma_tt_eff_port_series.max()))
    assert s["cells"] == 20 and s["steps"] > 10


def test_validity_of_the_small_strain_model_is_reported():
    with pytest.warns(ModelValidityWarning, match="strain magnitude"):
        ds = simulate(Parameters.paper(), Numerics(cells=20, t_end=0.5))
    s = summary(ds)
    assert s["max_abs_strain"] > 0.1
    assert any("small-strain" in w for w in s["validity_warnings"])


def test_netcdf_round_trip_and_nan_refusal(small_run, tmp_path):
    path = write_run(small_run, tmp_path / "run.nc")
    back = read_run(path)
    np.testing.assert_array_equal(back.p.values, small_run.p.values)
    assert back.attrs["breakthrough_time_s"] == small_run.attrs["breakthrough_time_s"]
    bad = small_run.copy(deep=True)
    bad["p"][1, 3] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        write_run(bad, tmp_path / "bad.nc")
    assert not (tmp_path / "bad.nc").exists()
    assert not list(tmp_path.glob("*.part"))


def test_convergence_error_names_time_and_residual():
    num = Numerics(cells=10, t_end=0.1, max_newton_iterations=1, newton_tol=1e-30, dt_min=1e-6)
    with pytest.raises(ConvergenceError) as err:
        simulate(Parameters.paper(), num)
    assert err.value.time == 0.0
    assert "dt_min" in str(err.value) and "residual" in str(err.value)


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
        [sys.executable, "-m", "photoporo.cli", "simulate", "--set", "phi=2", "--out",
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


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["analyze", "/nonexistent/frames", "--pixel-size-m", "1e-4", "--frame-rate-hz", "10",
          "--particle-diameter-m", "2e-3", "--out", "{tmp}"], "does not exist"),
        (["analyze", "{tmp}", "--pixel-size-m", "-1", "--frame-rate-hz", "10",
          "--particle-diameter-m", "2e-3", "--out", "{tmp}/o"], "pixel_size_m = "),
        (["sweep", "--config", "/nonexistent/sweep.toml", "--out", "{tmp}"], "does not exist"),
        (["phase-diagram", "classify", "/nonexistent/experiments.csv", "--out", "{tmp}"],
         "does not exist"),
    ],
)
def test_every_subcommand_turns_bad_input_into_exit_2(argv, fragment, tmp_path, capsys):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert fragment in err, err
    assert err.count("\n") == 1 and "Traceback" not in err
