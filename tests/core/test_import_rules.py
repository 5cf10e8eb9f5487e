"""The import rules of docs/design.md, checked on the source: numerics never import plotting,
files, the terminal or the CLI; nothing but the CLI imports the CLI.

The imports are read with :mod:`ast` (every ``import`` and ``from ... import``, also inside
functions), so a lazy import inside a function counts too.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "photoporo"

#: output and terminal: what numerical modules must never import
OUTPUT = ("photoporo.plotting", "photoporo.figures", "photoporo.files", "photoporo.results_folder",
          "photoporo.progress", "photoporo.cli", "matplotlib", "tqdm")

#: the numerical modules (packages: every module inside): pure functions of arrays and tables
NUMERICS = ("photoporo.units", "photoporo.validation", "photoporo.parameters", "photoporo.grid",
            "photoporo.constitutive", "photoporo.precheck", "photoporo.profiles",
            "photoporo.paper", "photoporo.model", "photoporo.exact", "photoporo.phase.laws",
            "photoporo.phase.groups", "photoporo.phase.fits", "photoporo.phase.crossover",
            "photoporo.phase.traces", "photoporo.phase.experiments",
            "photoporo.phase.model_sweep", "photoporo.fit.problem", "photoporo.fit.profile",
            "photoporo.experiment.detect", "photoporo.experiment.linking",
            "photoporo.experiment.tracking", "photoporo.experiment.strain",
            "photoporo.experiment.radial", "photoporo.experiment.plausibility",
            "photoporo.experiment.photoelastic.chains", "photoporo.experiment.synthetic",
            "photoporo.experiment.sizeclass", "photoporo.experiment.modelfit",
            "photoporo.experiment.modelfit_numba", "photoporo.experiment.detect_numba",
            "photoporo.experiment.radial_numba",
            "photoporo.experiment.photoelastic.gradient_numba",
            "photoporo.plane.grid", "photoporo.plane.mechanics", "photoporo.plane.flow",
            "photoporo.plane.transport", "photoporo.plane.damage", "photoporo.plane.heterogeneity",
            "photoporo.plane.stepper", "photoporo.plane.run", "photoporo.plane.metrics",
            "photoporo.plane.dataset", "photoporo.plane.seeded_mode", "photoporo.plane.statistics")


def _module_name(path: Path) -> tuple[str, str]:
    parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
        return ".".join(parts), ".".join(parts)
    return ".".join(parts), ".".join(parts[:-1])


def _imports(path: Path) -> set[str]:
    return _imports_of(path.read_text(encoding="utf-8"), _module_name(path)[1])


def _imports_of(source: str, package: str) -> set[str]:
    found: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            found.add(module)
            found.update(f"{module}.{alias.name}" for alias in node.names)
    return found


MODULES = {(_module_name(p)[0]): p for p in sorted(SRC.rglob("*.py"))}


def _is(name: str, prefixes: tuple[str, ...]) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


@pytest.mark.parametrize("name", sorted(n for n in MODULES if _is(n, NUMERICS)))
def test_numerics_never_import_output_or_the_terminal(name):
    bad = sorted(i for i in _imports(MODULES[name]) if _is(i, OUTPUT))
    assert not bad, f"{name} imports {bad}"


def test_the_rule_sees_a_violation():
    """The checker itself: a lazy relative import of plotting inside a function is found."""
    found = _imports_of("def f():\n    from ..plotting import write_run_figures\n",
                        "photoporo.model")
    assert "photoporo.plotting.write_run_figures" in found
    assert any(_is(i, OUTPUT) for i in found)


@pytest.mark.parametrize("name", sorted(n for n in MODULES
                                        if not _is(n, ("photoporo.cli", "photoporo.__main__"))))
def test_only_the_cli_imports_the_cli(name):
    bad = sorted(i for i in _imports(MODULES[name]) if _is(i, ("photoporo.cli",)))
    assert not bad, f"{name} imports {bad}"
