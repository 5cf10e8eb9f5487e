"""MkDocs hook: one API reference page per public module of photoporo, from its docstrings.

Every module under ``src/photoporo`` (except the command-line modules and ``__main__``) gets a
generated page ``api/<dotted.name>.md`` holding the mkdocstrings directive ``::: <name>``, and
``api/index.md`` lists them with each module's first docstring line. Generated at build time, so
a new or moved module needs no edit here.
"""

from __future__ import annotations

import ast
import importlib
import re
import sys
from pathlib import Path

from mkdocs.structure.files import File

SRC = Path(__file__).resolve().parents[1] / "src"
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


def _top_level() -> list[tuple[str, str]]:
    """(name, defining module) of the names importable from ``photoporo`` itself."""
    sys.path.insert(0, str(SRC))
    try:
        pkg = importlib.import_module("photoporo")  # cheap: the names load on first use
        exports = getattr(pkg, "_EXPORTS", {})
        return sorted((n, "photoporo" + m if m.startswith(".") else m) for n, m in exports.items())
    finally:
        sys.path.remove(str(SRC))


def on_files(files, config):
    modules = _modules()
    known = {name for name, _ in modules}
    lines = ["# API reference", "", "Generated from the docstrings.", ""]
    top = [(n, m) for n, m in _top_level() if m in known]
    if top:
        lines += ["Importable from `photoporo` itself: " + ", ".join(
            f"[`{n}`]({m}.md#{m}.{n})" for n, m in top) + ".", ""]
    lines += ["| module | what it holds |", "|---|---|"]
    for name, first in modules:
        lines.append(f"| [`{name}`]({name}.md) | {first.replace('|', '/')} |")
        files.append(File.generated(config, f"api/{name}.md", content=f"::: {name}\n"))
    files.append(File.generated(config, "api/index.md", content="\n".join(lines) + "\n"))
    return files


_ROLE = re.compile(r":(?:class|func|meth|mod|attr|data|exc|obj):\s*(?=<code>|<a )")


def on_page_content(html, page, config, files):
    """Drop the Sphinx roles (``:class:``) that docstrings use before a rendered code name."""
    return _ROLE.sub("", html) if page.file.src_uri.startswith("api/") else html
