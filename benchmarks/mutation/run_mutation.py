"""Curated mutation test of the suite: plausible one-line bugs, each run against the tests.

Each mutant (mutants.py) is one textual change to a copy of ``src/`` (the working tree is never
touched). The whole default suite runs against the copy with ``-x -q -p no:cacheprovider`` and
a per-mutant timeout, the test files most related to the mutant's group first (so a killed
mutant usually dies in seconds), then every other test file; the mutant is *killed* if any
test fails, and a hang (the per-mutant timeout) counts as killed and is marked so. Not part of
CI: a survivor costs a whole suite run (about 3 min on one core).

    python benchmarks/mutation/run_mutation.py --record after.jsonl          # every mutant
    python benchmarks/mutation/run_mutation.py --only phase --record x.jsonl # one group
    python benchmarks/mutation/run_mutation.py --ids 3 17 --record x.jsonl   # by number
    python benchmarks/mutation/run_mutation.py --tree /tmp/old --record before.jsonl
    python benchmarks/mutation/run_mutation.py --report before.jsonl after.jsonl \\
        --out benchmarks/mutation/results.md

``--tree`` runs the mutants against another checkout (its src/ and tests/, e.g. an earlier
commit made with ``git worktree add``): a mutant whose file or text is not there is "n/a".
For the generated mutants of mutmut 3 (configured in pyproject.toml ``[tool.mutmut]``) see
README.md beside this script.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from mutants import GROUP_TESTS, GROUPS, MOVED, MUTANTS, Mutant  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def check_mutants(root: Path = ROOT) -> None:
    """Every mutant's ``old`` occurs exactly once in its file and the mutant compiles."""
    for i, m in enumerate(MUTANTS):
        text = (root / "src" / "photoporo" / m.path).read_text()
        n = text.count(m.old)
        if n != 1:
            msg = f"mutant {i} ({m.path}: {m.bug}): old text occurs {n} times, not once"
            raise AssertionError(msg)
        compile(text.replace(m.old, m.new, 1), m.path, "exec")
        if m.old == m.new:
            raise AssertionError(f"mutant {i} changes nothing")


def ordered_tests(tree: Path, group: str) -> list[str]:
    """Every test file of ``tree/tests``, those of the group first (pytest keeps file order;
    it would merge a directory given twice into one collection in its own order)."""
    def files(p: Path) -> list[Path]:
        return sorted(p.rglob("test_*.py")) if p.is_dir() else [p] if p.is_file() else []

    first: list[Path] = []
    for rel in GROUP_TESTS[group]:
        first += [f for f in files(tree / rel) if f not in first]
    rest = [f for f in files(tree / "tests") if f not in first]
    return [str(f.relative_to(tree)) for f in first + rest]


def _first_failure(out: str) -> str:
    for line in out.splitlines():
        m = re.match(r"(FAILED|ERROR) (\S+)", line)
        if m:
            return m.group(2)
    return ""


def run_one(m: Mutant, tree: Path, timeout: float, tests: list[str] | None = None) -> dict:
    """Run the suite of ``tree`` against ``m``; a record with status, test and seconds."""
    rec = {"group": m.group, "path": m.path, "bug": m.bug, "old": m.old}
    path = m.path
    if not (tree / "src" / "photoporo" / path).is_file():
        path = MOVED.get(path, path)  # an earlier commit, before the layout
    source = tree / "src" / "photoporo" / path
    text = source.read_text() if source.is_file() else ""
    if text.count(m.old) != 1:
        return {**rec, "status": "n/a", "test": "", "seconds": 0.0}
    with tempfile.TemporaryDirectory(prefix="photoporo-mutant-") as tmp:
        src = Path(tmp) / "src"
        # __pycache__ kept (copy2 keeps the mtimes): numba's cache of unchanged files is reused
        shutil.copytree(tree / "src", src, ignore=shutil.ignore_patterns("*.egg-info"))
        (src / "photoporo" / path).write_text(text.replace(m.old, m.new, 1))
        env = {**os.environ, "PYTHONPATH": str(src), "MPLBACKEND": "Agg"}
        args = tests or ordered_tests(tree, m.group)
        t0 = time.monotonic()
        try:
            proc = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q",
                                   "-p", "no:cacheprovider", *args], cwd=tree, env=env,
                                  capture_output=True, text=True, timeout=timeout, check=False)
            out = proc.stdout + proc.stderr
            if proc.returncode == 0:
                status, test = "survived", ""
            else:
                test = _first_failure(out)
                status = ("killed (test timeout)" if "Timeout" in out and "+++ Timeout" in out
                          else "killed")
                if proc.returncode not in (1, 2) and not test:
                    status, test = "killed", f"pytest exit {proc.returncode}"
        except subprocess.TimeoutExpired:
            status, test = "killed (hang: timeout)", f"> {timeout:.0f} s"
        return {**rec, "status": status, "test": test, "seconds": round(time.monotonic() - t0, 1)}


def score(records: list[dict]) -> dict[str, tuple[int, int]]:
    """(killed, scored) per group and "all", leaving out n/a and equivalent mutants."""
    out: dict[str, list[int]] = {}
    for r in records:
        if r["status"] == "n/a" or r.get("equivalent"):
            continue
        for g in (r["group"], "all"):
            k = out.setdefault(g, [0, 0])
            k[0] += r["status"].startswith("killed")
            k[1] += 1
    return {g: (k, n) for g, (k, n) in out.items()}


def _pct(s: dict, g: str) -> str:
    if g not in s:
        return "n/a"
    k, n = s[g]
    return f"{k}/{n} ({100 * k / n:.0f} %)"


def report(before: list[dict] | None, after: list[dict], rerun: list[dict] | None) -> str:
    """results.md: the table of the current run and the score per group, before and after."""
    eq = {i: m.equivalent for i, m in enumerate(MUTANTS) if m.equivalent}
    for recs in (before, after, rerun):
        for r in recs or []:
            r["equivalent"] = eq.get(r["id"], "")
    final = {r["id"]: r for r in after}
    for r in rerun or []:
        final[r["id"]] = r
    final_list = [final[i] for i in sorted(final)]
    sb, sa, sf = score(before or []), score(after), score(final_list)
    lines = ["# Mutation score of the default suite", "",
             "Made by `benchmarks/mutation/run_mutation.py` (see README.md). Killed: some test "
             "failed; *hang* means the mutant ran past the per-mutant timeout (counted as "
             "killed); n/a: the mutated text does not exist in that tree; equivalent mutants "
             "are left out of the score.", "",
             "| group | published before (0.1.0, 34 mutants) | before (round start, these "
             "mutants) | after (current suite) | after the new tests |",
             "|---|---|---|---|---|"]
    published = {"model": "85 %", "experiment": "67 %", "phase": "43 % (with sweeps)",
                 "sweeps": "43 % (with phase)", "files+results": "40 % (with CLI)",
                 "cli": "40 % (with files)", "all": "65 % (22/34)"}
    for g in (*GROUPS, "all"):
        lines.append(f"| {g} | {published.get(g, 'n/a')} | {_pct(sb, g)} | {_pct(sa, g)} | "
                     f"{_pct(sf, g)} |")
    lines += ["", "| # | group | file | bug | before | after | after the new tests | "
              "first failing test | s |", "|---|---|---|---|---|---|---|---|---|"]
    bmap = {r["id"]: r for r in before or []}
    amap = {r["id"]: r for r in after}
    for i in sorted(final):
        r = final[i]
        b = bmap.get(i, {}).get("status", "not run")
        a = amap.get(i, {}).get("status", "not run")
        f = r["status"] if r.get("equivalent") == "" else f"equivalent: {r['equivalent']}"
        test = r["test"].replace("|", "\\|")
        lines.append(f"| {i} | {r['group']} | {r['path']} | {r['bug']} | {b} | {a} | {f} | "
                     f"`{test}` | {r['seconds']} |")
    notes = Path(__file__).with_name("notes.md")  # what the numbers need said beside them
    if notes.is_file():
        lines += ["", notes.read_text().rstrip()]
    return "\n".join(lines) + "\n"


def _read(path: str | None) -> list[dict] | None:
    if not path:
        return None
    return [json.loads(x) for x in Path(path).read_text().splitlines() if x.strip()]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", choices=GROUPS, help="one group")
    ap.add_argument("--ids", type=int, nargs="*", help="mutant numbers")
    ap.add_argument("--tree", type=Path, default=ROOT, help="checkout to test (src/, tests/)")
    ap.add_argument("--tests", nargs="*", help="test paths instead of the ordered suite")
    ap.add_argument("--timeout", type=float, default=900.0, help="per mutant [s]")
    ap.add_argument("--record", help="append one JSON line per mutant to this file")
    ap.add_argument("--check", action="store_true", help="only check the mutants apply")
    ap.add_argument("--report", nargs="+", metavar="JSONL",
                    help="write the table from BEFORE AFTER [RERUN] records (use - for none)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "mutation" / "results.md"))
    args = ap.parse_args()
    if args.report:
        files = [None if f == "-" else f for f in args.report] + [None, None]
        before, after, rerun = _read(files[0]), _read(files[1]), _read(files[2])
        if len(args.report) == 1:
            before, after = None, _read(args.report[0])
        Path(args.out).write_text(report(before, after, rerun))
        print(Path(args.out).read_text())
        return 0
    check_mutants()
    if args.check:
        print(f"{len(MUTANTS)} mutants apply and compile")
        return 0
    chosen = [(i, m) for i, m in enumerate(MUTANTS)
              if args.only in (None, m.group) and (args.ids is None or i in args.ids)]
    records = []
    for i, m in chosen:
        r = {"id": i, **run_one(m, args.tree.resolve(), args.timeout, args.tests)}
        records.append(r)
        print(f"{i:3d} {m.group:18s} {r['status']:22s} {r['seconds']:7.1f} s  {m.path}: "
              f"{m.bug}  [{r['test']}]", flush=True)
        if args.record:
            with open(args.record, "a") as fh:
                fh.write(json.dumps(r) + "\n")
    for g, (k, n) in score(records).items():
        print(f"score {g}: {k}/{n} killed ({100 * k / n:.0f} %)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
