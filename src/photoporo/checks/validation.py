"""One-line validation of input values: finite numbers, ranges, the size of a run's output.

Every check raises :class:`ValueError` with one sentence naming the value, what it is and the
valid range. Used by :mod:`photoporo.parameters` (and the experiment analysis); nothing here
imports the rest of the package.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

#: the model options of Numerics (docs/finite_strain.md)
MECHANICS = ("linear", "finite-strain")
PERMEABILITY_LAWS = ("constant", "kozeny-carman")
SKELETONS = ("ehlers-eipper", "neo-hookean")


def check_finite(name: str, value: Any) -> float:
    """``value`` as a float, or a one-line ValueError if it is not a finite real number."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        msg = f"{name} = {value!r} is not a number; give a finite real number."
        raise ValueError(msg)
    value = float(value)
    if not math.isfinite(value):
        msg = f"{name} = {value} is not finite; give a finite real number."
        raise ValueError(msg)
    return value


def check_range(
    name: str,
    value: Any,
    lo: float | None = None,
    hi: float | None = None,
    *,
    lo_open: bool = True,
    hi_open: bool = True,
    unit: str = "",
) -> None:
    """A one-line ValueError naming ``name``, ``value`` and the valid range if it is outside."""
    v = check_finite(name, value)
    bad = False
    if lo is not None:
        bad |= v <= lo if lo_open else v < lo
    if hi is not None:
        bad |= v >= hi if hi_open else v > hi
    if bad:
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        lo_s = "-inf" if lo is None else f"{lo:g}"
        hi_s = "inf" if hi is None else f"{hi:g}"
        u = f" {unit}" if unit else ""
        msg = f"{name} = {v:g}{u} is out of range; valid range is {left}{lo_s}, {hi_s}{right}{u}."
        raise ValueError(msg)


def check_positive(name: str, value: Any, unit: str = "") -> float:
    """``value`` as a float, or a one-line ValueError if it is not a finite number > 0."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = float("nan")
    if not math.isfinite(v) or v <= 0:
        u = f" {unit}" if unit else ""
        msg = f"{name} = {value!r}{u} is out of range; valid range is (0, inf){u}."
        raise ValueError(msg)
    return v


#: the most output times a run may store, and the most memory their fields may take
MAX_OUTPUT_TIMES = 100_000
MAX_OUTPUT_BYTES = 4 * 2**30
_FIELDS_PER_OUTPUT = 14  # float64 fields of `cells` values per output time (record + Dataset)


def output_times(value: Any) -> tuple[float, ...]:
    """``output_times`` as a tuple of finite numbers (a one-line ValueError otherwise)."""
    if isinstance(value, str | bytes) or not isinstance(value, tuple | list | np.ndarray):
        msg = (f"output_times = {value!r} is not a list of times; give a list of numbers in "
               "[0, t_end] s, e.g. [0.5, 1.0].")
        raise ValueError(msg)
    return tuple(check_finite("output_times", t) for t in value)


def check_run_size(num: Any) -> None:
    """More output times than memory holds is bad input (say the count and the memory)."""
    if num.output_times is not None:
        count = len(num.output_times) + 2.0
        what = f"{len(num.output_times)} output_times"
    else:
        count = num.t_end / num.output_interval + 2.0
        what = (f"t_end / output_interval = {num.t_end:g} s / {num.output_interval:g} s = "
                f"{count - 2.0:.3g} output times")
    size = count * num.cells * _FIELDS_PER_OUTPUT * 8.0
    if count > MAX_OUTPUT_TIMES + 2 or size > MAX_OUTPUT_BYTES:
        msg = (f"{what} would take {_bytes(size)} of memory ({num.cells} cells); valid is at "
               f"most {MAX_OUTPUT_TIMES} output times and {_bytes(MAX_OUTPUT_BYTES)}: raise "
               "output_interval or lower t_end.")
        raise ValueError(msg)


def _bytes(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024 or unit == "PiB":
            return f"{n:.3g} {unit}"
        n /= 1024
    return f"{n:.3g} EiB"  # pragma: no cover


def check_choice(name: str, value, choices) -> None:
    """A setting that takes one of a few words: one-line ValueError naming the valid ones."""
    if value not in choices:
        msg = f"{name} = {value!r} is not valid; choose one of {', '.join(choices)}."
        raise ValueError(msg)


def check_mechanics(num) -> None:
    """The finite-strain option's settings (one-line ValueErrors)."""
    check_choice("mechanics", num.mechanics, MECHANICS)
    check_choice("permeability", num.permeability, PERMEABILITY_LAWS)
    check_choice("skeleton", num.skeleton, SKELETONS)
    if num.grid_grading is not None and not 1.0 <= num.grid_grading <= 1000.0:
        msg = (f"grid_grading = {num.grid_grading!r} is out of range; valid range is "
               "[1, 1000] (the middle over the end cell width) or None.")
        raise ValueError(msg)
    if num.mechanics == "linear" and num.grid_grading not in (None, 1.0):
        msg = (f"grid_grading = {num.grid_grading!r} needs mechanics = 'finite-strain'; the "
               "linear model runs on the uniform grid its published numbers were computed on.")
        raise ValueError(msg)
    if num.mechanics == "linear" and num.permeability != "constant":
        msg = (f"permeability = {num.permeability!r} needs mechanics = 'finite-strain'; "
               "the linear model takes permeability = 'constant'.")
        raise ValueError(msg)
    if num.mechanics == "finite-strain" and num.coupling != "implicit":
        msg = (f"coupling = {num.coupling!r} is not available with mechanics = "
               "'finite-strain'; valid choice is 'implicit'.")
        raise ValueError(msg)


def check_input_file(path, shown: str, what: str) -> None:
    """A file the user named must exist and not be a folder (one-line ValueErrors).

    Args:
        path: the file [path].
        shown: how the message names it, e.g. ``"run = 'x.nc'"``.
        what: what it should be, e.g. ``"a run.nc file"``.
    """
    from pathlib import Path

    path = Path(path)
    if not path.exists():
        msg = f"{shown} does not exist; give the path of {what}."
        raise ValueError(msg)
    if path.is_dir():
        msg = f"{shown} is a folder; give the path of {what}."
        raise ValueError(msg)
