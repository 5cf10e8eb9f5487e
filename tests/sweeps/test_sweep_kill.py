"""A sweep killed with SIGKILL midway loses no finished case and leaves no corrupt file;
rerunning the same command computes only the rest."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from photoporo import sweeps as sw

sys.path.insert(0, str(Path(__file__).parent))
from sweep_support import CountingRunner  # noqa: E402

N_CASES = 12
TOML = """
[sweep]
runner = "demo"
demo_delay_s = {delay}

[numerics]
cells = 20
t_end = 0.5

[vary]
eta_o = {{ logspace = [29.13, 291.3], num = {n} }}
"""


def _wait_for_cases(folder: Path, at_least: int, proc, timeout: float = 60.0) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if folder.is_dir() and len(list(folder.glob("*.json"))) >= at_least:
            return
        if proc.poll() is not None:
            pytest.fail(f"the sweep ended before it was killed: {proc.stderr.read()}")
        time.sleep(0.02)
    pytest.fail("the sweep did not finish enough cases in time")


def _check_no_corrupt_file(out: Path) -> dict[str, dict]:
    """Every file under a final name is complete; returns the finished records."""
    records = {}
    for p in (out / "cases").iterdir():
        if p.name.startswith("."):  # temporary names, never renamed
            assert p.name.endswith(".part")
            continue
        assert p.suffix == ".json"
        rec = json.loads(p.read_text())  # raises on a truncated file
        assert rec["case_id"] == p.stem and rec["status"] == "ok"
        records[p.stem] = rec
    if (out / "manifest.json").exists():
        json.loads((out / "manifest.json").read_text())
    return records


def _run_cli_sweep(config: Path, out: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "photoporo.cli", "sweep", "--config", str(config),
         "--out", str(out), "--quiet", *extra],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)


def test_sigkill_serial_cli_sweep_then_resume(tmp_path):
    config = tmp_path / "sweep.toml"
    config.write_text(TOML.format(delay=0.3, n=N_CASES))
    out = tmp_path / "out"
    proc = _run_cli_sweep(config, out, "--workers", "1")
    try:
        _wait_for_cases(out / "cases", 3, proc)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == -signal.SIGKILL
    before = _check_no_corrupt_file(out)
    assert 3 <= len(before) < N_CASES
    contents = {cid: (out / "cases" / f"{cid}.json").read_bytes() for cid in before}
    assert not (out / "results.csv").exists()  # it really died midway

    # rerun the same command (no delay now: the delay is not part of the case id)
    config.write_text(TOML.format(delay=0.0, n=N_CASES))
    proc = _run_cli_sweep(config, out, "--workers", "1")
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 0, stderr
    assert f"{len(before)} from earlier runs, {N_CASES - len(before)} computed now" in stdout
    after = _check_no_corrupt_file(out)
    assert len(after) == N_CASES
    for cid, content in contents.items():  # finished cases untouched
        assert (out / "cases" / f"{cid}.json").read_bytes() == content
    assert not list((out / "cases").glob(".*.part"))


KILL_SCRIPT = """
import sys
sys.path.insert(0, {support!r})
from sweep_support import CountingRunner
from photoporo import sweeps as sw
from photoporo.parameters import Numerics, Parameters
if __name__ == "__main__":
    runner = CountingRunner({log!r})
    runner.delay_s = 0.3
    sw.sweep(Parameters.paper(), {{"eta_o": {etas!r}}}, numerics=Numerics(cells=20, t_end=0.5),
             runner=runner, workers=2, out_dir={out!r}, quiet=True)
"""


def test_sigkill_process_pool_sweep_then_resume(tmp_path):
    """The same with two worker processes, the runner counting its calls."""
    etas = [float(29.13 + 10 * i) for i in range(N_CASES)]
    out = tmp_path / "out"
    log = tmp_path / "calls.txt"
    script = tmp_path / "run_sweep.py"
    script.write_text(KILL_SCRIPT.format(support=str(Path(__file__).parent), log=str(log),
                                         etas=etas, out=str(out)))
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        _wait_for_cases(out / "cases", 4, proc)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        # the pool's worker processes (started by this test) are orphaned: end them too
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    before = _check_no_corrupt_file(out)
    assert 4 <= len(before) < N_CASES
    log.write_text("")
    from photoporo.parameters import Numerics, Parameters

    # the killed workers hold the folder's lock until the kernel has closed their files: a
    # resume started at once may be told the folder is in use (correctly); retry for a while
    deadline = time.monotonic() + 30.0
    while True:
        try:
            table = sw.sweep(Parameters.paper(), {"eta_o": etas},
                             numerics=Numerics(cells=20, t_end=0.5),
                             runner=CountingRunner(log), workers=1, out_dir=out, quiet=True)
            break
        except ValueError as err:
            if "in use" not in str(err) or time.monotonic() > deadline:
                raise
            time.sleep(0.2)
    assert int(table["from_cache"].sum()) == len(before)
    assert set(table.loc[table["from_cache"], "case_id"]) == set(before)
    assert len(log.read_text().splitlines()) == N_CASES - len(before)  # only the rest
    assert (table["status"] == "ok").all()


ORPHAN_SCRIPT = """
import sys
from photoporo import sweeps as sw
from photoporo.sweeps import processes
from photoporo.parameters import Numerics, Parameters
if __name__ == "__main__":
    processes.start_method = lambda: {method!r}
    sw.sweep(Parameters.paper(), {{"eta_o": [29.13 + i for i in range(40)]}},
             numerics=Numerics(cells=20, t_end=0.5), runner=sw.DemoRunner(delay_s=0.5),
             workers=2, out_dir={out!r}, quiet=True)
"""


def _descendants(pid: int) -> set[int]:
    """Live descendants of ``pid`` (from /proc; zombies count as dead)."""
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if fields[0] != "Z":
            children.setdefault(int(fields[1]), []).append(int(entry.name))
    out, todo = set(), [pid]
    while todo:
        for c in children.get(todo.pop(), []):
            out.add(c)
            todo.append(c)
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc (Linux)")
@pytest.mark.parametrize("method", [
    "cli", pytest.param("forkserver", marks=pytest.mark.slow)])  # the CLI variant stays default
def test_sigkilled_parent_leaves_no_live_worker(tmp_path, method):
    """Issue 12: a SIGKILLed ``photoporo sweep --workers 2`` left its workers and the resource
    tracker alive for > 90 s. Now each worker dies with the sweep (PR_SET_PDEATHSIG under fork,
    the CLI's default here; a watch of the sweep's process under forkserver): no process of the
    sweep survives 5 s after the kill."""
    out = tmp_path / "out"
    if method == "cli":
        config = tmp_path / "sweep.toml"
        config.write_text(TOML.format(delay=0.5, n=40))
        proc = _run_cli_sweep(config, out, "--workers", "2")
    else:
        script = tmp_path / "run_sweep.py"
        script.write_text(ORPHAN_SCRIPT.format(method=method, out=str(out)))
        proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, start_new_session=True)
    workers: set[int] = set()
    try:
        _wait_for_cases(out / "cases", 2, proc)
        workers = _descendants(proc.pid)
        assert len(workers) >= 2, workers  # the pool (and the fork server) are running
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline and any(_alive(p) for p in workers):
            time.sleep(0.05)
        survivors = [p for p in workers if _alive(p)]
        assert not survivors, f"worker(s) {survivors} outlived their parent"
    finally:
        for p in workers:
            try:
                os.kill(p, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
