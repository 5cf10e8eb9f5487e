"""The runners (photoporo.sweeps.runners): their names, and sweeps with the real simulator at
very small cost (20 cells, 0.5 s of injection)."""

import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from photoporo import sweeps as sw
from photoporo.parameters import ML_PER_MIN, Numerics, Parameters

sys.path.insert(0, str(Path(__file__).parent))
from sweep_support import FAILING, stable  # noqa: E402


def test_runner_names():
    assert sw.runner_name(sw.simulate_summary) == "photoporo.sweeps.simulate_summary"
    assert sw.runner_name(sw.DemoRunner(delay_s=1.0)) == "photoporo.sweeps.DemoRunner"
    assert "fail_above" in sw.runner_name(FAILING)


# ---- the real simulator ------------------------------------------------------------------
NUM_REAL = Numerics(cells=20, t_end=0.5, output_interval=0.1)
VARY_REAL = {"eta_o": [29.13, 291.3], "Q": [50 * ML_PER_MIN, 200 * ML_PER_MIN]}
VOLATILE_REAL = ["wall_time_s", "kernel_load_s", "from_cache", "dataset", "dataset_file"]


@pytest.mark.slow  # > 10 s; the default set keeps a faster test of the same kind
def test_real_serial_processes_and_dask_identical(tmp_path):
    from distributed import Client, LocalCluster

    base = Parameters.paper()
    serial = sw.sweep(base, VARY_REAL, numerics=NUM_REAL, workers=1, quiet=True,
                      keep_datasets=True, out_dir=tmp_path / "serial")
    procs = sw.sweep(base, VARY_REAL, numerics=NUM_REAL, workers=2, quiet=True)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        dask = sw.sweep(base, VARY_REAL, numerics=NUM_REAL, client=client, quiet=True)
    assert (serial["status"] == "ok").all(), serial["error_message"].tolist()
    ref = stable(serial, VOLATILE_REAL)
    pd.testing.assert_frame_equal(ref, stable(procs, VOLATILE_REAL), check_exact=True)
    pd.testing.assert_frame_equal(ref, stable(dask, VOLATILE_REAL), check_exact=True)

    # the table agrees with each kept run: the hoop stress is the port series' maximum
    for _, row in serial.iterrows():
        ds = row["dataset"]
        assert float(ds["sigma_tt_eff_port_series"].max()) == pytest.approx(
            row["max_hoop_effective_stress_Pa"], rel=1e-12)
        assert float(ds["P_inj_series"].max()) == pytest.approx(row["peak_P_inj_Pa"],
                                                                rel=1e-12)
        assert row["sigma_tilde_t_max"] == pytest.approx(
            row["max_hoop_effective_stress_Pa"] / row["K"], rel=1e-15)
        assert row["q_tilde"] == pytest.approx(
            row["eta_o"] * row["Q"] / (2 * np.pi * row["k0"] * row["M"] * row["R"]), rel=1e-14)
        assert (tmp_path / "serial" / "cases" / row["dataset_file"]).exists()
    # a faster injection builds a larger hoop stress at the same oil
    by = serial.set_index(["eta_o", "Q"])["sigma_tilde_t_max"]
    assert by[(291.3, 200 * ML_PER_MIN)] > by[(291.3, 50 * ML_PER_MIN)]


def test_real_failure_is_recorded_not_fatal():
    """A case the model cannot run (dt_min too large to converge) is an error row."""
    num = NUM_REAL.replace(dt_min=1e-4, dt_initial=1e-4, dt_max=1e-4, max_newton_iterations=1,
                      max_coupling_iterations=1, newton_tol=1e-300)
    df = sw.sweep(Parameters.paper(), {"eta_o": [29.13]}, numerics=num, workers=1, quiet=True)
    row = df.iloc[0]
    if row["status"] == "ok":
        pytest.skip("the simulator converged even with these settings")
    assert row["status"] == "error" and row["error_type"]
