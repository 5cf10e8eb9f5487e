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
            "photoporo.plane.dataset", "photoporo.plane.linear_solver")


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


def _graph() -> dict[str, set[str]]:
    """Module -> the photoporo modules it imports (lazy imports count; a package's own
    ``__init__`` re-exports are edges too)."""
    out = {}
    for name, path in MODULES.items():
        deps = set()
        for imp in _imports(path):
            parts = imp.split(".")
            while parts and ".".join(parts) not in MODULES:
                parts.pop()
            dep = ".".join(parts)
            if dep and dep != name and not name.startswith(dep + "."):  # not its own package
                deps.add(dep)
        out[name] = deps
    return out


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, comps, n = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = n[0]
        n[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return comps


#: the input layer, one way: each may import only those before it
INPUT_LAYER = ("photoporo.units", "photoporo.parameters", "photoporo.casefile",
               "photoporo.precheck")


def test_the_input_layer_flows_one_way():
    graph = _graph()
    for k, name in enumerate(INPUT_LAYER):
        later = set(INPUT_LAYER[k + 1:])
        assert not graph[name] & later, f"{name} imports {sorted(graph[name] & later)}"


def test_no_import_cycle_outside_the_model():
    """No two modules import each other, directly or in a circle (lazy imports count).

    model/ is exempt while the lead rewrites its time loop (engine_numba, finite_strain_step
    and time_loop import each other lazily today); the exemption goes with that rewrite.
    """
    bad = [c for c in _cycles(_graph()) if not all(_is(m, ("photoporo.model",)) for m in c)]
    assert not bad, bad


def test_the_cycle_finder_sees_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
