"""The plane model through the CLI: ``simulate --set geometry=plane``, ``plot`` of a plane run,
``phase-diagram plane`` end to end (resumable), and bad input (exit 2, one line)."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from photoporo.cli import main

PLANE = ["--set", "geometry=plane", "--set", "cells_theta=8", "--set", "k0_heterogeneity=0.2",
         "--cells", "6", "--t-end", "0.04", "--set", "output_interval=0.02"]
PLANE_FIGURES = ("plane_invasion.png", "plane_damage.png", "plane_delta_sigma.png")


def test_simulate_plane_writes_run_summary_figures_and_redraws(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", *PLANE, "--out", str(out)]) == 0
    for name in ("run.nc", "summary.json", *PLANE_FIGURES):
        assert (out / name).is_file(), name
    s = json.loads((out / "summary.json").read_text())
    assert s["geometry"] == "plane" and s["cells_theta"] == 8
    assert s["pattern"] in ("fingering", "fracturing")
    assert s["water_balance_relative_error"] < 1e-10
    text = capsys.readouterr().out
    assert "pattern   " in text and "cells 6 x 8" in text
    # redraw into another folder, then into the run's own folder (a transaction)
    assert main(["plot", str(out / "run.nc"), "--out", str(tmp_path / "figs")]) == 0
    for name in PLANE_FIGURES:
        assert (tmp_path / "figs" / name).is_file()
    assert main(["plot", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == sorted(
        ["manifest.json", "run.nc", "summary.json", *PLANE_FIGURES])


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--set", "geometry=sphere", *PLANE[2:]], "geometry = 'sphere' is not valid; choose"),
        ([*PLANE[:2], "--set", "cells_theta=3", *PLANE[4:]], "cells_theta = 3 is out of range"),
        ([*PLANE, "--set", "fracture=maybe"], "fracture = 'maybe' is not valid"),
        ([*PLANE[:4], "--set", "k0_heterogeneity=3", *PLANE[6:]],
         "k0_heterogeneity = 3 is out of range"),
    ],
)
def test_simulate_plane_bad_input_is_one_line_and_exit_2(args, fragment, tmp_path, capsys):
    code = main(["simulate", *args, "--out", str(tmp_path / "x"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    assert fragment in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "x" / "run.nc").exists()


PHASE = ["phase-diagram", "plane", "--q-points", "2", "--sigma-points", "2", "--cells", "6",
         "--cells-theta", "8", "--t-end-factor", "0.02", "--radial-cells", "20", "--workers",
         "1", "--quiet"]


def test_phase_diagram_plane_end_to_end_and_resumes(tmp_path):
    out = tmp_path / "pd"
    assert main([*PHASE, "--out", str(out)]) == 0
    table = pd.read_csv(out / "plane_phase_diagram.csv")
    assert len(table) == 4 and set(table["status"]) == {"ok"}
    assert set(table["pattern"]) <= {"fingering", "fracturing"}
    assert sorted(table["sigma_tilde_c"].unique()) == pytest.approx([0.37, 1.66858])
    fit = json.loads((out / "plane_crossover_fit.json").read_text())
    assert fit["numerics"] == {"cells": 6, "cells_theta": 8}
    # the radial model's own crossover at the same oil: its hoop stress at the port rises
    # with the rate (docs/reproduction.md, Fig. 9b: B about 0.2), fitted over its 8 rates
    radial = fit["radial_model"]
    assert radial["cells"] == 20 and radial["cases_used"] == 8
    assert 0.05 < radial["fit"]["B"] < 0.5 and radial["fit"]["A"] > 0
    assert (out / "fig10_plane_phase_diagram.png").is_file()
    cases = sorted([*(out / "sweep" / "cases").rglob("*"),
                    *(out / "radial_sweep" / "cases").rglob("*")])
    stamps = {p: p.stat().st_mtime_ns for p in cases if p.is_file()}
    assert stamps
    # a second call resumes: every case is read back, none is run again
    assert main([*PHASE, "--out", str(out)]) == 0
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps
    assert pd.read_csv(out / "plane_phase_diagram.csv").equals(table)


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--q-points", "1"], "q_points = 1 is out of range; valid range is integers in [2, 100]"),
        (["--cells-theta", "2"], "cells_theta = 2 is out of range"),
        (["--t-end-factor", "-1"], "t_end_factor = -1.0 is out of range"),
        (["--heterogeneity", "nan"], "k0_heterogeneity = nan is not finite"),
        (["--sigma-range", "0.5", "0.2"], "sigma_range = (0.5, 0.2) is out of range"),
    ],
)
def test_phase_diagram_plane_bad_input_is_one_line_and_exit_2(args, fragment, tmp_path, capsys):
    code = main(["phase-diagram", "plane", *args, "--out", str(tmp_path / "pd"), "--quiet",
                 "--workers", "1"])
    err = capsys.readouterr().err
    assert code == 2
    assert fragment in err
    assert err.count("\n") == 1 and "Traceback" not in err
