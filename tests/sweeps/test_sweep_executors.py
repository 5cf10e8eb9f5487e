"""Serial, process and Dask execution with the cheap, deterministic DemoRunner."""

import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from photoporo import sweeps as sw

sys.path.insert(0, str(Path(__file__).parent))
from sweep_support import BASE, FAILING, NUM, VARY, crash_runner, stable  # noqa: E402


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
    pd.testing.assert_frame_equal(stable(serial), stable(procs), check_exact=True)
    pd.testing.assert_frame_equal(stable(serial), stable(dask), check_exact=True)


def test_scheduler_local_starts_and_closes_its_cluster():
    df = sw.sweep(BASE, {"eta_o": [29.13, 97.1]}, numerics=NUM, runner=sw.demo_runner,
                  scheduler="local", workers=1, quiet=True)
    assert list(df["status"]) == ["ok", "ok"]


def test_bad_scheduler_address_is_a_value_error(monkeypatch):
    monkeypatch.setattr(sw.executors, "SCHEDULER_TIMEOUT_S", 1.0)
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


def test_a_cluster_without_workers_is_reported_then_given_up(monkeypatch, capsys):
    """Issue 12: ``--scheduler`` at a cluster with no workers waited silently forever."""
    from distributed import LocalCluster

    monkeypatch.setattr(sw.executors, "WORKERS_NOTICE_S", 0.5)
    monkeypatch.setattr(sw.executors, "WORKERS_TIMEOUT_S", 2.0)
    with LocalCluster(n_workers=0, host="127.0.0.1", dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        with pytest.raises(ValueError, match=rf"scheduler = '{address}' has no workers after "
                                             r"2 s; start workers \(dask worker "):
            sw.sweep(BASE, {"eta_o": [29.13, 97.1]}, numerics=NUM, runner=sw.demo_runner,
                     scheduler=address, quiet=True)
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert f"the Dask scheduler {address} has no workers yet; waiting up to 2 s" in err
