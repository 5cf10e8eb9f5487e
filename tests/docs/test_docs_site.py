"""The documentation site builds in strict mode (any warning, e.g. a broken link or anchor, fails).

The default test builds without executing the notebooks (``PHOTOPORO_DOCS_EXECUTE=false``: the
links, anchors and API pages in seconds); the slow one builds the site as published, with the
notebooks executed, and checks that their pages show figures.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _build(site: Path, *, execute: bool) -> subprocess.CompletedProcess:
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1",
               PHOTOPORO_DOCS_EXECUTE="true" if execute else "false",
               PYTHONPATH=os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]))
    return subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir",
                           str(site)], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=1800)


def test_mkdocs_build_strict(tmp_path):
    proc = _build(tmp_path / "site", execute=False)
    assert proc.returncode == 0, proc.stderr[-3000:]
    site = tmp_path / "site"
    for page in ("index.html", "design/index.html", "api/index.html",
                 "api/photoporo.plotting/index.html", "notebooks/model_tour/index.html",
                 "notebooks/experiment_vs_model/index.html"):
        assert (site / page).is_file(), page
    api = (site / "api/photoporo.plotting/index.html").read_text()
    assert "write_run_figures" in api and ":func:" not in api  # from the docstrings, roles gone


def test_the_notebooks_are_real_files_not_links():
    for nb in (ROOT / "examples").glob("*.ipynb"):
        assert not nb.is_symlink(), nb
    assert not (ROOT / "docs" / "notebooks").exists()  # added by the docs hook at build time


def test_a_broken_anchor_fails_the_strict_build(tmp_path):
    """mkdocs reports broken anchors as INFO unless ``validation: anchors: warn``."""
    import yaml

    class _Loader(yaml.SafeLoader):
        pass

    _Loader.add_multi_constructor("!", lambda loader, suffix, node: None)
    cfg = yaml.load((ROOT / "mkdocs.yml").read_text(), Loader=_Loader)  # noqa: S506
    assert cfg["validation"]["anchors"] == "warn"
    assert cfg["validation"]["unrecognized_links"] == "warn"


@pytest.mark.slow
def test_the_published_site_shows_the_notebooks_outputs(tmp_path):
    proc = _build(tmp_path / "site", execute=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    for page in ("model_tour", "experiment_vs_model"):
        html = (tmp_path / "site" / "notebooks" / page / "index.html").read_text()
        assert html.count("data:image/png;base64") >= 1, page
