"""The sweep TOML format: :func:`load_sweep_config` reads a file into a :class:`SweepConfig`."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from photoporo.parameters import Numerics, Parameters
from photoporo.units import DEPRECATED_ALIASES, sweep_entry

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
        return _values(name, list(spec["values"]))
    ends, num = spec[kind], spec.get("num")
    if (not isinstance(ends, list) or len(ends) != 2
            or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in ends)):
        msg = f"vary.{name}.{kind} = {ends!r} is not valid; give [start, stop] (two numbers)."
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
    from photoporo.casefile import load_toml, read_toml_file
    from photoporo.parameters import from_mapping

    path = Path(path)
    data = read_toml_file(path, "a sweep TOML file")
    unknown = sorted(set(data) - set(_TABLES))
    if unknown:
        msg = (f"unknown key(s) {', '.join(unknown)} in {path.name}; valid tables are "
               f"{', '.join(f'[{t}]' for t in _TABLES)}.")
        raise ValueError(msg)
    sw = data.get("sweep", {})
    unknown = sorted(set(sw) - set(_SWEEP_KEYS))
    if unknown:
        msg = (f"unknown [sweep] key(s) {', '.join(unknown)}; valid keys are "
               f"{', '.join(_SWEEP_KEYS)}.")
        raise ValueError(msg)
    base_name = sw.get("base", "paper")
    if base_name == "paper":
        base, base_num = Parameters.paper(), Numerics()
    else:
        base_path = (path.parent / str(base_name))
        base, base_num = load_toml(base_path)
    p_changes = dict(sweep_entry(k, v) for k, v in data.get("parameters", {}).items())
    n_changes = dict(sweep_entry(k, v) for k, v in data.get("numerics", {}).items())
    if "output_times" in n_changes:
        n_changes["output_times"] = tuple(n_changes["output_times"])
    base = from_mapping(Parameters, {**base.to_dict(), **p_changes})
    numerics = from_mapping(Numerics, {**base_num.to_dict(), **n_changes})
    mode = sw.get("mode", "grid")
    runner = sw.get("runner", "simulate")
    if runner not in _RUNNERS:
        msg = f"runner = {runner!r} is not valid; choose one of {', '.join(_RUNNERS)}."
        raise ValueError(msg)
    if "vary" in data and "cases" in data:
        msg = f"{path.name} has both [vary] and [[cases]]; give one of them."
        raise ValueError(msg)
    vary: dict[str, list[Any]] | list[dict[str, Any]]
    if "cases" in data:
        if not isinstance(data["cases"], list):
            msg = "cases must be an array of tables ([[cases]])."
            raise ValueError(msg)
        vary = [dict(sweep_entry(k, v) for k, v in c.items()) for c in data["cases"]]
    else:
        vary = {}
        for name, spec in data.get("vary", {}).items():
            si, spec_si = sweep_entry(name, spec)  # units to SI (photoporo.units)
            vary[si] = _values(si, spec_si)
    # validate names and values now, before anything runs
    expand_cases(base, vary, numerics=numerics, runner="check", mode=mode)
    delay = sw.get("demo_delay_s", 0.0)
    keep = sw.get("keep_datasets", False)
    if not isinstance(keep, bool):
        msg = f"keep_datasets = {keep!r} is not valid; give true or false."
        raise ValueError(msg)
    return SweepConfig(base=base, numerics=numerics, vary=vary, mode=mode, runner=runner,
                       keep_datasets=keep, demo_delay_s=float(delay))
