"""`photoporo simulate` stops crawling or out-of-range runs with one line and exit code 1.

The three cases of issue 12 (K 1000x too small twice, and an impossible split tolerance) used
to run for minutes; each must now end within seconds (a generous 30 s of CPU is asserted, on
a shared machine; measured ~1 s) with a single line on stderr and no traceback.
"""

from __future__ import annotations

import time

import pytest

from photoporo.cli import main


def _run(capsys, tmp_path, *args):
    t0 = time.process_time()
    rc = main(["simulate", "--quiet", "--no-figures", "--out", str(tmp_path / "run"), *args])
    cpu = time.process_time() - t0
    return rc, capsys.readouterr().err, cpu


@pytest.mark.parametrize("sets", [["K=200"], ["K=2"],
                                  ["coupling=sequential", "coupling_tol=1e-12"]])
def test_crawling_cases_stop_with_one_line(capsys, tmp_path, sets):
    args = [a for s in sets for a in ("--set", s)]
    rc, err, cpu = _run(capsys, tmp_path, *args)
    assert cpu < 30.0
    assert rc == 1
    # plausibility warnings may come first (issue 13); the failure itself is one line
    lines = [ln for ln in err.strip().splitlines() if not ln.startswith("photoporo: warning:")]
    assert len(lines) == 1 and "Traceback" not in err, err
    assert ("left its range" in lines[0]) or ("crawling" in lines[0])


def test_max_wall_s_flag(capsys, tmp_path):
    rc, err, _ = _run(capsys, tmp_path, "--max-wall-s", "0.001", "--t-end", "50")
    assert rc == 1
    assert "max_wall_s = 0.001 s" in err and len(err.strip().splitlines()) == 1
