"""Sweep cases: the inputs of one case, its stable id, and the expansion of a sweep into cases."""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from photoporo.dataclass_fields import field_names
from photoporo.parameters import Numerics, Parameters

PARAMETER_NAMES = tuple(field_names(Parameters))
NUMERICS_NAMES = tuple(field_names(Numerics))
VARIABLE_NAMES = PARAMETER_NAMES + NUMERICS_NAMES
MAX_CASES = 100_000
"""The most cases one sweep may expand to (a larger grid is refused before it is built)."""
CASE_FORMAT = 2
"""Format version of the case files (``cases/<id>.json``), part of every case id: files of
another version are never reused (2: the id covers the format; dt_max None by default)."""


@dataclasses.dataclass(frozen=True)
class Case:
    """One case of a sweep: the full inputs and the values that were varied."""

    case_id: str
    params: Parameters
    numerics: Numerics
    varied: dict[str, Any]


def jsonable(value: Any) -> Any:
    """``value`` as plain JSON data (tuples to lists, numpy scalars to Python numbers)."""
    if isinstance(value, tuple | list):
        return [jsonable(v) for v in value]
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return value


def case_inputs(params: Parameters, numerics: Numerics, runner: str) -> dict[str, Any]:
    """The full inputs of a case as plain JSON data."""
    return {
        "parameters": {k: jsonable(v) for k, v in params.to_dict().items()},
        "numerics": {k: jsonable(v) for k, v in numerics.to_dict().items()},
        "runner": runner,
    }


def case_id(params: Parameters, numerics: Numerics, runner: str) -> str:
    """Stable id of a case: 16 hex digits of the SHA-256 of its canonical JSON inputs.

    The inputs are every parameter, every numerical setting (``output_times`` included), the
    runner's name and :data:`CASE_FORMAT`. Floats are written with ``repr`` (exact round
    trip), keys sorted, so the id depends on the values only, not on the order or the way they
    were given.
    """
    return inputs_id(case_inputs(params, numerics, runner))


def inputs_id(inputs: dict[str, Any], case_format: int = CASE_FORMAT) -> str:
    """The case id of :func:`case_inputs` data (as stored in a case file)."""
    text = json.dumps({"format": case_format, **inputs}, sort_keys=True, separators=(",", ":"),
                      allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _split_changes(changes: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    unknown = sorted(set(changes) - set(VARIABLE_NAMES))
    if unknown:
        from photoporo.units import with_hint

        msg = (f"unknown sweep name(s) {', '.join(unknown)}; valid names are the parameters "
               f"{', '.join(PARAMETER_NAMES)} and the numerical settings "
               f"{', '.join(NUMERICS_NAMES)}.")
        raise ValueError(with_hint(msg, unknown, VARIABLE_NAMES))
    p = {k: v for k, v in changes.items() if k in PARAMETER_NAMES}
    n = {k: v for k, v in changes.items() if k in NUMERICS_NAMES}
    if "output_times" in n and n["output_times"] is not None:
        n["output_times"] = tuple(n["output_times"])
    return p, n


def expand_cases(base: Parameters, vary: Mapping[str, Sequence[Any]] | Sequence[Mapping],
                 *, numerics: Numerics, runner: str, mode: str = "grid") -> list[Case]:
    """Expand the cases of a sweep.

    Args:
        base: base parameters.
        vary: either a mapping name -> list of values (``mode="grid"``: every combination, the
            first name varying slowest; ``mode="zip"``: the lists paired element by element),
            or a list of mappings name -> value (one case each). Names are
            :class:`Parameters` fields or :class:`Numerics` fields.
        numerics: base numerical settings.
        runner: the runner's name (part of the case id).
        mode: "grid" or "zip" (for a mapping).

    Returns:
        The cases, duplicates (same id) removed, in order.
    """
    from photoporo.io.casefile import sweep_entry  # values with units -> SI (the table shows SI)

    vary = (dict(sweep_entry(k, v) for k, v in vary.items()) if isinstance(vary, Mapping)
            else [dict(sweep_entry(k, v) for k, v in c.items()) for c in vary])
    if mode not in ("grid", "zip"):
        msg = f"mode = {mode!r} is not valid; choose one of grid, zip."
        raise ValueError(msg)
    if isinstance(vary, Mapping):
        names = list(vary)
        _split_changes(dict.fromkeys(names))
        lists = []
        for name in names:
            values = vary[name]
            if isinstance(values, str | bytes) or not isinstance(values, Iterable):
                values = [values]
            values = list(values)
            if not values:
                msg = f"{name} = [] has no values; give at least one value to vary."
                raise ValueError(msg)
            lists.append(values)
        count = (len(lists[0]) if mode == "zip" and lists
                 else math.prod(len(v) for v in lists))
        if count > MAX_CASES:
            msg = (f"the sweep has {count:,} cases ({' x '.join(str(len(v)) for v in lists)}); "
                   f"valid range is at most {MAX_CASES:,} cases: vary fewer values.")
            raise ValueError(msg)
        if mode == "grid":
            combos = itertools.product(*lists)
        else:
            lengths = {len(v) for v in lists}
            if len(lengths) > 1:
                msg = (f"mode = 'zip' needs lists of one length; got lengths "
                       f"{', '.join(f'{n}: {len(v)}' for n, v in zip(names, lists, strict=True))}.")
                raise ValueError(msg)
            combos = zip(*lists, strict=True)
        changes_list = [dict(zip(names, c, strict=True)) for c in combos]
    else:
        if len(vary) > MAX_CASES:
            msg = (f"the sweep has {len(vary):,} cases; valid range is at most {MAX_CASES:,} "
                   "cases.")
            raise ValueError(msg)
        changes_list = [dict(c) for c in vary]
    if not changes_list:
        changes_list = [{}]
    cases: list[Case] = []
    seen: set[str] = set()
    for changes in changes_list:
        pc, nc = _split_changes(changes)
        p = base.replace(**pc) if pc else base
        n = numerics.replace(**nc) if nc else numerics
        cid = case_id(p, n, runner)
        if cid not in seen:
            seen.add(cid)
            cases.append(Case(case_id=cid, params=p, numerics=n, varied=dict(changes)))
    return cases
