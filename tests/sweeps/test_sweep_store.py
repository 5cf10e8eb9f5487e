"""The sweep folder: records, resume, datasets, the lock (photoporo.sweeps.store)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from photoporo import sweeps as sw

sys.path.insert(0, str(Path(__file__).parent))
from sweep_support import BASE, FAILING, NUM, VARY, CountingRunner, ExtraResultsRunner, stable  # noqa: E402


def test_resume_computes_only_new_cases_and_keeps_old_files(tmp_path):
    log = tmp_path / "calls.txt"
    runner = CountingRunner(log)
    out = tmp_path / "out"
    first = sw.sweep(BASE, {"eta_o": [29.13, 291.3]}, numerics=NUM, runner=runner, workers=1,
                     out_dir=out, quiet=True)
    assert len(log.read_text().splitlines()) == 2
    files = {p.name: p.read_bytes() for p in (out / "cases").glob("*.json")}
    assert set(files) == {f"{c}.json" for c in first["case_id"]}
    second = sw.sweep(BASE, {"eta_o": [29.13, 97.1, 291.3]}, numerics=NUM, runner=runner,
                      workers=1, out_dir=out, quiet=True)
    assert len(log.read_text().splitlines()) == 3  # one new call
    assert list(second["from_cache"]) == [True, False, True]
    for name, content in files.items():
        assert (out / "cases" / name).read_bytes() == content
    pd.testing.assert_frame_equal(stable(second.iloc[[0, 2]]), stable(first))
    table = pd.read_csv(out / "results.csv")
    assert list(table["case_id"]) == list(second["case_id"])
    manifest = json.loads((out / "manifest.json").read_text())
    assert [c["case_id"] for c in manifest["cases"]] == list(second["case_id"])
    assert manifest["varied_names"] == ["eta_o"]


def test_errors_are_finished_cases_unless_retried(tmp_path):
    sw.sweep(BASE, VARY, numerics=NUM, runner=FAILING, workers=1, out_dir=tmp_path, quiet=True)
    rec = sw.load_finished(tmp_path)
    assert sorted(r["status"] for r in rec.values()) == ["error"] + ["ok"] * 5
    again = sw.sweep(BASE, VARY, numerics=NUM, runner=FAILING, workers=1, out_dir=tmp_path,
                     quiet=True)
    assert again["from_cache"].all()
    retried = sw.sweep(BASE, VARY, numerics=NUM, runner=FAILING, workers=1, out_dir=tmp_path,
                       quiet=True, retry_errors=True)
    assert list(retried["from_cache"]) == [True] * 5 + [False]


def test_keep_datasets_writes_netcdf_and_returns_them(tmp_path):
    df = sw.sweep(BASE, {"eta_o": [29.13, 291.3]}, numerics=NUM, runner=sw.demo_runner,
                  workers=1, out_dir=tmp_path, keep_datasets=True, quiet=True)
    for _, row in df.iterrows():
        assert (tmp_path / "cases" / row["dataset_file"]).exists()
        P = row["dataset"]["P_inj"].values
        assert P[-1] == pytest.approx(2 * row["max_hoop_effective_stress_Pa"] * (1 - np.exp(-1)))
    again = sw.sweep(BASE, {"eta_o": [29.13, 291.3]}, numerics=NUM, runner=sw.demo_runner,
                     workers=1, out_dir=tmp_path, keep_datasets=True, quiet=True)
    assert again["from_cache"].all()
    assert again["dataset"][0].equals(df["dataset"][0])


def test_without_out_dir_nothing_is_written(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    df = sw.sweep(BASE, {"eta_o": [29.13]}, numerics=NUM, runner=sw.demo_runner, workers=1,
                  keep_datasets=True, quiet=True)
    assert df["dataset"][0] is not None
    assert list(tmp_path.iterdir()) == []


def test_a_folder_in_use_is_refused(tmp_path):
    tmp_path.mkdir(exist_ok=True)
    from filelock import FileLock

    with FileLock(tmp_path / ".lock"):
        with pytest.raises(ValueError, match="is in use by another sweep"):
            sw.sweep(BASE, {"eta_o": [29.13]}, numerics=NUM, runner=sw.demo_runner,
                     workers=1, out_dir=tmp_path, quiet=True)


def test_import_and_lock_do_not_need_fcntl(tmp_path):
    """The lock is portable (filelock): ``import photoporo`` and a locked sweep work where
    ``fcntl`` does not exist (simulated by blocking its import)."""
    code = ("import sys; sys.modules['fcntl'] = None\n"
            "import photoporo\n"
            "from photoporo import sweeps as sw\n"
            "from photoporo.parameters import Numerics, Parameters\n"
            "sw.sweep(Parameters.paper(), {'eta_o': [29.13]}, numerics=Numerics(cells=20, "
            f"t_end=0.5), runner=sw.demo_runner, workers=1, out_dir={str(tmp_path)!r}, "
            "quiet=True)\n")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    assert (tmp_path / "results.csv").exists()


def test_results_csv_keeps_one_column_order_across_resumes(tmp_path):
    """Fresh records keep the runner's key order, records read back are sorted: the table
    must not depend on which rows came from an earlier run."""
    runner = ExtraResultsRunner()
    sw.sweep(BASE, {"eta_o": [29.13]}, numerics=NUM, runner=runner, workers=1, out_dir=tmp_path,
             quiet=True)
    first = (tmp_path / "results.csv").read_text().splitlines()[0]
    df = sw.sweep(BASE, {"eta_o": [29.13, 97.1, 291.3]}, numerics=NUM, runner=runner, workers=1,
                  out_dir=tmp_path, quiet=True)
    assert list(df["from_cache"]) == [True, False, False]
    assert (tmp_path / "results.csv").read_text().splitlines()[0] == first
    cols = first.split(",")
    assert cols[:3] == ["case_id", "status", "from_cache"]
    assert cols[-6:] == ["alpha_extra", "zeta_extra", "error_type", "error_message", "warnings",
                         "dataset_file"]
    assert list(df["zeta_extra"]) == [29.13, 97.1, 291.3]


def test_resume_refuses_case_files_of_another_format_or_with_other_inputs(tmp_path):
    log = tmp_path / "calls.txt"
    runner = CountingRunner(log)
    out = tmp_path / "out"
    first = sw.sweep(BASE, {"eta_o": [29.13, 97.1, 291.3]}, numerics=NUM, runner=runner,
                     workers=1, out_dir=out, quiet=True)
    old, edited = (out / "cases" / f"{cid}.json" for cid in first["case_id"][:2])
    rec = json.loads(old.read_text())
    rec["format"] = sw.CASE_FORMAT - 1  # a file of an earlier format version
    old.write_text(json.dumps(rec))
    rec = json.loads(edited.read_text())
    rec["inputs"]["numerics"]["output_times"] = [0.1]  # computed for other outputs
    edited.write_text(json.dumps(rec))
    log.write_text("")
    with pytest.warns(RuntimeWarning, match=r"2 case file\(s\) in .* are not reused \(another "
                                             r"format version than \d+, or inputs that do not "
                                             r"match the id\)"):
        again = sw.sweep(BASE, {"eta_o": [29.13, 97.1, 291.3]}, numerics=NUM, runner=runner,
                         workers=1, out_dir=out, quiet=True)
    assert list(again["from_cache"]) == [False, False, True]
    assert len(log.read_text().splitlines()) == 2
    assert json.loads(old.read_text())["format"] == sw.CASE_FORMAT  # rewritten
    assert sw.load_finished(out).keys() == set(first["case_id"])


def test_sweep_files_get_the_permissions_of_the_umask(tmp_path):
    """Issue 12: every file a sweep writes gets what the umask gives a new file (0644 for 022;
    files written through photoporo.files and the lock)."""
    old = os.umask(0o022)
    try:
        sw.sweep(BASE, {"eta_o": [29.13]}, numerics=NUM, runner=sw.demo_runner, workers=1,
                 out_dir=tmp_path, keep_datasets=True, quiet=True)
    finally:
        os.umask(old)
    files = [tmp_path / "manifest.json", tmp_path / "results.csv",
             *(tmp_path / "cases").iterdir()]
    assert len(files) == 4  # the record and the Dataset of the case
    assert not (tmp_path / ".lock").exists()  # removed when the sweep ends
    assert {p.name: oct(p.stat().st_mode & 0o777) for p in files} == {
        p.name: "0o644" for p in files}


def test_a_self_consistent_case_file_of_another_format_is_refused(tmp_path):
    """A case file written by another format version, with an id that is right *for that
    version* (its stored inputs hashed with its own format), is refused and named: the format
    check is not left to the id alone (a mutation test that dropped it, and hashed with the
    file's own format, went unseen: such a file was silently kept by load_finished)."""
    out = tmp_path / "out"
    first = sw.sweep(BASE, {"eta_o": [29.13, 291.3]}, numerics=NUM,
                     runner=CountingRunner(tmp_path / "calls.txt"), workers=1, out_dir=out,
                     quiet=True)
    rec = json.loads((out / "cases" / f"{first['case_id'][0]}.json").read_text())
    rec["format"] = sw.CASE_FORMAT + 1
    rec["case_id"] = sw.cases.inputs_id(rec["inputs"], sw.CASE_FORMAT + 1)
    (out / "cases" / f"{rec['case_id']}.json").write_text(json.dumps(rec))
    refused = []
    done = sw.load_finished(out, refused=refused)
    assert set(done) == set(first["case_id"])
    assert refused == [f"{rec['case_id']}.json"]


def test_extra_result_columns_are_alphabetical_whatever_the_string_hash():
    """make_table orders the results beyond RESULT_COLUMNS alphabetically. With eight extra
    names given out of order, a table in set (string-hash) order, which changes from process
    to process and so between a sweep and its resume, passes with odds 1/8! = 2.5e-5 (the
    resume test has two extra names: odds 1/2, so a mutation test slipped through)."""
    from photoporo.sweeps.store import RESULT_COLUMNS, TRAILING_COLUMNS, make_table

    extras = ["kappa", "beta", "zeta", "alpha", "mu", "eta", "delta", "gamma"]
    row = {"case_id": "c", "status": "ok", **{k: 0.0 for k in RESULT_COLUMNS},
           **{k: 1.0 for k in extras}, **{k: "" for k in TRAILING_COLUMNS}}
    table = make_table([row, dict(reversed(list(row.items())))])
    assert list(table.columns) == ["case_id", "status", *RESULT_COLUMNS, *sorted(extras),
                                   *TRAILING_COLUMNS]


def test_a_case_whose_dataset_file_was_lost_is_recomputed(tmp_path):
    """With keep_datasets, a finished case whose cases/<id>.nc is gone is run again (its
    record alone cannot give the Dataset back); the other case comes from the folder."""
    log = tmp_path / "calls.txt"
    runner = CountingRunner(log)
    out = tmp_path / "out"
    first = sw.sweep(BASE, {"eta_o": [29.13, 291.3]}, numerics=NUM, runner=runner, workers=1,
                     out_dir=out, keep_datasets=True, quiet=True)
    (out / "cases" / first["dataset_file"][1]).unlink()
    log.write_text("")
    again = sw.sweep(BASE, {"eta_o": [29.13, 291.3]}, numerics=NUM, runner=runner, workers=1,
                     out_dir=out, keep_datasets=True, quiet=True)
    assert list(again["from_cache"]) == [True, False]
    assert len(log.read_text().splitlines()) == 1
    assert (out / "cases" / first["dataset_file"][1]).exists()
    assert again["dataset"][1] is not None
