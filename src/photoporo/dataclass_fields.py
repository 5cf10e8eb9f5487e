"""Reading and describing the fields of the parameter dataclasses
(:class:`~photoporo.parameters.Parameters`, :class:`~photoporo.parameters.Numerics`): a field's
unit, the names, building an instance from a mapping with a did-you-mean for unknown names,
the text of ``NAME=VALUE`` converted to the field's type (with units, :mod:`photoporo.units`),
and the field list appended to a class's docstring."""

from __future__ import annotations

import dataclasses
import functools
from typing import Any

from .units import ValueTextError, check_value_text, to_si, unknown_name_message


@functools.cache
def _unit(cls: type, name: str) -> str:
    """The unit in the metadata of field ``name`` of dataclass ``cls`` (fields never change)."""
    for f in dataclasses.fields(cls):
        if f.name == name:
            return f.metadata.get("unit", "")
    return ""


def field_names(cls: type) -> list[str]:
    return [f.name for f in dataclasses.fields(cls)]


def from_mapping(cls: type, values: dict[str, Any], *, where: str = ""):
    """Build ``cls`` from a mapping, rejecting unknown names with a did-you-mean."""
    names = field_names(cls)
    unknown = sorted(set(values) - set(names))
    if unknown:
        raise ValueError(unknown_name_message(cls.__name__, unknown, names, where))
    return cls(**values)


_TRUE = ("1", "true", "yes", "on")
_FALSE = ("0", "false", "no", "off")


def parse_value(cls: type, name: str, text: str) -> Any:
    """Convert the text of ``NAME=VALUE`` to the type of field ``name`` of ``cls``.

    A float field takes a bare SI number or a quantity with a unit (``"100 mL/min"``),
    converted to SI here (:func:`photoporo.units.to_si`).
    """
    names = field_names(cls)
    if name not in names:
        raise ValueError(unknown_name_message(cls.__name__, [name], names, single=True))
    f = next(f for f in dataclasses.fields(cls) if f.name == name)
    default = f.default
    unit = f.metadata.get("unit", "")
    try:
        if isinstance(default, bool):
            word = text.strip().lower()
            if word not in _TRUE + _FALSE:
                raise ValueError(f"; valid are {', '.join(_TRUE + _FALSE)}.")
            return word in _TRUE
        if isinstance(default, int):
            check_value_text(name, text)
            return int(text)
        if name == "output_times":
            return tuple(to_si(name, x, unit) for x in text.split(",") if x.strip())
        if isinstance(default, float) or default is None:
            return to_si(name, text.strip(" \t\r\n").strip("'\""), unit)
        return text.strip().strip("'\"")
    except ValueError as exc:
        if isinstance(exc, ValueTextError) or (isinstance(default, float | None)
                                               and "wrong dimension" in str(exc)):
            raise
        kind = ("comma-separated list of times" if name == "output_times"
                else "number" if default is None else type(default).__name__)
        shown = text if len(text) <= 40 else text[:37] + "..."
        msg = f"{name} = {shown!r} is not a valid {kind}."
        if isinstance(default, float | None):
            msg = msg[:-1] + " or a quantity with a unit" + str(exc)[str(exc).find(";"):]
        raise ValueError(msg) from None


def _document_fields(cls: type) -> None:
    """Append every field with its unit and meaning to the class docstring (help(cls))."""
    lines = ["", "Fields (name [unit] meaning, default):"]
    for f in dataclasses.fields(cls):
        unit = f.metadata.get("unit", "") or "-"
        lines.append(f"    {f.name} [{unit}]: {f.metadata.get('doc', '')} (default {f.default!r})")
    cls.__doc__ = (cls.__doc__ or "").rstrip() + "\n" + "\n".join(lines) + "\n"
