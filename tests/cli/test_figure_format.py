"""``--figure-format png|pdf|svg`` on the commands that draw (photoporo.plotting.save)."""

from __future__ import annotations

from pathlib import Path

import pytest

from photoporo.cli import main

DATA = Path(__file__).resolve().parents[2] / "examples" / "data"


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    assert main(["simulate", "--cells", "20", "--t-end", "0.3", "--out", str(out), "--quiet",
                 "--figure-format", "svg"]) == 0
    return out


def test_simulate_writes_svg_figures(small_run):
    names = sorted(p.name for p in small_run.glob("fig*"))
    assert names == ["fig4_pressure_saturation.svg", "fig5b_displacement.svg",
                     "fig6b_volumetric_strain.svg", "fig8b_effective_stress.svg"]
    assert (small_run / "fig4_pressure_saturation.svg").read_bytes().startswith(b"<?xml")


def test_plot_writes_pdf_figures(small_run, tmp_path):
    assert main(["plot", str(small_run / "run.nc"), "--out", str(tmp_path),
                 "--figure-format", "pdf"]) == 0
    assert len(list(tmp_path.glob("fig*.pdf"))) == 4
    assert (tmp_path / "fig4_pressure_saturation.pdf").read_bytes().startswith(b"%PDF")


def test_classify_writes_the_phase_diagram_as_pdf(tmp_path, capsys):
    assert main(["phase-diagram", "classify", str(DATA / "experiments.csv"), "--out",
                 str(tmp_path), "--figure-format", "pdf"]) == 0
    assert (tmp_path / "experiments_phase_diagram.pdf").read_bytes().startswith(b"%PDF")
    assert "experiments_phase_diagram.pdf" in capsys.readouterr().out


def test_an_unknown_format_is_a_usage_error(tmp_path, capsys):
    assert main(["plot", "run.nc", "--figure-format", "jpeg"]) == 2
    err = capsys.readouterr().err
    assert "--figure-format" in err and "png" in err and len(err.strip().splitlines()) == 1
