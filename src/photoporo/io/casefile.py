"""Case files: reading and writing the TOML form of Parameters and Numerics.

A case file has ``[parameters]`` and ``[numerics]`` tables (top-level keys are parameters).
Values are bare SI numbers or quoted quantities with a unit (``Q = "100 mL/min"``), converted
to SI by :mod:`photoporo.units` when the dataclasses are built.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
import warnings
from pathlib import Path
from typing import Any

from photoporo.dataclass_fields import from_mapping
from photoporo.parameters import USUAL_UNITS, Numerics, Parameters
from photoporo.units import (
    DEPRECATED_ALIASES,
    field_unit,
    is_physical,
    registry,
    to_si,
    with_hint,
)

_TABLES = ("parameters", "numerics")


def read_toml_file(path: str | Path, what: str) -> dict[str, Any]:
    """The tables of a TOML file; a missing, unreadable or malformed file is a ValueError."""
    path = Path(path)
    name = f"config = {str(path)!r}"
    try:
        text = path.read_text(encoding="utf-8")
        if text.startswith("\ufeff"):  # a byte-order mark (Windows editors): not TOML, dropped
            text = text[1:]
        return tomllib.loads(text)
    except RecursionError:
        msg = (f"{name} nests its tables or arrays too deeply to read; give {what} with "
               "[parameters] and [numerics] tables of NAME = VALUE lines.")
        raise ValueError(msg) from None
    except FileNotFoundError:
        msg = f"{name} does not exist; give the path of {what}."
        raise ValueError(msg) from None
    except IsADirectoryError:
        msg = f"{name} is a folder; give the path of {what}."
        raise ValueError(msg) from None
    except PermissionError:
        msg = f"{name} cannot be read (permission denied); give a readable file."
        raise ValueError(msg) from None
    except UnicodeDecodeError as exc:
        msg = f"{name} is not UTF-8 text (byte {exc.start}); give {what} in UTF-8."
        raise ValueError(msg) from None
    except tomllib.TOMLDecodeError as exc:
        msg = f"{name} is not valid TOML: {exc}."
        raise ValueError(msg) from None


def shown_path(path: str | Path) -> str:
    """``path`` as a message shows it: as is, or quoted with escapes if it holds a control
    character (a newline in a folder name must not split a one-line error)."""
    text = str(path)
    return text if text.isprintable() else repr(text)


def _table(data: dict[str, Any], key: str, path: Path) -> dict[str, Any]:
    """``data[key]`` (popped) as a table; a number, string or array of tables is refused."""
    value = data.pop(key, {})
    if not isinstance(value, dict):
        kind = "an array of tables" if isinstance(value, list) else type(value).__name__
        msg = (f"{key} in {shown_path(path)} is {kind} ({value!r:.40}); give one [{key}] table of "
               "NAME = VALUE lines.")
        raise ValueError(msg)
    return dict(value)


def load_toml(path: str | Path) -> tuple[Parameters, Numerics]:
    """Read a case file with optional ``[parameters]`` and ``[numerics]`` tables.

    Top-level keys are taken as parameters. Unknown names are rejected with a did-you-mean.
    """
    path = Path(path)
    data = read_toml_file(path, "a TOML case file")
    params = _table(data, "parameters", path)
    numerics = _table(data, "numerics", path)
    for key, value in data.items():
        if isinstance(value, dict):
            msg = (f"unknown table [{key}] in {shown_path(path)}; valid tables are "
                   "[parameters] and [numerics].")
            raise ValueError(with_hint(msg, [key], _TABLES))
        params[key] = value
    if "output_times" in numerics:
        value = numerics["output_times"]
        if isinstance(value, str) or not isinstance(value, list | tuple):
            msg = (f"output_times = {value!r} is not a list of times (in "
                   f"{shown_path(path.name)}); give a list of numbers in [0, t_end] s, "
                   "e.g. [0.5, 1.0].")
            raise ValueError(msg)
        numerics["output_times"] = tuple(value)
    where = shown_path(path.name)
    return (from_mapping(Parameters, params, where=where),
            from_mapping(Numerics, numerics, where=where))


def toml_template(params: Parameters | None = None, numerics: Numerics | None = None) -> str:
    """A TOML case file listing every parameter and numerical setting with its unit."""
    params = params or Parameters.paper()
    numerics = numerics or Numerics()
    lines = ["# photoporo case file. A bare number is in the SI unit shown in brackets; a quoted",
             '# quantity with a unit is converted to SI, e.g. Q = "100 mL/min", K = "200 kPa".',
             "", "[parameters]"]
    for f in dataclasses.fields(Parameters):
        unit = f.metadata.get("unit", "")
        value = getattr(params, f.name)
        if value is None:  # a default derived per case (e.g. fracture_energy): commented out
            lines.append(f"# {f.name} = 0.0  # [{unit}] {f.metadata.get('doc', '')}")
            continue
        lines.append(f"{f.name} = {_toml_value(value)}"
                     f"  # [{unit}] {f.metadata.get('doc', '')}{_usual_unit(f.name, value)}")
    lines += ["", "[numerics]"]
    for f in dataclasses.fields(Numerics):
        value = getattr(numerics, f.name)
        unit = f.metadata.get("unit", "")
        doc = f.metadata.get("doc", "")
        if value is None:  # a default decided per run: an example, commented out
            example = {"output_times": "[0.0, 1.0]", "dt_max": "0.05",
                       "max_wall_s": "600.0"}.get(f.name, "0.0")
            lines.append(f"# {f.name} = {example}  # [{unit}] {doc}")
        else:
            lines.append(f"{f.name} = {_toml_value(value)}  # [{unit}] {doc}")
    return "\n".join(lines) + "\n"


def _usual_unit(name: str, value: float) -> str:
    """``' (= "100 mL/min")'`` where the field is usually quoted in another unit, else ''."""
    show = USUAL_UNITS.get(name)
    si = field_unit(Parameters, name)
    if show is None or show == si:
        return ""
    shown = float(registry().Quantity(value, si).to(show).magnitude)
    return f' (= "{shown:.6g} {show}")'


def _toml_value(value: Any) -> str:
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return repr(float(value))


# ---- sweep files: the hook of the sweep-file reader (units -> SI) -------------------------
def _convert_spec(name: str, spec: Any, unit: str) -> Any:
    if isinstance(spec, list):
        return [to_si(name, v, unit) for v in spec]
    if isinstance(spec, dict):
        return {k: (_convert_spec(name, v, unit) if k != "num" else v) for k, v in spec.items()}
    return to_si(name, spec, unit)


def sweep_entry(name: str, spec: Any) -> tuple[str, Any]:
    """The hook of the sweep-file reader: ``(field name, spec in SI)`` for one ``name = spec``.

    ``spec`` is a value, a list of values or a range table (``{ logspace = [a, b], num = N }``);
    every value may be a bare SI number or a string with a unit (``"50 mL/min"``). The
    deprecated ``Q_mL_min = 50`` maps to ``Q = "50 mL/min"`` (same conversion) with a
    FutureWarning. Names that are not fields are returned unchanged (the reader rejects them).
    """
    if name in DEPRECATED_ALIASES:
        si, unit = DEPRECATED_ALIASES[name]
        warnings.warn(f"{name} is deprecated in sweep files; write {si} = \"... {unit}\" "
                      f"(a quantity with its unit) instead.", FutureWarning, stacklevel=3)
        return si, _convert_spec(si, _with_unit(spec, unit), field_unit(Parameters, si))
    for cls in (Parameters, Numerics):
        unit = field_unit(cls, name)
        f = next((f for f in dataclasses.fields(cls) if f.name == name), None)
        if f is not None and is_physical(unit) and not isinstance(f.default, bool | int | str):
            return name, _convert_spec(name, spec, unit)
    return name, spec


def _with_unit(spec: Any, unit: str) -> Any:
    """Attach ``unit`` to every bare number of a sweep spec (for the deprecated aliases)."""
    if isinstance(spec, list):
        return [_with_unit(v, unit) for v in spec]
    if isinstance(spec, dict):
        return {k: (_with_unit(v, unit) if k != "num" else v) for k, v in spec.items()}
    if isinstance(spec, int | float) and not isinstance(spec, bool) and math.isfinite(spec):
        return registry().Quantity(float(spec), unit)
    return spec
