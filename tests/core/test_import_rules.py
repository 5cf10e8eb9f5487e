"""The import rules of docs/design.md, checked on the source: the package's layers are imported
one way (each only from the layers above it in :data:`LAYERS`); numerics never import plotting,
files, the terminal or the CLI; nothing but the CLI imports the CLI; no import cycles.

The imports are read with :mod:`ast` (every ``import`` and ``from ... import``, also inside
functions), so a lazy import inside a function counts too.
"""

from __future__ import annotations

import ast
import functools
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "photoporo"

#: output and terminal: what numerical modules must never import
OUTPUT = ("photoporo.plotting", "photoporo.io", "photoporo.progress", "photoporo.cli",
          "matplotlib", "tqdm")

#: the numerical modules (packages: every module inside): pure functions of arrays and tables
NUMERICS = ("photoporo.units", "photoporo.checks", "photoporo.parameters", "photoporo.grid",
            "photoporo.constitutive", "photoporo.results", "photoporo.model", "photoporo.exact",
            "photoporo.phase.laws",
            "photoporo.phase.groups", "photoporo.phase.fits", "photoporo.phase.crossover",
            "photoporo.phase.traces", "photoporo.phase.experiments",
            "photoporo.phase.model_sweep", "photoporo.fit.problem", "photoporo.fit.profile",
            "photoporo.experiment.detection.detect", "photoporo.experiment.linking",
            "photoporo.experiment.kinematics", "photoporo.experiment.strain",
            "photoporo.experiment.link_quality", "photoporo.experiment.photoelastic.pegs",
            "photoporo.experiment.radial", "photoporo.experiment.plausibility",
            "photoporo.experiment.photoelastic.chains", "photoporo.experiment.synthetic",
            "photoporo.experiment.detection.sizeclass", "photoporo.experiment.detection.refine",
            "photoporo.experiment.detection.refine_numba",
            "photoporo.experiment.detection.detect_numba", "photoporo.experiment.detection.rim",
            "photoporo.experiment.detection.rimfit",
            "photoporo.experiment.radial_numba",
            "photoporo.experiment.photoelastic.gradient_numba",
            "photoporo.experiment.photoelastic.disk_radius",
            "photoporo.plane.grid", "photoporo.plane.mechanics", "photoporo.plane.flow",
            "photoporo.plane.transport", "photoporo.plane.damage", "photoporo.plane.heterogeneity",
            "photoporo.plane.stepper", "photoporo.plane.run", "photoporo.plane.metrics",
            "photoporo.plane.dataset", "photoporo.plane.seeded_mode", "photoporo.plane.statistics",
            "photoporo.plane.linear_solver", "photoporo.plane.block_solver")


def _module_name(path: Path) -> tuple[str, str]:
    parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
        return ".".join(parts), ".".join(parts)
    return ".".join(parts), ".".join(parts[:-1])


def _imports(path: Path) -> set[str]:
    return _imports_of(path.read_text(encoding="utf-8"), _module_name(path)[1])


def _runtime_nodes(tree: ast.AST):
    """Every node but those under ``if TYPE_CHECKING:`` (imports for annotations only)."""
    stack = [tree]
    while stack:
        node = stack.pop()
        yield node
        for child in ast.iter_child_nodes(node):
            if (isinstance(child, ast.If) and isinstance(child.test, ast.Name)
                    and child.test.id == "TYPE_CHECKING"):
                stack.extend(child.orelse)
                continue
            stack.append(child)


def _imports_of(source: str, package: str) -> set[str]:
    found: set[str] = set()
    for node in _runtime_nodes(ast.parse(source)):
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


@functools.cache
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


#: the package's layers, from the bottom: a module imports only modules of its own layer or of
#: the layers before it (a module belongs to the layer of its longest matching prefix; the
#: root ``photoporo`` holds only ``__version__`` and the lazy table of the public names)
LAYERS = (
    ("base", ("photoporo.units", "photoporo.checks.validation", "photoporo.dataclass_fields",
              "photoporo.parameters",
              "photoporo.grid", "photoporo.constitutive", "photoporo.progress")),
    ("checks", ("photoporo.checks",)),  # the plausibility check: model/ runs it
    ("model", ("photoporo.model", "photoporo.exact", "photoporo.plane")),
    ("results", ("photoporo.results",)),  # the run's Dataset, in memory
    ("io", ("photoporo.io",)),  # files: case files, run.nc, results folders, atomic writes
    ("plotting", ("photoporo.plotting",)),
    ("applications", ("photoporo.phase", "photoporo.fit", "photoporo.sweeps",
                      "photoporo.experiment")),
    ("cli", ("photoporo.cli", "photoporo.__main__")),
)

#: the imports against the layers, each with its reason (module prefix, imported prefix)
LAYER_EXCEPTIONS = {
    ("photoporo.model", "photoporo.results.dataset"):
        "simulate() (model/__init__, the model's front door) returns the run as its Dataset",
    ("photoporo.results.paper_values", "photoporo.phase.laws"):
        "the paper's Fig. 9b law is defined once, in phase.laws, which imports nothing",
    ("photoporo.plotting.plane_figures", "photoporo.phase.laws"):
        "the simulated Fig. 10 draws the paper's crossover law, defined once in phase.laws",
}


def _layer(name: str) -> int:
    if name == "photoporo":
        return 0
    best, layer = "", None
    for k, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            if _is(name, (p,)) and len(p) > len(best):
                best, layer = p, k
    assert layer is not None, f"{name} is in no layer of LAYERS: add it there"
    return layer


def _excepted(name: str, dep: str) -> bool:
    return any(name == a and _is(dep, (b,)) for a, b in LAYER_EXCEPTIONS)


@pytest.mark.parametrize("name", sorted(MODULES))
def test_the_layers_are_imported_one_way(name):
    graph = _graph()
    mine = _layer(name)
    bad = sorted(d for d in graph[name] if _layer(d) > mine and not _excepted(name, d))
    assert not bad, (f"{name} (layer {LAYERS[mine][0]}) imports the later layers' "
                     f"{[(d, LAYERS[_layer(d)][0]) for d in bad]}")


def test_the_layer_rule_sees_a_violation():
    assert _layer("photoporo.checks.validation") == 0 < _layer("photoporo.checks.plausibility")
    assert _layer("photoporo.io.run_file") > _layer("photoporo.results.dataset")
    assert not _excepted("photoporo.model.controller", "photoporo.results.dataset")


#: the input layer, one way: each may import only those before it (checks.plausibility before
#: io.casefile: model/ runs the check, and model/ never imports io/)
INPUT_LAYER = ("photoporo.units", "photoporo.checks.validation", "photoporo.parameters",
               "photoporo.checks.plausibility", "photoporo.io.casefile")


def test_the_input_layer_flows_one_way():
    graph = _graph()
    for k, name in enumerate(INPUT_LAYER):
        later = set(INPUT_LAYER[k + 1:])
        assert not graph[name] & later, f"{name} imports {sorted(graph[name] & later)}"


def test_no_import_cycle():
    """No two modules import each other, directly or in a circle (lazy imports count; imports
    under ``if TYPE_CHECKING:``, for annotations only, do not)."""
    bad = _cycles(_graph())
    assert not bad, bad


def test_the_cycle_finder_sees_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_type_checking_imports_are_not_runtime_imports():
    src = ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .a import X\n"
           "else:\n    from .b import Y\n")
    found = _imports_of(src, "photoporo.pkg")
    assert "photoporo.pkg.b" in found and "photoporo.pkg.a" not in found
