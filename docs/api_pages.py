"""MkDocs hook: one API reference page per public module of photoporo, and the notebooks.

Every module under ``src/photoporo`` (except the command-line modules and ``__main__``) gets a
generated page ``api/<dotted.name>.md`` holding the mkdocstrings directive ``::: <name>``, and
``api/index.md`` lists them with each module's first docstring line. Generated at build time, so
a new or moved module needs no edit here.

The example notebooks of ``examples/`` are added as ``notebooks/<name>.ipynb`` pages from
their one stored copy (no symbolic links, which break in Windows checkouts).
"""

from __future__ import annotations

import ast
import importlib
import re
import sys
from pathlib import Path

from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
NOTEBOOKS = ROOT / "examples"
SKIP = ("photoporo.cli", "photoporo.__main__")


def _modules() -> list[tuple[str, str]]:
    """(dotted name, first docstring line) of every documented module, sorted."""
    out = []
    for path in sorted((SRC / "photoporo").rglob("*.py")):
        parts = path.relative_to(SRC).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        name = ".".join(parts)
        if name.startswith(SKIP) or any(p.startswith("_") and p != "__init__" for p in parts):
            continue
        doc = ast.get_docstring(ast.parse(path.read_text())) or ""
        out.append((name, doc.strip().splitlines()[0] if doc.strip() else ""))
    return out


def _top_level() -> list[tuple[str, str, bool]]:
    """(name, defining module, has an anchor) of the names importable from ``photoporo``.

    mkdocstrings renders (and so anchors) only objects with a docstring of their own: a
    constant such as ``ML_PER_MIN`` is linked to its module's page, not to a missing anchor,
    and a re-exported function to the module that defines it.
    """
    sys.path.insert(0, str(SRC))
    try:
        pkg = importlib.import_module("photoporo")  # cheap: the names load on first use
        exports = getattr(pkg, "_EXPORTS", {})
        out = []
        for n, m in exports.items():
            module = "photoporo" + m if m.startswith(".") else m
            obj = getattr(importlib.import_module(module), n, None)
            home = getattr(obj, "__module__", None)  # where mkdocstrings renders it
            documented = callable(obj) and bool(getattr(obj, "__doc__", None))
            if documented and isinstance(home, str) and home.startswith("photoporo"):
                out.append((n, home, True))
            else:
                out.append((n, module, False))
        return sorted(out)
    finally:
        sys.path.remove(str(SRC))


def on_files(files, config):
    modules = _modules()
    known = {name for name, _ in modules}
    lines = ["# API reference", "", "Generated from the docstrings.", ""]
    top = [(n, m, a) for n, m, a in _top_level() if m in known]
    if top:
        lines += ["Importable from `photoporo` itself: " + ", ".join(
            f"[`{n}`]({m}.md#{m}.{n})" if a else f"[`{n}`]({m}.md)" for n, m, a in top)
            + ".", ""]
    lines += ["| module | what it holds |", "|---|---|"]
    for name, first in modules:
        lines.append(f"| [`{name}`]({name}.md) | {first.replace('|', '/')} |")
        files.append(File.generated(config, f"api/{name}.md", content=f"::: {name}\n"))
    files.append(File.generated(config, "api/index.md", content="\n".join(lines) + "\n"))
    # hooks run after the plugins' on_files: wrap the notebooks as mkdocs-jupyter would
    from mkdocs_jupyter.plugin import NotebookFile

    for nb in sorted(NOTEBOOKS.glob("*.ipynb")):
        page = File.generated(config, f"notebooks/{nb.name}", abs_src_path=str(nb))
        wrapped = NotebookFile(page, **config)
        wrapped.abs_src_path = str(nb)  # File's cached property would read the wrapper's None
        files.append(wrapped)
    return files


_ROLE = re.compile(r":(?:class|func|meth|mod|attr|data|exc|obj):\s*(?=<code>|<a )")


def on_page_content(html, page, config, files):
    """Drop the Sphinx roles (``:class:``) that docstrings use before a rendered code name."""
    return _ROLE.sub("", html) if page.file.src_uri.startswith("api/") else html
