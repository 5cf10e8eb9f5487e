"""Packaging: the LICENSE and CITATION.cff match pyproject, and the declared dependencies match
what the package imports (a module imported by src/ must be declared; a core dependency must be
imported)."""

import ast
import re
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[2]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
# distribution name -> the module it provides, where they differ
MODULE_OF = {"scikit-image": "skimage", "dask": "dask", "netCDF4": "netCDF4", "pillow": "PIL"}
# used without an import statement: xarray's netCDF engine (write_run: engine="netcdf4")
USED_WITHOUT_IMPORT = {"netCDF4"}


def _dist_name(req: str) -> str:
    return re.split(r"[\[<>=!~ ;]", req, maxsplit=1)[0]


def _declared(group: str | None = None) -> set[str]:
    proj = PYPROJECT["project"]
    reqs = proj["dependencies"] if group is None else proj["optional-dependencies"][group]
    out = set()
    for req in reqs:
        name = _dist_name(req)
        if name == "photoporo":
            continue
        out.add(MODULE_OF.get(name, name))
        if "[distributed]" in req:
            out.add("distributed")
    return out


def _imported_third_party() -> set[str]:
    stdlib = set(sys.stdlib_module_names)
    found = set()
    for path in (ROOT / "src" / "photoporo").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for n in names:
                top = n.split(".")[0]
                if top not in stdlib and top != "photoporo":
                    found.add(top)
    return found


def test_every_imported_module_is_declared():
    extras = set(PYPROJECT["project"]["optional-dependencies"]) - {"dev"}
    declared = _declared().union(*(_declared(e) for e in extras))
    missing = _imported_third_party() - declared
    assert not missing, f"imported by src/ but not declared in pyproject: {sorted(missing)}"


def test_every_core_dependency_is_used():
    unused = _declared() - _imported_third_party() - USED_WITHOUT_IMPORT
    assert not unused, f"declared core dependencies nothing imports: {sorted(unused)}"


def test_units_and_parquet_dependencies():
    assert "pint" in _declared()
    assert "pyarrow" in _declared("images")  # photoporo analyze --format parquet


def test_license_and_citation_match_pyproject():
    assert PYPROJECT["project"]["license"]["text"] == "MIT"
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
    yaml = pytest.importorskip("yaml")
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0" and cff["license"] == "MIT"
    assert cff["version"] == PYPROJECT["project"]["version"]
    paper = cff["references"][0]
    assert [a["family-names"] for a in paper["authors"]] == ["Meng", "Li", "Juanes"]
    assert paper["journal"] == "Soft Matter"
    assert "Crossover from viscous fingering to fracturing" in paper["title"]
