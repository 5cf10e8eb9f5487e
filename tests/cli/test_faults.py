"""Fault tests that really kill, race, fill and freeze a results folder (issue 12, section 4).

After every fault the folder holds one whole run: the manifest's checksums hold, it lists
every file, and summary.json agrees with run.nc (an independent check of the checksums).
"""

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from photoporo.cli import main
from photoporo.results import read_run
from photoporo.results_folder import MANIFEST, prepare_to_read, read_manifest, verify

BASE = ["--cells", "12", "--t-end", "0.3", "--quiet"]


def _simulate_cmd(out: Path, q: float, figures: bool = True) -> list[str]:
    return [sys.executable, "-m", "photoporo", "simulate", *BASE, "--set", f"Q={q}",
            "--out", str(out), *([] if figures else ["--no-figures"])]


def assert_one_whole_run(folder: Path) -> float:
    """The folder holds exactly the files of one run; return its Q."""
    prepare_to_read(folder)  # a kill between the swap's two renames is finished here
    run_id = verify(folder)
    assert run_id is not None
    names = set(os.listdir(folder))
    assert names == set(read_manifest(folder)["files"]) | {MANIFEST}, names
    ds = read_run(folder / "run.nc")
    s = json.loads((folder / "summary.json").read_text())
    assert s["peak_P_inj_Pa"] == ds.attrs["peak_P_inj_Pa"]
    assert s["steps"] == ds.attrs["steps"]
    return float(ds.attrs["Q"])


def _kill_at_random_moments(tmp_path: Path, kills: int, seed: int) -> set[str]:
    out = tmp_path / "run"
    t0 = time.monotonic()
    subprocess.run(_simulate_cmd(out, 1.0e-6), check=True, stderr=subprocess.DEVNULL)
    duration = time.monotonic() - t0
    assert assert_one_whole_run(out) == 1.0e-6
    rng = np.random.default_rng(seed)
    outcomes = set()
    for k in range(kills):
        q = 2.0e-6 + 1e-7 * k
        proc = subprocess.Popen(_simulate_cmd(out, q), stderr=subprocess.DEVNULL)
        time.sleep(float(rng.uniform(0.1, 1.5)) * duration)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        outcomes.add("new" if assert_one_whole_run(out) == q else "old")
    # the next run cleans every leftover of the killed ones
    subprocess.run(_simulate_cmd(out, 3.0e-6, figures=False), check=True,
                   stderr=subprocess.DEVNULL)
    assert assert_one_whole_run(out) == 3.0e-6
    assert sorted(p for p in os.listdir(tmp_path) if p.startswith(".run.")) == []
    return outcomes


def test_simulate_killed_at_random_moments_leaves_one_whole_run(tmp_path):
    """3 SIGKILLs at uniformly random moments of a run (20 in the slow variant)."""
    _kill_at_random_moments(tmp_path, kills=3, seed=12)


@pytest.mark.slow
def test_simulate_killed_twenty_times(tmp_path):
    outcomes = _kill_at_random_moments(tmp_path, kills=20, seed=20)
    assert outcomes == {"old", "new"}  # kills fell both before and after the swap


def test_two_simulate_runs_into_one_folder(tmp_path, capsys):
    out = tmp_path / "run"
    proc = subprocess.Popen(_simulate_cmd(out, 2.0e-6), stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not list(tmp_path.glob(".run.new-*")):  # the first run holds the lock
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.01)
    code = main(["simulate", *BASE, "--no-figures", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "is in use by another photoporo run" in err
    assert proc.wait(timeout=120) == 0
    assert assert_one_whole_run(out) == 2.0e-6


@contextlib.contextmanager
def _tmpfs(path: Path, *options: str):
    """A small tmpfs at ``path`` (root and a machine that allows mounts), else skip."""
    path.mkdir(exist_ok=True)
    if os.geteuid() != 0:
        pytest.skip("needs root to mount a tmpfs")
    opts = ",".join(("size=1m", *options))
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", opts, "tmpfs", str(path)],
                          capture_output=True, check=False)
    if proc.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {proc.stderr.decode().strip()}")
    try:
        yield path
    finally:
        subprocess.run(["umount", "-l", str(path)], check=False)


def test_a_full_disk_keeps_the_old_run_and_says_so(tmp_path, capsys):
    with _tmpfs(tmp_path / "disk", "size=160k") as disk:
        out = disk / "run"
        assert main(["simulate", *BASE, "--no-figures", "--out", str(out)]) == 0
        old = assert_one_whole_run(out)
        capsys.readouterr()
        code = main(["simulate", *BASE, "--set", "Q=2e-6", "--out", str(out)])
        err = capsys.readouterr().err
        assert code == 1 and err.count("\n") == 1 and "Traceback" not in err
        assert "No space left on device" in err or "HDF error" in err, err
        assert assert_one_whole_run(out) == old
        assert sorted(os.listdir(disk)) == ["run"]


def test_a_read_only_folder_is_one_line_exit_1(tmp_path, capsys):
    with _tmpfs(tmp_path / "ro") as ro:
        assert main(["simulate", *BASE, "--no-figures", "--out", str(ro / "run")]) == 0
        old = assert_one_whole_run(ro / "run")
        subprocess.run(["mount", "-o", "remount,ro", str(ro)], check=True)
        capsys.readouterr()
        for out in (ro / "run", ro / "new"):
            code = main(["simulate", *BASE, "--no-figures", "--out", str(out)])
            err = capsys.readouterr().err
            assert code == 1 and err.count("\n") == 1, err
            assert "Read-only file system" in err and "Traceback" not in err
        assert main(["plot", str(ro / "run" / "run.nc")]) == 1
        assert "Read-only file system" in capsys.readouterr().err
        assert assert_one_whole_run(ro / "run") == old
