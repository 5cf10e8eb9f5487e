"""The sweep TOML format: :func:`load_sweep_config` reads a file into a :class:`SweepConfig`."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np

from photoporo.io.casefile import sweep_entry
from photoporo.parameters import Numerics, Parameters
from photoporo.units import DEPRECATED_ALIASES

from .cases import expand_cases
from .runners import DemoRunner, Runner, simulate_summary

ALIASES = DEPRECATED_ALIASES
"""Deprecated unit-suffixed names still accepted in sweep files: ``Q_mL_min`` -> (``Q``, mL/min)."""

_RUNNERS = ("simulate", "demo")
_SWEEP_KEYS = ("base", "mode", "runner", "keep_datasets", "demo_delay_s")
_TABLES = ("sweep", "parameters", "numerics", "vary", "cases")


@dataclasses.dataclass(frozen=True)
class SweepConfig:
    """A sweep read from a TOML file by :func:`load_sweep_config`."""

    base: Parameters
    numerics: Numerics
    vary: dict[str, list[Any]] | list[dict[str, Any]]
    mode: str = "grid"
    runner: str = "simulate"
    keep_datasets: bool = False
    demo_delay_s: float = 0.0

    def make_runner(self) -> Runner:
        if self.runner == "demo":
            return DemoRunner(delay_s=self.demo_delay_s)
        return simulate_summary


_TEXT_SETTINGS = tuple(f.name for f in dataclasses.fields(Numerics) if isinstance(f.default, str))


def _toml(value: Any) -> str:
    """``value`` written as in the TOML file (for messages)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_toml(v)}" for k, v in value.items()) + " }"
    return repr(value)


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _check_value(where: str, name: str, value: Any) -> None:
    """One value of ``name`` from the file: a number (or a text with units, which the
    parameters convert), a text for the text settings, a list of numbers for output_times."""
    if name == "output_times":
        if isinstance(value, list) and all(_is_number(v) for v in value):
            return
        expect = "a list of times [s]"
    elif name in _TEXT_SETTINGS:
        if isinstance(value, str):
            return
        expect = "a text (quoted)"
    else:
        if _is_number(value) or (isinstance(value, str) and name not in ALIASES):
            return
        expect = "a number (true and false are not numbers)" if isinstance(value, bool) else (
            "a number")
    msg = f"{name} = {_toml(value)} in {where} is not valid; give {expect}."
    raise ValueError(msg)


def _table(data: dict, key: str, path: Path) -> dict[str, Any]:
    """The table ``[key]`` of the file (empty when absent)."""
    value = data.get(key, {})
    if not isinstance(value, dict):
        form = "[[cases]] tables" if key == "cases" else f"a table [{key}]"
        msg = (f"{key} = {_toml(value)} in {path.name} is not valid; give {form} "
               "(see docs/sweeps.md).")
        raise ValueError(msg)
    return value


def _changes(where: str, table: dict[str, Any]) -> dict[str, Any]:
    """Name -> value of a table, checked, converted to SI (photoporo.units)."""
    out = {}
    for name, value in table.items():
        _check_value(where, name, value)
        si, v = sweep_entry(name, value)
        out[si] = v
    return out


def _check_spec(name: str, spec: Any) -> None:
    """The values of ``[vary] name = spec`` as written: a list, a range table or a value."""
    if isinstance(spec, list):
        for v in spec:
            _check_value("[vary]", name, v)
    elif isinstance(spec, dict):
        if "values" in spec:
            if not isinstance(spec["values"], list):
                msg = (f"vary.{name}.values = {_toml(spec['values'])} is not valid; give a list "
                       "of values.")
                raise ValueError(msg)
            for v in spec["values"]:
                _check_value("[vary]", name, v)
        for kind in ("logspace", "linspace"):
            ends = spec.get(kind)
            if kind in spec and (not isinstance(ends, list) or len(ends) != 2 or not all(
                    _is_number(v) or isinstance(v, str) for v in ends)):
                msg = (f"vary.{name}.{kind} = {_toml(ends)} is not valid; give [start, stop] "
                       "(two numbers).")
                raise ValueError(msg)
    else:
        _check_value("[vary]", name, spec)


def _values(name: str, spec: Any) -> list[Any]:
    """A list of values from a list, a scalar or a range table."""
    if isinstance(spec, list):
        if not spec:
            msg = f"vary.{name} = [] has no values; give at least one value."
            raise ValueError(msg)
        return spec
    if not isinstance(spec, dict):
        return [spec]
    kinds = [k for k in ("values", "logspace", "linspace") if k in spec]
    allowed = {"values"} if kinds == ["values"] else {"logspace", "linspace", "num"}
    extra = sorted(set(spec) - allowed)
    if len(kinds) != 1 or extra:
        msg = (f"vary.{name} = {spec!r} is not a valid range; give a list, "
               "{{ values = [...] }}, {{ logspace = [start, stop], num = N }} or "
               "{{ linspace = [start, stop], num = N }}.")
        raise ValueError(msg)
    kind = kinds[0]
    if kind == "values":
        if not isinstance(spec["values"], list):
            msg = (f"vary.{name}.values = {_toml(spec['values'])} is not valid; give a list "
                   "of values.")
            raise ValueError(msg)
        return _values(name, spec["values"])
    ends, num = spec[kind], spec.get("num")
    if (not isinstance(ends, list) or len(ends) != 2
            or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in ends)):
        msg = f"vary.{name}.{kind} = {ends!r} is not valid; give [start, stop] (two numbers)."
        raise ValueError(msg)
    if not all(math.isfinite(v) for v in ends):
        msg = (f"vary.{name}.{kind} = {_toml(ends)} is out of range; valid range is finite "
               "start and stop.")
        raise ValueError(msg)
    if isinstance(num, bool) or not isinstance(num, int) or not 1 <= num <= 100_000:
        msg = f"vary.{name}.num = {num!r} is out of range; valid range is integers in [1, 100000]."
        raise ValueError(msg)
    if kind == "logspace":
        if ends[0] <= 0 or ends[1] <= 0:
            msg = (f"vary.{name}.logspace = {ends!r} is out of range; valid range is positive "
                   "start and stop.")
            raise ValueError(msg)
        return [float(v) for v in np.geomspace(ends[0], ends[1], num)]
    return [float(v) for v in np.linspace(ends[0], ends[1], num)]


def load_sweep_config(path: str | Path) -> SweepConfig:
    """Read a sweep TOML file.

    Format (a bare number is SI; a quoted quantity with a unit is converted to SI, also in
    ranges; the old ``Q_mL_min = ...`` still works, deprecated)::

        [sweep]
        base = "paper"          # "paper" (Table 1), or a case TOML file relative to this one
        mode = "grid"           # "grid": every combination; "zip": paired lists
        runner = "simulate"     # "simulate" (the model), or "demo" (a cheap stand-in)
        keep_datasets = false   # also keep each run's netCDF

        [parameters]            # changes to the base case
        eta_w = 1.0e-3

        [numerics]              # numerical settings of every case
        cells = 60
        t_end = 2.0

        [vary]                  # a list, or a range table
        eta_o = [29.13, 97.1, 291.3]
        Q = { logspace = ["5 mL/min", "220 mL/min"], num = 8 }

    Instead of ``[vary]``, ``[[cases]]`` tables list the cases one by one. Unknown tables,
    keys and names are rejected with the list of valid ones.
    """
    from photoporo.dataclass_fields import from_mapping
    from photoporo.io.casefile import read_toml_file

    path = Path(path)
    data = read_toml_file(path, "a sweep TOML file")
    unknown = sorted(set(data) - set(_TABLES))
    if unknown:
        msg = (f"unknown key(s) {', '.join(unknown)} in {path.name}; valid tables are "
               f"{', '.join(f'[{t}]' for t in _TABLES)}.")
        raise ValueError(msg)
    sw = _table(data, "sweep", path)
    unknown = sorted(set(sw) - set(_SWEEP_KEYS))
    if unknown:
        msg = (f"unknown [sweep] key(s) {', '.join(unknown)}; valid keys are "
               f"{', '.join(_SWEEP_KEYS)}.")
        raise ValueError(msg)
    base, base_num = _base_case(sw.get("base", "paper"), path)
    p_changes = _changes("[parameters]", _table(data, "parameters", path))
    n_changes = _changes("[numerics]", _table(data, "numerics", path))
    if "output_times" in n_changes:
        n_changes["output_times"] = tuple(n_changes["output_times"])
    base = from_mapping(Parameters, {**base.to_dict(), **p_changes})
    numerics = from_mapping(Numerics, {**base_num.to_dict(), **n_changes})
    mode = sw.get("mode", "grid")
    runner = sw.get("runner", "simulate")
    if not isinstance(runner, str) or runner not in _RUNNERS:
        msg = f"runner = {_toml(runner)} is not valid; choose one of {', '.join(_RUNNERS)}."
        raise ValueError(msg)
    if not isinstance(mode, str):
        msg = f"mode = {_toml(mode)} is not valid; choose one of grid, zip."
        raise ValueError(msg)
    if "vary" in data and "cases" in data:
        msg = f"{path.name} has both [vary] and [[cases]]; give one of them."
        raise ValueError(msg)
    vary: dict[str, list[Any]] | list[dict[str, Any]]
    if "cases" in data:
        cases = data["cases"]
        if not isinstance(cases, list) or not all(isinstance(c, dict) for c in cases):
            msg = (f"cases = {_toml(cases)} in {path.name} is not valid; give [[cases]] tables "
                   "(see docs/sweeps.md).")
            raise ValueError(msg)
        vary = [_changes(f"[[cases]] number {i + 1}", c) for i, c in enumerate(cases)]
    else:
        vary = {}
        for name, spec in _table(data, "vary", path).items():
            _check_spec(name, spec)
            si, spec_si = sweep_entry(name, spec)  # units to SI (photoporo.units)
            vary[si] = _values(si, spec_si)
    # validate names and values now, before anything runs
    expand_cases(base, vary, numerics=numerics, runner="check", mode=mode)
    delay = sw.get("demo_delay_s", 0.0)
    if not _is_number(delay) or not 0 <= delay <= 3600:
        msg = f"demo_delay_s = {_toml(delay)} is out of range; valid range is [0, 3600] s."
        raise ValueError(msg)
    keep = sw.get("keep_datasets", False)
    if not isinstance(keep, bool):
        msg = f"keep_datasets = {_toml(keep)} is not valid; give true or false."
        raise ValueError(msg)
    return SweepConfig(base=base, numerics=numerics, vary=vary, mode=mode, runner=runner,
                       keep_datasets=keep, demo_delay_s=float(delay))


def _base_case(name: Any, path: Path) -> tuple[Parameters, Numerics]:
    """The base case of ``[sweep] base``: "paper", or a case file relative to the sweep file."""
    from photoporo.io.casefile import load_toml

    if name == "paper":
        return Parameters.paper(), Numerics()
    base_path = path.parent / str(name)
    if not isinstance(name, str) or not name or base_path.is_dir():
        msg = (f"base = {_toml(name)} is not valid; give \"paper\" or the path of a case TOML "
               "file relative to the sweep file.")
        raise ValueError(msg)
    return load_toml(base_path)
