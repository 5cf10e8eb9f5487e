"""photoporo fit, and --pressure-trace on simulate and plot."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from photoporo.cli import main

sys.path.insert(0, str(Path(__file__).parent))
from fit_support import synthetic_trace  # noqa: E402


def _write_trace(rng, path, **kw):
    trace, _ = synthetic_trace(rng, **kw)
    pd.DataFrame({"t_ms": trace["time_s"] * 1e3, "P_inj_kPa": trace["pressure_Pa"] / 1e3,
                  "sigma_kPa": trace["sigma_Pa"] / 1e3}).to_csv(path, index=False)
    return trace


def test_fit_command_writes_fit_json_and_figures(rng, tmp_path, capsys):
    path = tmp_path / "trace.csv"
    _write_trace(rng, path, t_end=2.0, n=25)
    out = tmp_path / "fit"
    rc = main(["fit", str(path), "--free", "M,c_sys", "--cells", "30", "--t-range", "0,2",
               "--set", "M=1.6e6", "--profile-points", "3", "--workers", "1", "--out", str(out)])
    assert rc == 0
    d = json.loads((out / "fit.json").read_text())
    assert list(d["parameters"]) == ["M", "c_sys"]
    assert set(d["parameters"]["M"]) == {"value", "stderr", "initial"}
    assert d["parameters"]["M"]["initial"] == 1.6e6
    assert abs(d["parameters"]["M"]["value"] / 1.49e6 - 1) < 4 * d["parameters"]["M"][
        "stderr"] / 1.49e6
    assert np.array(d["correlation"]).shape == (2, 2)
    assert d["dof"] == 23 and d["converged"] is True and d["n_model_runs"] > 3
    assert d["rms_Pa"] > 0 and d["chi2"] > 0
    assert (out / "fit.png").stat().st_size > 1000 and (out / "fit_profile.png").exists()
    text = (out / "fit.json").read_text()
    assert "NaN" not in text and "Infinity" not in text
    assert "M " in capsys.readouterr().out


def test_fit_command_bad_free_parameters_exit_2_one_line(tmp_path):
    path = tmp_path / "trace.csv"
    pd.DataFrame({"t_s": np.arange(1, 8) * 0.1, "P_inj_Pa": np.arange(1, 8) * 1e3}).to_csv(
        path, index=False)
    for extra, msg in ((["--free", "M,kk"], "unknown free parameter kk"),
                       (["--free", "c_sys", "--set", "c_sys=0"],
                        "free parameter c_sys = 0.0 is out of range")):
        proc = subprocess.run([sys.executable, "-m", "photoporo.cli", "fit", str(path), *extra,
                               "--out", str(tmp_path / "o")], capture_output=True, text=True,
                              timeout=120)
        assert proc.returncode == 2
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and msg in lines[0] and "Traceback" not in proc.stderr


def test_simulate_and_plot_draw_the_trace_on_fig4a(rng, tmp_path, capsys):
    path = tmp_path / "trace.csv"
    _write_trace(rng, path, t_end=2.0, n=25)
    out = tmp_path / "run"
    assert main(["simulate", "--cells", "30", "--t-end", "2", "--out", str(out),
                 "--pressure-trace", str(path)]) == 0
    text = capsys.readouterr().out
    assert (out / "fig4a_pressure_trace.png").stat().st_size > 1000
    # the trace is the same model plus 1 kPa noise: the misfit is the noise
    rms = float(text.split("trace misfit (rms)")[1].split("kPa")[0])
    assert 0.6 < rms < 1.4
    assert "peak P_inj measured" in text and "peak P_inj model" in text
    assert main(["plot", str(out / "run.nc"), "--out", str(tmp_path / "p"),
                 "--pressure-trace", str(path)]) == 0
    assert (tmp_path / "p" / "fig4a_pressure_trace.png").exists()


def test_a_bad_trace_fails_before_the_run(tmp_path, capsys):
    path = tmp_path / "bad.csv"
    path.write_text("t_s,P_inj_Pa\n0.1,1\n0.2,2\n")
    rc = main(["simulate", "--out", str(tmp_path / "r"), "--pressure-trace", str(path)])
    assert rc == 2
    assert "has 2 numeric rows" in capsys.readouterr().err
    assert not (tmp_path / "r" / "run.nc").exists()


def test_no_figures_still_reports_the_misfit(rng, tmp_path, capsys):
    path = tmp_path / "trace.csv"
    _write_trace(rng, path, t_end=1.0, n=10)
    out = tmp_path / "run"
    assert main(["simulate", "--cells", "30", "--t-end", "1", "--out", str(out), "--no-figures",
                 "--pressure-trace", str(path)]) == 0
    assert "trace misfit (rms)" in capsys.readouterr().out
    assert not (out / "fig4a_pressure_trace.png").exists()
