"""Every folder of the source tree is a regular package, so that a non-editable install (which
finds packages by their ``__init__.py``) ships it; and git tracks every one of those files."""

from __future__ import annotations

import subprocess
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / "src" / "photoporo"


def _folders():
    return [d for d in SRC.rglob("*") if d.is_dir() and d.name != "__pycache__"
            and any(d.glob("*.py"))]


def test_every_source_folder_has_an_init():
    missing = [str(d.relative_to(SRC)) for d in _folders() if not (d / "__init__.py").is_file()]
    assert not missing, f"folders without __init__.py (not shipped by pip install .): {missing}"


def test_git_tracks_every_init():
    try:
        out = subprocess.run(["git", "ls-files", "--error-unmatch",
                              *[str(d / "__init__.py") for d in _folders()]],
                             cwd=SRC, capture_output=True, text=True, check=False)
    except FileNotFoundError:  # pragma: no cover - no git
        return
    if "not a git repository" in out.stderr:  # pragma: no cover - an unpacked sdist
        return
    assert out.returncode == 0, out.stderr.strip()
