"""Units at the input boundary: quantities with units (pint) converted once to each field's SI unit.

Every place a user types a number (``--set Q="100 mL/min"``, a case or sweep TOML file, the
Python API ``Parameters(Q="100 mL/min")`` or ``Parameters(Q=ureg.Quantity(100, "mL/min"))``)
goes through :func:`to_si`; a bare number is taken as already SI. The dimension of each field is
declared once, by the SI unit in its dataclass metadata (``field(metadata={"unit": "m^3/s"})``),
so a quantity of the wrong dimension is a one-line :class:`ValueError` naming the field, the
value and the expected unit. Inside the package everything is SI floats.

The same module holds the "did you mean ...?" suggestion for misspelt names
(:func:`unknown_name_message`). It imports nothing of the package: the input layer flows one
way, units -> parameters -> casefile (case and sweep files) -> precheck (plausibility).
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import math
import sys
from collections.abc import Iterable
from fractions import Fraction
from typing import Any


@functools.cache
def registry():
    """The one pint UnitRegistry of the package (also ``photoporo.units.ureg``).

    Its conversion factors are exact fractions, so a conversion is rounded once:
    ``"100 mL/min"`` gives the same float as ``100 * 1e-6 / 60`` (a float registry is a few ulp
    off, which would change sweep case ids between spellings). Built on first use: pint (which
    probes for dask on import) is imported only when a unit is actually given.
    """
    import pint

    return pint.UnitRegistry(non_int_type=Fraction)


def __getattr__(name: str) -> Any:
    """``ureg`` and ``Quantity``: the package registry and its Quantity class, on first use."""
    if name == "ureg":
        return registry()
    if name == "Quantity":
        return registry().Quantity
    msg = f"module {__name__!r} has no attribute {name!r}"
    raise AttributeError(msg)


def _is_quantity(value: Any) -> bool:
    """A pint Quantity (of any registry); False without importing pint if nobody has."""
    pint = sys.modules.get("pint")
    return pint is not None and isinstance(value, pint.Quantity)

DEPRECATED_ALIASES = {"Q_mL_min": ("Q", "mL/min")}
"""Unit-suffixed names still accepted in sweep files (deprecated): name -> (field, unit)."""


def field_unit(cls: type, name: str) -> str:
    """The SI unit declared in the metadata of field ``name`` of dataclass ``cls`` ('' if none)."""
    for f in dataclasses.fields(cls):
        if f.name == name:
            return f.metadata.get("unit", "")
    return ""


def is_physical(unit: str) -> bool:
    """True for a field with a physical unit (converted by :func:`to_si`)."""
    return unit not in ("",)


def _quantity(name: str, value: Any, unit: str) -> Any:
    """``value`` as a Quantity of the package registry, or a plain number (SI)."""
    if isinstance(value, str):
        check_value_text(name, value, unit)  # before pint: a long string is refused at once
    ureg = registry()
    if _is_quantity(value):
        mag = value.magnitude
        if isinstance(mag, float) and math.isfinite(mag):
            mag = Fraction(mag)  # exact, so the conversion rounds once
        # re-made in the package registry (also accepts a quantity of another registry)
        return ureg.Quantity(mag, str(value.units))
    if isinstance(value, str):
        text = value.strip()
        try:
            return float(text)
        except ValueError:
            pass
        try:
            q = ureg.Quantity(text)
        except Exception:  # pint raises several types (UndefinedUnitError, DefinitionSyntax...)
            msg = (f"{name} = {value!r} is not a number or a quantity with a unit; give a bare "
                   f"number in {unit or 'SI units'} or a quantity such as "
                   f"{name}=\"{_example(unit)}\".")
            raise ValueError(msg) from None
        return q
    return value


MAX_VALUE_CHARS = 100
"""The longest text of one number with its unit (pint's parser is slow on megabyte strings)."""


class ValueTextError(ValueError):
    """The text of a value is refused before it is read (:func:`check_value_text`)."""


def check_value_text(name: str, text: str, unit: str = "") -> None:
    """Refuse text that would silently change meaning as a quantity; one-line ValueError.

    pint reads ``"1,5"`` (a decimal comma) as 15 and ``"[1, 2]"`` (a list) as 2, takes its
    time on a 100,000-character string, and an invisible format character (a right-to-left
    mark, a zero-width space) hides what the value is. Each is refused, naming the value.
    """
    text = text.strip(" \t\r\n")
    shown = text if len(text) <= 40 else text[:37] + "..."
    if len(text) > MAX_VALUE_CHARS:
        msg = (f"{name} = {shown!r} is {len(text)} characters long; give one number with an "
               f"optional unit (at most {MAX_VALUE_CHARS} characters), e.g. "
               f"{name}=\"{_example(unit)}\".")
        raise ValueTextError(msg)
    for ch in text:
        if not ch.isprintable() and ch != " ":
            msg = (f"{name} = {shown!r} holds the invisible character U+{ord(ch):04X}; type "
                   f"the value again, e.g. {name}=\"{_example(unit)}\".")
            raise ValueTextError(msg)
    if any(c in text for c in "[]{};"):
        msg = (f"{name} = {shown!r} is not one number; give one value with an optional unit, "
               f"e.g. {name}=\"{_example(unit)}\".")
        raise ValueTextError(msg)
    if "," in text:
        msg = (f"{name} = {shown!r} holds a comma; write a decimal point (1.5, not 1,5) and "
               "give one value, not a list.")
        raise ValueTextError(msg)


def _example(unit: str) -> str:
    return {"m^3/s": "100 mL/min", "Pa": "200 kPa", "Pa s": "291.3 Pa s", "m": "4 mm",
            "m^2": "1e-10 m^2", "m^3": "30 mL", "1/Pa": "6e-8 1/Pa", "s": "6 s",
            "1": "40 %"}.get(unit, f"1 {unit}")


def to_si(name: str, value: Any, unit: str) -> Any:
    """``value`` converted to the SI ``unit`` of field ``name``.

    Args:
        name: the field's name (for the error message).
        value: a bare number (already SI, returned unchanged), a string (a number, or a number
            with a unit: ``"100 mL/min"``), or a pint Quantity.
        unit: the field's SI unit as a pint expression (``"m^3/s"``, ``"Pa s"``, ``"1"``).

    Returns:
        A float in ``unit`` for a string or a quantity; any other value unchanged (the
        dataclass validation then judges it).

    Raises:
        ValueError: one line naming the field, the value and the expected unit, for a string
            that is not a quantity or a quantity of the wrong dimension.
    """
    if not (isinstance(value, str) or _is_quantity(value)):
        return value
    q = _quantity(name, value, unit)
    if not _is_quantity(q):
        return float(q) if isinstance(q, int | float) else q
    ureg = registry()
    target = ureg.parse_units(unit) if unit not in ("", "1") else ureg.dimensionless
    if q.unitless and target != ureg.dimensionless:
        return float(q.magnitude)  # "1e-6" or Quantity(1e-6): a bare number, SI
    if not math.isfinite(float(q.magnitude)):
        return float(q.magnitude)  # nan or inf: the dataclass validation names it
    try:
        si = q.to(target).magnitude
    except sys.modules["pint"].DimensionalityError:
        given = (f"{float(q.magnitude):g} {_units_text(q.units)}" if _is_quantity(value)
                 else value)
        msg = (f"{name} = {given!r} has the wrong dimension ({_dims_text(q.dimensionality)}); "
               f"expected a quantity in {unit} ({_dims_text(target.dimensionality)}), e.g. "
               f"{name}=\"{_example(unit)}\", or a bare number in {unit}.")
        raise ValueError(msg) from None
    return float(si)


def _power_text(items: Iterable[tuple[str, Any]]) -> str:
    parts = []
    for key, power in items:
        p = Fraction(power)
        parts.append(key if p == 1 else f"{key}^{p}")
    return " ".join(parts) or "dimensionless"


def _dims_text(dims: Any) -> str:
    """``[length]^3 [time]^-1`` (pint's own formatting fails on the fraction registry)."""
    return _power_text(sorted(dict(dims).items()))


def _units_text(units: Any) -> str:
    return _power_text(dict(units._units).items())  # noqa: SLF001 - the unit container


def convert_fields(obj: Any) -> None:
    """Convert, in place, every string or quantity given for a float field of a frozen dataclass.

    Called first in ``__post_init__`` of :class:`~photoporo.parameters.Parameters` and
    :class:`~photoporo.parameters.Numerics`: this is the one place input is converted to SI.
    Fields without a unit (text choices) and integer fields are left alone.
    """
    for f in dataclasses.fields(obj):
        unit = f.metadata.get("unit", "")
        if not is_physical(unit) or isinstance(f.default, bool | int | str):
            continue
        value = getattr(obj, f.name)
        if isinstance(value, str) or _is_quantity(value):
            object.__setattr__(obj, f.name, to_si(f.name, value, unit))
        elif (isinstance(value, list | tuple) and f.default is None
              and any(isinstance(v, str) or _is_quantity(v) for v in value)):
            object.__setattr__(obj, f.name, tuple(to_si(f.name, v, unit) for v in value))


def did_you_mean(name: str, names: Iterable[str]) -> str:
    """``"did you mean eta_o?"`` for the valid name closest to ``name`` (difflib), or ``""``."""
    names = list(names)
    if name in DEPRECATED_ALIASES and DEPRECATED_ALIASES[name][0] in names:
        si, unit = DEPRECATED_ALIASES[name]
        return f"did you mean {si}? (give {si}=\"100 {unit}\")"

    def norm(n: str) -> str:  # case and the 0/o, 1/l look-alikes
        return n.lower().replace("0", "o").replace("1", "l").replace("-", "_")

    normed = {norm(n): n for n in names}
    if norm(name) in normed:
        close = [normed[norm(name)]]
    else:
        close = [normed[c] for c in difflib.get_close_matches(norm(name), list(normed), n=1,
                                                              cutoff=0.6)]
    return f"did you mean {close[0]}?" if close else ""


def with_hint(message: str, unknown: Iterable[str], names: Iterable[str]) -> str:
    """``message`` (one sentence ending in '.') followed by a did-you-mean for each unknown name.

    The hint goes last so that the message still starts with the unknown name and the list of
    valid ones: ``"unknown name etao; valid names are Q, ... Did you mean eta_o?"``.
    """
    names = list(names)
    hints = [h for h in (did_you_mean(u, names) for u in unknown) if h]
    if not hints:
        return message
    return message + " " + " ".join(h[0].upper() + h[1:] for h in hints)


def unknown_name_message(what: str, unknown: Iterable[str], names: Iterable[str],
                         where: str = "", *, single: bool = False) -> str:
    """One line: the unknown name(s), the valid names and a did-you-mean for each unknown."""
    names = list(names)
    unknown = sorted(unknown)
    where = f" in {where}" if where else ""
    msg = (f"unknown {what} name{'' if single else '(s)'} {', '.join(unknown)}{where}; "
           f"valid names are {', '.join(names)}.")
    return with_hint(msg, unknown, names)
