"""The local process pool (photoporo.sweeps.processes) and the serial-or-pool plan
(photoporo.sweeps.executors)."""

import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from photoporo import sweeps as sw
from photoporo.sweeps import executors, processes

sys.path.insert(0, str(Path(__file__).parent))
from sweep_support import BASE, NUM, stable  # noqa: E402

LINUX = sys.platform.startswith("linux")


@pytest.mark.skipif(not LINUX, reason="fork is used on Linux only")
def test_fork_only_without_other_threads():
    code = ("from photoporo.sweeps import processes; from photoporo import progress;"
            "progress.progress_bar(total=1, desc='x', quiet=True).close();"  # tqdm's monitor
            "print(processes.start_method())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "fork"
    stop = threading.Event()
    t = threading.Thread(target=stop.wait, daemon=True)
    t.start()
    try:
        assert processes.start_method() == "forkserver"
    finally:
        stop.set()
        t.join()


def test_chunk_size():
    assert processes.chunk_size(100, 2, None) == 1  # nothing measured yet
    assert processes.chunk_size(100, 2, 1.0) == 1  # long cases one at a time
    assert processes.chunk_size(100, 2, 0.01) == 13  # 0.25 s of work, <= 100 / (4 x 2)
    assert processes.chunk_size(1000, 2, 0.01) == 25
    assert processes.chunk_size(3, 2, 1e-9) == 1


def test_pool_pays_only_when_the_saving_beats_the_start():
    assert not executors.pool_pays(0.01, 10, 2, "fork")
    assert executors.pool_pays(10.0, 10, 2, "fork")
    assert not executors.pool_pays(2.0, 10, 2, "spawn")  # 1.5 + 1.0 > 0.9 x 2.0
    assert executors.pool_pays(10.0, 10, 2, "spawn")
    assert not executors.pool_pays(10.0, 1, 2, "fork")  # one case: one worker


def test_case_cost_grows_with_cells_and_bound_steps():
    short, = sw.expand_cases(BASE, {"cells": [20]}, numerics=NUM, runner="r")
    fine, = sw.expand_cases(BASE, {"cells": [200]}, numerics=NUM, runner="r")
    long, = sw.expand_cases(BASE, {"t_end": [50.0], "dt_max": [0.05]}, numerics=NUM, runner="r")
    assert executors.case_cost(fine) > executors.case_cost(short)
    assert executors.case_cost(long) > executors.case_cost(short)
    # 20 cells: (450 + 20) x (4 x 20 + 100 + t_end / dt_max)
    assert executors.case_cost(long) == pytest.approx(470 * (180 + 1000), rel=1e-12)


def test_auto_runs_short_sweeps_here():
    df = sw.sweep(BASE, {"eta_o": [29.13 + i for i in range(20)]}, numerics=NUM,
                  runner=sw.DemoRunner(dataset=False), quiet=True)
    assert df.attrs["executor"].startswith("serial (a pool would not pay")
    assert (df["status"] == "ok").all()


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2 if hasattr(os, "sched_getaffinity")
                    else (os.cpu_count() or 1) < 2, reason="needs 2 CPUs")
def test_auto_uses_a_pool_when_it_pays_and_gives_the_serial_numbers():
    runner = sw.DemoRunner(delay_s=0.6)  # 10 x 0.6 s of "work": pays for any start method
    vary = {"eta_o": [29.13 + i for i in range(10)]}
    auto = sw.sweep(BASE, vary, numerics=NUM, runner=runner, quiet=True)
    assert "then processes x2" in auto.attrs["executor"], auto.attrs["executor"]
    serial = sw.sweep(BASE, vary, numerics=NUM, runner=sw.demo_runner, workers=1, quiet=True)
    assert stable(auto).equals(stable(serial))


def test_chunked_pool_returns_every_case_once():
    vary = {"eta_o": [29.13 + i for i in range(40)]}
    df = sw.sweep(BASE, vary, numerics=NUM, runner=sw.demo_runner, workers=2, quiet=True)
    assert df.attrs["executor"].startswith("processes x2")
    assert (df["status"] == "ok").all() and df["case_id"].is_unique and len(df) == 40
