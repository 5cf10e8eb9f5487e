"""Every shell command of README.md, docs/*.md and examples/data/README.md runs as written.

The commands are the lines of the fenced ``bash`` blocks (backslash continuations joined), on
the shipped example data. They run in order, one working folder per document (so
``photoporo plot results/q50/run.nc`` finds the run an earlier line wrote), with ``examples/``
linked into it, and ``photoporo`` and ``python`` pointing at this interpreter and the package
under test. A line whose comment says ``slow`` runs only with ``-m slow``; one whose comment
says ``not run by the tests`` never runs. ``python -m pip install ... &&`` prefixes are dropped
(the suite must never reinstall the package), a line that is only an install is skipped, and
so is a line that runs ``python -m pytest`` (the suite itself; CI runs it). A command that an
earlier document already runs, the same, is run once.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")),
             ROOT / "examples" / "data" / "README.md"]
FENCE = re.compile(r"^```(?:bash|sh)\s*\n(.*?)^```", re.S | re.M)
INSTALL = re.compile(r"^\s*(?:python\s+-m\s+)?pip\s+install\b[^&]*(?:&&\s*)?")


def documented_commands(text: str) -> list[str]:
    """The shell commands of the fenced bash blocks of a Markdown text, in order."""
    out = []
    for block in FENCE.findall(text):
        joined = re.sub(r"\s*\\\n\s*", " ", block)
        for line in joined.splitlines():
            line = line.strip()
            if line and not line.startswith("#"):
                out.append(line)
    return out


def _split_comment(line: str) -> tuple[str, str]:
    """(command, comment) of a shell line: the comment starts at an unquoted ' #'."""
    quote = None
    for i, ch in enumerate(line):
        if quote:
            quote = None if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and (i == 0 or line[i - 1].isspace()):
            return line[:i].strip(), line[i + 1:].strip()
    return line, ""


# the experiment commands take 7-16 s each here and run again, on the same shipped data, in
# tests/experiment/test_exp_commands.py: with -m slow only
EXPERIMENT_COMMAND = re.compile(r"photoporo\s+(analyze|calibrate|compare)\b")


def _cases():
    seen: dict[str, str] = {}
    for path in DOCUMENTS:
        doc = path.relative_to(ROOT).as_posix()
        for k, line in enumerate(documented_commands(path.read_text())):
            command, comment = _split_comment(line)
            command = INSTALL.sub("", command).strip()
            marks = [pytest.mark.slow] if (re.search(r"\bslow\b", comment)
                                           or EXPERIMENT_COMMAND.match(command)) else []
            if "not run by the tests" in comment:
                marks.append(pytest.mark.skip(reason="marked: not run by the tests"))
            elif not command:
                marks.append(pytest.mark.skip(reason="an install command"))
            elif re.search(r"(^|&&|;)\s*(python\s+-m\s+)?pytest\b", command):
                marks.append(pytest.mark.skip(reason="the test suite itself"))
            elif command in seen and seen[command] != doc:
                marks.append(pytest.mark.skip(reason=f"the same command runs for {seen[command]}"))
            seen.setdefault(command, doc)
            yield pytest.param(doc, command, marks=marks, id=f"{doc}:{k}:{command[:40]}")


@pytest.fixture(scope="module")
def workdirs(tmp_path_factory):
    """One working folder per document, with examples/ linked and shims on PATH."""
    bin_dir = tmp_path_factory.mktemp("bin")
    shim = bin_dir / "photoporo"
    shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" -c "import sys; '
                    f'from photoporo.cli import main; sys.exit(main())" "$@"\n')
    shim.chmod(0o755)
    (bin_dir / "python").symlink_to(sys.executable)
    dirs: dict[str, Path] = {}

    def get(doc: str) -> tuple[Path, dict]:
        if doc not in dirs:
            d = tmp_path_factory.mktemp(re.sub(r"\W", "_", doc))
            (d / "examples").symlink_to(ROOT / "examples")
            dirs[doc] = d
        env = dict(os.environ, PATH=f"{bin_dir}{os.pathsep}{os.environ['PATH']}",
                   PYTHONPATH=os.pathsep.join([str(ROOT / "src"),
                                               os.environ.get("PYTHONPATH", "")]),
                   MPLBACKEND="Agg")
        return dirs[doc], env

    return get


@pytest.mark.parametrize("doc, command", list(_cases()))
def test_documented_command_runs(workdirs, doc, command):
    cwd, env = workdirs(doc)
    proc = subprocess.run(["bash", "-euo", "pipefail", "-c", command], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=1800)
    assert proc.returncode == 0, (f"{doc}: `{command}` exited with {proc.returncode}\n"
                                  f"{proc.stderr[-2000:]}")


def test_the_extraction_finds_commands_and_marks():
    text = ("x\n```bash\nphotoporo a \\\n  --b 1   # slow: long\n# a comment\nls\n```\n"
            "```\nnot run [--x]\n```\n")
    lines = documented_commands(text)
    assert lines == ["photoporo a --b 1   # slow: long", "ls"]
    assert _split_comment(lines[0]) == ("photoporo a --b 1", "slow: long")
    assert _split_comment("echo '#x' # c") == ("echo '#x'", "c")
    assert INSTALL.sub("", "python -m pip install -e '.[dev]' && python -m pytest") == \
        "python -m pytest"
    ids = [p.id for p in _cases()]
    assert not any("pip install" in i for i in ids)
