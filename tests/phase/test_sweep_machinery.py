"""The sweep machinery with the cheap, deterministic DemoRunner."""

import fcntl
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from photoporo import sweeps as sw
from photoporo.parameters import ML_PER_MIN, Numerics, Parameters

sys.path.insert(0, str(Path(__file__).parent))
from phase_support import CountingRunner, crash_runner  # noqa: E402

BASE = Parameters.paper()
NUM = Numerics(cells=20, t_end=0.5)
VARY = {"eta_o": [29.13, 291.3], "Q": [5 * ML_PER_MIN, 50 * ML_PER_MIN, 200 * ML_PER_MIN]}
# q~ of (291.3 Pa s, 200 mL/min) is 19.6: that case raises in the runner below
FAILING = sw.DemoRunner(fail_above_q_tilde=15.0)
VOLATILE = ["wall_time_s", "from_cache"]


def _stable(df):
    return df.drop(columns=[c for c in VOLATILE if c in df.columns]).reset_index(drop=True)


# ---- expansion and ids -------------------------------------------------------------------
def test_grid_expansion_order_and_count():
    cases = sw.expand_cases(BASE, VARY, numerics=NUM, runner="r")
    assert len(cases) == 6
    assert [c.varied for c in cases[:3]] == [
        {"eta_o": 29.13, "Q": q} for q in VARY["Q"]]
    assert cases[4].params.eta_o == 291.3 and cases[4].params.Q == 50 * ML_PER_MIN
    # everything else is the base case
    assert cases[4].params.K == BASE.K and cases[4].numerics == NUM


def test_zip_list_and_numerics_variation():
    z = sw.expand_cases(BASE, {"Q": [1e-6, 2e-6], "cells": [20, 40]}, numerics=NUM,
                        runner="r", mode="zip")
    assert [(c.params.Q, c.numerics.cells) for c in z] == [(1e-6, 20), (2e-6, 40)]
    lst = sw.expand_cases(BASE, [{"Q": 1e-6}, {"eta_o": 10.0, "t_end": 1.0}, {"Q": 1e-6}],
                          numerics=NUM, runner="r")
    assert len(lst) == 2  # the duplicate is dropped
    assert lst[1].numerics.t_end == 1.0
    with pytest.raises(ValueError, match="needs lists of one length"):
        sw.expand_cases(BASE, {"Q": [1e-6, 2e-6], "cells": [20]}, numerics=NUM, runner="r",
                        mode="zip")


def test_unknown_names_are_rejected_with_the_valid_names():
    with pytest.raises(ValueError, match=r"unknown sweep name\(s\) etao; valid names are the "
                                         r"parameters Q, eta_w, eta_o, .* numerical settings "
                                         r"cells, t_end"):
        sw.sweep(BASE, {"etao": [1.0]}, numerics=NUM, runner=sw.demo_runner, workers=1)


def test_out_of_range_values_are_rejected_before_anything_runs(tmp_path):
    with pytest.raises(ValueError, match=r"eta_o = -1 Pa s is out of range"):
        sw.sweep(BASE, {"eta_o": [1.0, -1.0]}, numerics=NUM, runner=sw.demo_runner,
                 out_dir=tmp_path, workers=1)
    assert not (tmp_path / "cases").exists()


def test_case_id_depends_on_values_only_and_is_stable_across_processes():
    a = sw.case_id(BASE.replace(Q=1e-6, eta_o=10.0), NUM, "r")
    b = sw.case_id(Parameters(eta_o=10.0, Q=1e-6), Numerics(t_end=0.5, cells=20), "r")
    assert a == b and len(a) == 16
    assert sw.case_id(BASE.replace(Q=1e-6, eta_o=10.0), NUM, "other") != a
    assert sw.case_id(BASE.replace(Q=1e-6, eta_o=10.0 + 1e-12), NUM, "r") != a
    assert sw.case_id(BASE.replace(Q=1e-6, eta_o=10.0), NUM.replace(cells=21), "r") != a
    code = ("from photoporo import sweeps as sw; from photoporo.parameters import *;"
            "print(sw.case_id(Parameters(eta_o=10.0, Q=1e-6), Numerics(t_end=0.5, cells=20),"
            " 'r'))")
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, check=True).stdout.strip()
    assert out == a


def test_runner_names():
    assert sw.runner_name(sw.simulate_summary) == "photoporo.sweeps.simulate_summary"
    assert sw.runner_name(sw.DemoRunner(delay_s=1.0)) == "photoporo.sweeps.DemoRunner"
    assert "fail_above" in sw.runner_name(FAILING)


# ---- results -----------------------------------------------------------------------------
def test_serial_table_matches_the_closed_form_and_records_the_error():
    df = sw.sweep(BASE, VARY, numerics=NUM, runner=FAILING, workers=1, quiet=True)
    assert list(df["status"]) == ["ok"] * 5 + ["error"]
    ok = df[df["status"] == "ok"]
    q = ok["eta_o"] * ok["Q"] / (2 * np.pi * BASE.k0 * BASE.M * BASE.R)
    np.testing.assert_allclose(ok["q_tilde"], q, rtol=1e-14)
    np.testing.assert_allclose(ok["sigma_tilde_t_max"], 0.73 * q**0.17, rtol=1e-14)
    np.testing.assert_allclose(ok["peak_P_inj_over_K"], 2 * 0.73 * q**0.17, rtol=1e-14)
    bad = df.iloc[-1]
    assert bad["error_type"] == "FloatingPointError"
    assert "q_tilde = 19.569" in bad["error_message"]
    assert np.isnan(bad["sigma_tilde_t_max"])


def test_serial_processes_and_dask_give_identical_numbers():
    from distributed import Client, LocalCluster

    serial = sw.sweep(BASE, VARY, numerics=NUM, runner=FAILING, workers=1, quiet=True)
    procs = sw.sweep(BASE, VARY, numerics=NUM, runner=FAILING, workers=2, quiet=True)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        dask = sw.sweep(BASE, VARY, numerics=NUM, runner=FAILING, client=client, quiet=True)
    pd.testing.assert_frame_equal(_stable(serial), _stable(procs), check_exact=True)
    pd.testing.assert_frame_equal(_stable(serial), _stable(dask), check_exact=True)


def test_scheduler_local_starts_and_closes_its_cluster():
    df = sw.sweep(BASE, {"eta_o": [29.13, 97.1]}, numerics=NUM, runner=sw.demo_runner,
                  scheduler="local", workers=1, quiet=True)
    assert list(df["status"]) == ["ok", "ok"]


def test_bad_scheduler_address_is_a_value_error(monkeypatch):
    monkeypatch.setattr(sw, "SCHEDULER_TIMEOUT_S", 1.0)
    with pytest.raises(ValueError, match=r"scheduler = 'tcp://127.0.0.1:1' could not be "
                                         "reached"):
        sw.sweep(BASE, {"eta_o": [29.13, 97.1]}, numerics=NUM, runner=sw.demo_runner,
                 scheduler="tcp://127.0.0.1:1", quiet=True)


def test_a_dead_worker_is_reported_not_recorded(tmp_path):
    with pytest.warns(RuntimeWarning, match="failed in their worker"):
        df = sw.sweep(BASE, {"eta_o": [29.13, 291.3]}, numerics=NUM, runner=crash_runner,
                      workers=2, out_dir=tmp_path, quiet=True)
    assert "failed" in set(df["status"])
    recorded = sw.load_finished(tmp_path)
    failed_ids = set(df.loc[df["status"] == "failed", "case_id"])
    assert not failed_ids & set(recorded)


# ---- files and resume --------------------------------------------------------------------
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
    pd.testing.assert_frame_equal(_stable(second.iloc[[0, 2]]), _stable(first))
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
    with open(tmp_path / ".lock", "a+") as fh:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX)
        with pytest.raises(ValueError, match="is in use by another sweep"):
            sw.sweep(BASE, {"eta_o": [29.13]}, numerics=NUM, runner=sw.demo_runner,
                     workers=1, out_dir=tmp_path, quiet=True)


def test_progress_bar_counts_cases_and_starts_at_the_finished_ones(tmp_path, monkeypatch):
    calls = []

    class Bar:
        def __init__(self, **kw):
            calls.append(kw)
            self.n = kw.get("initial", 0)

        def update(self, k):
            self.n += k

        def close(self):
            calls.append({"closed_at": self.n})

    monkeypatch.setattr(sw, "progress_bar", lambda **kw: Bar(**kw))
    sw.sweep(BASE, {"eta_o": [29.13]}, numerics=NUM, runner=sw.demo_runner, workers=1,
             out_dir=tmp_path)
    sw.sweep(BASE, {"eta_o": [29.13, 97.1, 291.3]}, numerics=NUM, runner=sw.demo_runner,
             workers=1, out_dir=tmp_path)
    assert calls[0]["total"] == 1 and calls[0]["initial"] == 0 and calls[0]["unit"] == "case"
    assert calls[1] == {"closed_at": 1}
    assert calls[2]["total"] == 3 and calls[2]["initial"] == 1
    assert calls[3] == {"closed_at": 3}


def test_workers_option_validated():
    with pytest.raises(ValueError, match=r"workers = 0 is out of range; valid range is"):
        sw.sweep(BASE, {"eta_o": [29.13]}, numerics=NUM, runner=sw.demo_runner, workers=0)
