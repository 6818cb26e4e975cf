"""Dimensional input values: a plain SI number or a string with units, parsed with pint.

``"323.9 mm"``, ``"207 GPa"``, ``"80 deg"``, ``"7850 kg/m^3"`` or ``0.3239`` (already SI; angles in
radians).  The magnitude is read with :func:`float` and only the unit part goes to pint's unit parser,
so nothing in a user file is ever evaluated as an expression.  One module-level
:class:`pint.UnitRegistry` is used, as pint documents (quantities from different registries cannot be
combined); it is never modified.
"""
from __future__ import annotations

import functools
import math
import re

import pint

from ..errors import InputError

__all__ = ["UNITS", "DIMENSIONS", "si_value"]

UNITS = pint.UnitRegistry()
# pint's unit parser is slow (~1 ms a call) and a Unit is immutable: parse each unit text once.
_parse_units = functools.lru_cache(maxsize=1024)(UNITS.parse_units)

# Target SI unit of each physical dimension used by the lay inputs.
DIMENSIONS = {
    "length": "m",
    "angle": "rad",
    "density": "kg/m^3",
    "pressure": "Pa",
    "acceleration": "m/s^2",
    "mass_per_length": "kg/m",
    "force": "N",
    "moment": "N*m",
    "bending_stiffness": "N*m^2",
    "dimensionless": "",
}

_NUMBER = re.compile(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(.*?)\s*$")
_MAX_UNIT_CHARS = 40


def _expected(dimension: str) -> str:
    unit = DIMENSIONS[dimension]
    if dimension == "dimensionless":
        return "a plain number"
    plain = "radians" if dimension == "angle" else unit
    name = dimension.replace("_", " ")
    article = "an" if name[0] in "aeiou" else "a"
    return f"{article} {name}: a number in {plain} or a string with units such as '1 {unit}'"


def _quantity(key: str, text: str, dimension: str) -> float:
    match = _NUMBER.match(text)
    if match is None:
        raise InputError(key, text, _expected(dimension) + " (a number followed by a unit)")
    magnitude, unit_text = float(match.group(1)), match.group(2)
    if len(unit_text) > _MAX_UNIT_CHARS:
        raise InputError(key, text, _expected(dimension) + f" (a unit of at most {_MAX_UNIT_CHARS} characters)")
    try:
        unit = _parse_units(unit_text) if unit_text else UNITS.dimensionless
    except Exception:  # pint raises a zoo of parser errors (undefined unit, syntax, tokenizer)
        raise InputError(key, text, _expected(dimension) + f" ('{unit_text}' is not a known unit)") from None
    target = _parse_units(DIMENSIONS[dimension]) if DIMENSIONS[dimension] else UNITS.dimensionless
    if unit.dimensionality != target.dimensionality:
        raise InputError(key, text, _expected(dimension) + f" ('{unit_text}' is not of that dimension)")
    try:
        return float(UNITS.Quantity(magnitude, unit).to(target).magnitude)
    except pint.errors.OffsetUnitCalculusError:
        raise InputError(key, text, _expected(dimension) + " (offset units are not supported)") from None


def si_value(key: str, value, dimension: str, *, minimum: float | None = None,
             strict_minimum: bool = True, maximum: float | None = None) -> float:
    """The SI value of one config entry.

    Parameters
    ----------
    key : the config key, for error messages (e.g. ``"pipe.wall_thickness"``).
    value : an int/float (SI; radians for angles) or a string ``"<number> <unit>"``.
    dimension : one of :data:`DIMENSIONS`.
    minimum, strict_minimum : the value must be > minimum (or >= if not strict).
    maximum : the value must be < maximum.

    Raises :class:`~heavyrod.errors.InputError` naming ``key``, the value and what is expected.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise InputError(key, value, _expected(dimension))
    try:
        si = _quantity(key, value, dimension) if isinstance(value, str) else float(value)
    except OverflowError:  # a Python int beyond the float range
        si = math.inf
    if not math.isfinite(si):
        raise InputError(key, value, _expected(dimension) + " (finite)")
    unit = DIMENSIONS[dimension] or "(dimensionless)"
    if minimum is not None and (si <= minimum if strict_minimum else si < minimum):
        relation = ">" if strict_minimum else ">="
        raise InputError(key, value, f"a value {relation} {minimum:g} {unit} (got {si:.6g} {unit})")
    if maximum is not None and not si < maximum:
        raise InputError(key, value, f"a value < {maximum:g} {unit} (got {si:.6g} {unit})")
    return si
