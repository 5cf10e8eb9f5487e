"""photoporo.io.files: atomic writes (a killed writer leaves the old file), umask, strict JSON."""

import json
import math
import os
import signal
import stat
import subprocess
import sys
import time

import numpy as np
import pytest

from photoporo.io.files import strict_json, write_csv_atomic, write_json_atomic, write_text_atomic


def _no_constants(text):
    """json.loads that fails on the NaN / Infinity tokens Python's json would accept."""
    def bad(token):
        raise AssertionError(f"non-standard JSON token {token}")

    return json.loads(text, parse_constant=bad)


@pytest.mark.parametrize("umask", [0o022, 0o077, 0o002])
def test_files_get_the_umask_permissions(tmp_path, umask):
    old = os.umask(umask)
    try:
        paths = [write_text_atomic(tmp_path / "a.txt", "x"),
                 write_json_atomic(tmp_path / "b.json", {"a": 1})]
        pd = pytest.importorskip("pandas")
        paths.append(write_csv_atomic(pd.DataFrame({"a": [1]}), tmp_path / "c.csv"))
    finally:
        os.umask(old)
    for path in paths:
        assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask, path
    assert paths[2].read_text() == "a\n1\n"  # no index column by default


def test_json_is_strict_and_says_what_null_means(tmp_path):
    data = {"a": math.nan, "b": [1.0, math.inf, -np.inf], "c": {"d": np.float64("nan")},
            "e": np.int64(3), "f": 1.5, "g": np.array([np.nan, 2.0]), "h": (np.inf,)}
    text = strict_json(data, null_means={"a": "no breakthrough before t_end", "f": "unused",
                                         "zz": "not in the data"})
    back = _no_constants(text)
    assert "NaN" not in text and "Infinity" not in text
    assert back["a"] is None and back["b"] == [1.0, None, None] and back["c"] == {"d": None}
    assert back["e"] == 3 and back["f"] == 1.5 and back["g"] == [None, 2.0]
    assert back["h"] == [None]
    assert back["null_means"] == {"a": "no breakthrough before t_end"}
    assert "null_means" not in _no_constants(strict_json({"x": 1.0}, null_means="anything"))
    path = write_json_atomic(tmp_path / "s.json", {"v": math.inf}, null_means="unbounded")
    assert _no_constants(path.read_text()) == {"v": None, "null_means": "unbounded"}


_WRITER = """
import sys
from photoporo.io.files import write_json_atomic
path = sys.argv[1]
payload = ["x" * 100] * 20000
i = 0
while True:
    i += 1
    write_json_atomic(path, {"i": i, "payload": payload})
    print(i, flush=True)
"""


def test_a_writer_killed_at_random_moments_never_leaves_half_a_json(tmp_path):
    """SIGKILL a process rewriting a 2 MB JSON in a loop: the file always parses whole.

    A direct (non-atomic) write truncates the file first, so a kill during the ~ms of writing
    leaves a prefix; 8 kills at random moments catch that with near certainty.
    """
    path = tmp_path / "data.json"
    rng = np.random.default_rng(7)
    seen = 0
    for _ in range(8):
        proc = subprocess.Popen([sys.executable, "-c", _WRITER, str(path)],
                                stdout=subprocess.PIPE, text=True)
        proc.stdout.readline()  # one whole write done
        time.sleep(float(rng.uniform(0.0, 0.15)))
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        data = json.loads(path.read_text())
        assert data["payload"][0] == "x" * 100 and len(data["payload"]) == 20000
        seen = max(seen, data["i"])
    assert seen >= 1
    parts = [p for p in os.listdir(tmp_path) if p.endswith(".part")]
    assert len(parts) <= 8  # a killed writer may leave its temporary file, never a final one
