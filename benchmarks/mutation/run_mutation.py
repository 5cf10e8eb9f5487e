"""Curated mutation test of the suite: plausible one-line bugs, each run against the tests.

Each mutant is one textual change to a copy of ``src/`` (the working tree is never touched);
the default suite (or ``--tests``) runs against the copy with ``-x`` and a timeout, and the
mutant is *killed* if any test fails. Prints a table and the score per subpackage. Not part of
CI (a survivor costs a whole suite run).

    python benchmarks/mutation/run_mutation.py                  # every mutant, default suite
    python benchmarks/mutation/run_mutation.py --only files     # mutants of one subpackage
    python benchmarks/mutation/run_mutation.py --tests tests/cli tests/core

For the generated mutants of mutmut 3 (configured in pyproject.toml ``[tool.mutmut]``):
``mutmut run --max-children 2`` then ``mutmut results``; see README.md beside this script.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class Mutant:
    group: str  # the subpackage the score is reported for
    path: str  # relative to src/photoporo
    old: str
    new: str
    bug: str


MUTANTS = [
    Mutant("files", "files.py",
           "    return write_text_atomic(path, strict_json(data, null_means))",
           "    Path(path).write_text(strict_json(data, null_means))\n    return Path(path)",
           "JSON written directly instead of atomically"),
    Mutant("files", "files.py", "    clean = _strict(data, found)",
           "    clean = data", "NaN written into JSON (no sanitising)"),
    Mutant("files", "files.py", "    if isinstance(value, float) and not math.isfinite(value):",
           "    if isinstance(value, float) and math.isnan(value):",
           "infinity not sanitised in JSON"),
    Mutant("files", "files.py", "os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)",
           "os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)", "files 0600 whatever the umask"),
    Mutant("results", "results_folder.py",
           "        if path.stat().st_size != entry[\"bytes\"] or file_digest(path) != "
           "entry[\"sha256\"]:",
           "        if path.stat().st_size != entry[\"bytes\"]:",
           "manifest check ignores the checksums"),
    Mutant("results", "results_folder.py", "            if old.is_dir() and _complete(new):",
           "            if False:", "recovery does not finish a half-done swap"),
    Mutant("results", "results_folder.py", "            lock.acquire()",
           "            pass", "no lock: two runs write one folder"),
    Mutant("results", "results_folder.py", "    if foreign:", "    if False:",
           "a folder of the user's files is replaced (deleted)"),
    Mutant("results", "results.py", "    if not bad:\n        return ds",
           "    if True:\n        return ds", "NaN / inf written into netCDF attributes"),
    Mutant("results", "results.py", "    if ds.sizes[\"t\"] == 0 or",
           "    if False or", "a run file without time steps accepted"),
    Mutant("cli", "cli/__init__.py", "        return EXIT_USAGE, str(exc)",
           "        return EXIT_FAILURE, str(exc)", "bad input exits 1 instead of 2"),
    Mutant("cli", "cli/__init__.py", "        if ch == \"\\n\":", "        if False:",
           "newlines in messages printed raw"),
    Mutant("cli", "cli/__init__.py", "    s = str(text).strip()", "    s = str(text)",
           "trailing newlines of library messages kept"),
    Mutant("cli", "parameters.py", "    if num.t_end < num.dt_min:", "    if num.t_end < 0:",
           "an end time below the smallest step accepted"),
]


def run_one(m: Mutant, tests: list[str], timeout: float) -> tuple[str, float]:
    source = ROOT / "src" / "photoporo" / m.path
    text = source.read_text()
    if m.old not in text:
        return "n/a (code changed)", 0.0
    with tempfile.TemporaryDirectory(prefix="photoporo-mutant-") as tmp:
        src = Path(tmp) / "src"
        shutil.copytree(ROOT / "src", src, ignore=shutil.ignore_patterns("__pycache__"))
        (src / "photoporo" / m.path).write_text(text.replace(m.old, m.new, 1))
        env = {**os.environ, "PYTHONPATH": str(src)}
        t0 = time.monotonic()
        try:
            proc = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q",
                                   "-p", "no:cacheprovider", *tests], cwd=ROOT, env=env,
                                  capture_output=True, text=True, timeout=timeout,
                                  check=False)
            status = "killed" if proc.returncode != 0 else "SURVIVED"
        except subprocess.TimeoutExpired:
            status = "killed (timeout)"
        return status, time.monotonic() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", help="one group: files, results, cli")
    ap.add_argument("--tests", nargs="*", default=[], help="test paths (default: all)")
    ap.add_argument("--timeout", type=float, default=1800.0, help="per mutant [s]")
    args = ap.parse_args()
    chosen = [m for m in MUTANTS if args.only in (None, m.group)]
    score: dict[str, list[int]] = {}
    for m in chosen:
        status, wall = run_one(m, args.tests, args.timeout)
        print(f"{m.group:8s} {status:18s} {wall:7.1f} s  {m.path}: {m.bug}", flush=True)
        if not status.startswith("n/a"):
            k = score.setdefault(m.group, [0, 0])
            k[0] += status.startswith("killed")
            k[1] += 1
    for group, (killed, total) in score.items():
        print(f"score {group}: {killed}/{total} killed ({100 * killed / total:.0f} %)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
