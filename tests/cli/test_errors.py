"""The error policy on the failures of issue 12, section 2: one line, exit 2 or 1, no traceback.

Every case here printed a traceback, or was silently accepted, before; each asserts the exit
code, that stderr is exactly one line without "Traceback", and a fragment naming the culprit.
"""

import os
import shutil

import numpy as np
import pytest
import xarray as xr

from photoporo.cli import main

FAST = ["--cells", "10", "--t-end", "0.2", "--quiet", "--no-figures"]


def _fails(argv, code, fragment, capsys):
    assert main([str(a) for a in argv]) == code
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.endswith("\n"), err
    assert "Traceback" not in err
    assert err.startswith("photoporo: error: ")
    assert fragment in err, err
    return err


@pytest.fixture(scope="module")
def good_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("good") / "run"
    assert main(["simulate", *FAST, "--out", str(out)]) == 0
    return out / "run.nc"


def _bad_runs(good: str, folder):
    """Files that are not whole runs, each in a folder of its own (as a user would have)."""
    ds = xr.open_dataset(good).load()
    raw = open(good, "rb").read()

    def put(name, writer):
        path = folder / name / "run.nc"
        path.parent.mkdir()
        writer(path)
        return path

    nan = ds.copy(deep=True)
    for v in nan.data_vars.values():
        v.values[...] = np.nan
    no_attr = ds.copy()
    no_attr.attrs.pop("parameters")
    return {
        "truncated": (put("truncated", lambda p: p.write_bytes(raw[:3000])),
                      "is not a readable netCDF file"),
        "text": (put("text", lambda p: p.write_text("hello\n")), "is not a readable netCDF"),
        "empty": (put("empty", lambda p: p.write_bytes(b"")), "is not a readable netCDF"),
        "missing variable": (put("novar", lambda p: ds.drop_vars("p").to_netcdf(p)),
                             "lacks the variables p"),
        "missing attribute": (put("noattr", lambda p: no_attr.to_netcdf(p)),
                              "lacks the attributes parameters"),
        "no time step": (put("not", lambda p: ds.isel(t=slice(0, 0)).to_netcdf(
            p, unlimited_dims=["t"])), "holds 0 output times"),
        "all NaN": (put("nan", lambda p: nan.to_netcdf(p)), "not finite numbers"),
        # a results folder stands for its run.nc (plot and compare take either)
        "a folder without run.nc": (_mkdir(folder / "no_run"), "is a folder without run.nc"),
    }


def _mkdir(path):
    path.mkdir(exist_ok=True)
    return path


def test_plot_refuses_bad_files_with_one_line(good_run, tmp_path, capsys):
    for _case, (path, fragment) in _bad_runs(str(good_run), tmp_path).items():
        _fails(["plot", path, "--out", tmp_path / "figs"], 2, fragment, capsys)
    assert not (tmp_path / "figs").exists()


def test_plot_refuses_a_folder_that_mixes_runs(good_run, tmp_path, capsys):
    folder = tmp_path / "run"
    shutil.copytree(good_run.parent, folder)
    (folder / "summary.json").write_text("{}\n")
    _fails(["plot", folder / "run.nc"], 2, "summary.json differs from the file of run", capsys)
    shutil.copy(folder / "run.nc", tmp_path / "other.nc")
    with open(folder / "run.nc", "ab") as fh:
        fh.write(b"\0")
    _fails(["plot", folder / "run.nc", "--out", tmp_path / "f"], 2, "run.nc differs", capsys)
    _fails(["plot", good_run, "--out", folder], 2, "is the folder of another run", capsys)


@pytest.mark.parametrize(
    ("toml", "fragment"),
    [
        ("parameters = 5\n", "parameters in "),
        ("numerics = 5\n", "numerics in "),
        ("[numerics]\noutput_times = 0.5\n",
         "output_times = 0.5 is not a list of times (in case.toml)"),
        ("[numerics]\noutput_times = [[0.1]]\n", "output_times = [0.1] is not a number"),
        ("[numerics]\noutput_times = [true]\n", "output_times = True is not a number"),
        ("[[parameters]]\nQ = 1e-6\n", "is an array of tables"),
        ("[parameters]\nQ = true\n", "Q = True is not a number"),
        ("[parameters]\neta_o = 'thick'\n", "eta_o = 'thick' is not a number"),
        ("[numerics]\ncells = true\n", "cells = True is not an integer"),
        ("[numerics]\noutput_interval = 1e-9\n", "would take 122 TiB of memory"),
        ("[parameters]\na_w = 0.5\n", "a_w = 0.5 is out of range; valid range is [1, inf)"),
        ("[parameters]\nQ = \n", "is not valid TOML"),
        ("[oops]\nQ = 1\n", "unknown table [oops]"),
    ],
)
def test_case_file_values_of_the_wrong_type(toml, fragment, tmp_path, capsys):
    cfg = tmp_path / "case.toml"
    cfg.write_text(toml)
    _fails(["simulate", "--config", cfg, *FAST, "--out", tmp_path / "o"], 2, fragment, capsys)
    assert not (tmp_path / "o").exists()


def test_config_that_is_a_folder_or_not_utf8_or_unreadable(tmp_path, capsys, monkeypatch):
    _fails(["simulate", "--config", tmp_path, "--out", tmp_path / "o"], 2, "is a folder", capsys)
    bad = tmp_path / "latin1.toml"
    bad.write_bytes("[parameters]\n# r\xe9sum\xe9\n".encode("latin-1"))
    err = _fails(["simulate", "--config", bad, "--out", tmp_path / "o"], 2, "is not UTF-8",
                 capsys)
    assert "latin1.toml" in err
    locked = tmp_path / "locked.toml"
    locked.write_text("[parameters]\n")

    def denied(*args, **kwargs):
        raise PermissionError(13, "Permission denied", str(locked))

    monkeypatch.setattr("pathlib.Path.read_text", denied)  # root reads any file: simulate it
    _fails(["simulate", "--config", locked, "--out", tmp_path / "o"], 2, "cannot be read",
           capsys)


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--t-end", "1e9"], "2e+10 output times would take"),
        (["--t-end", "1e-13"], "t_end = 1e-13 s is out of range; valid range is [dt_min"),
        (["--set", "output_interval=1e-9"], "output times would take"),
        (["--set", "output_times=true"], "is not a valid comma-separated list of times"),
        (["--set", "a_o=0.3"], "a_o = 0.3 is out of range"),
        (["--set", "Q=nan"], "Q = nan is not finite"),
        (["--set", "Q=inf"], "Q = inf is not finite"),
        (["--set", "na\nme\x1b[31m=3"], "unknown name na\\nme\\x1b[31m in --set"),
    ],
)
def test_simulate_bad_values(args, fragment, tmp_path, capsys):
    _fails(["simulate", *args, "--quiet", "--out", tmp_path / "o"], 2, fragment, capsys)


def test_out_naming_a_file_or_a_foreign_folder(tmp_path, capsys):
    (tmp_path / "afile").write_text("x")
    _fails(["simulate", *FAST, "--out", tmp_path / "afile"], 2, "is a file", capsys)
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "thesis.tex").write_text("x")
    _fails(["simulate", *FAST, "--out", tmp_path / "mine"], 2,
           "holds files no photoporo run wrote ('thesis.tex')", capsys)
    assert (tmp_path / "mine" / "thesis.tex").read_text() == "x"


def test_out_the_current_folder_is_refused(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _fails(["simulate", *FAST, "--out", "."], 2, "is the current folder", capsys)


def test_os_errors_are_one_line_exit_1(tmp_path, capsys, monkeypatch):
    """A write failure deep inside (here ENOSPC from the netCDF writer) is exit 1, one line."""
    def full(path, writer):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("photoporo.results.write_atomic", full)
    _fails(["simulate", *FAST, "--out", tmp_path / "o"], 1, "No space left on device", capsys)
    assert sorted(os.listdir(tmp_path)) == []  # nothing left behind, not even the lock


def test_netcdf_hdf_error_is_one_line_exit_1(tmp_path, capsys, monkeypatch):
    def hdf(path, writer):
        raise RuntimeError("NetCDF: HDF error")

    monkeypatch.setattr("photoporo.results.write_atomic", hdf)
    _fails(["simulate", *FAST, "--out", tmp_path / "o"], 1, "NetCDF: HDF error; is the disk",
           capsys)


def test_unexpected_error_is_one_line_and_debug_shows_the_traceback(tmp_path, capsys,
                                                                    monkeypatch):
    def boom(*args, **kwargs):
        raise KeyError("surprise")

    monkeypatch.setattr("photoporo.model.simulate", boom)
    _fails(["simulate", *FAST, "--out", tmp_path / "o"], 1, "internal error KeyError", capsys)
    with pytest.raises(KeyError):
        main(["simulate", *FAST, "--out", str(tmp_path / "o"), "--debug"])


def test_convergence_error_is_exit_1(tmp_path, capsys):
    _fails(["simulate", "--cells", "10", "--t-end", "0.1", "--set", "max_newton_iterations=1",
            "--set", "newton_tol=1e-30", "--set", "dt_min=1e-6", "--quiet", "--out",
            tmp_path / "o"], 1, "dt_min", capsys)
    assert not (tmp_path / "o").exists()


def _csv(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_csv_tables_header_only_duplicated_or_boolean(tmp_path, capsys):
    header = _csv(tmp_path, "h.csv", "eta_o_Pa_s,Q_mL_min,C,regime\n")
    _fails(["phase-diagram", "classify", header], 2, "holds a header but no data rows", capsys)
    dup = _csv(tmp_path, "d.csv", "eta_o_Pa_s,Q_mL_min,C,C\n1,2,0.01,0.02\n")
    _fails(["phase-diagram", "classify", dup], 2, "names the column 'C' more than once",
           capsys)
    boolean = _csv(tmp_path, "b.csv", "eta_o_Pa_s,Q_mL_min,C,regime\ntrue,50,0.01,fingering\n")
    _fails(["phase-diagram", "classify", boolean], 2, "column eta_o_Pa_s holds 'true'", capsys)
    empty = _csv(tmp_path, "e.csv", "")
    _fails(["phase-diagram", "tensile", empty, "--out", tmp_path / "o"], 2, "is empty", capsys)
    _fails(["calibrate", tmp_path, "--table", header, "--pixel-size-m", "1e-4", "--out",
            tmp_path / "o"], 2, "no data rows", capsys)


def test_experiment_arguments(tmp_path, capsys):
    positions = _csv(tmp_path, "p.csv", "frame,x_px,y_px\n")
    base = ["--pixel-size-m", "1e-4", "--frame-rate-hz", "10", "--particle-diameter-m", "2e-3",
            "--out", tmp_path / "o"]
    _fails(["analyze", positions, *base, "--memory", "-3"], 2, "'-3' is not an integer >= 0",
           capsys)
    _fails(["analyze", positions, *base], 2, "holds a header but no data rows", capsys)


def test_snapshot_frames_outside_the_set(tmp_path, capsys):
    imageio = pytest.importorskip("imageio.v3")
    frames = tmp_path / "frames"
    frames.mkdir()
    for i in range(3):
        imageio.imwrite(frames / f"f{i:03d}.png", np.zeros((16, 16), dtype=np.uint8))
    _fails(["analyze", frames, "--pixel-size-m", "1e-4", "--frame-rate-hz", "10",
            "--particle-diameter-m", "2e-3", "--snapshot-frames", "0,99", "--out",
            tmp_path / "o"], 2, "--snapshot-frames = [99] are not frames of the set; valid "
           "frames are 0..2", capsys)
