"""The documentation site builds in strict mode (any warning, e.g. a broken link, fails)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_mkdocs_build_strict(tmp_path):
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1",
               PYTHONPATH=os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir",
                           str(tmp_path / "site")], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    site = tmp_path / "site"
    for page in ("index.html", "design/index.html", "api/index.html",
                 "api/photoporo.plotting/index.html", "notebooks/model_tour/index.html",
                 "notebooks/experiment_vs_model/index.html"):
        assert (site / page).is_file(), page
    api = (site / "api/photoporo.plotting/index.html").read_text()
    assert "write_run_figures" in api and ":func:" not in api  # from the docstrings, roles gone
