"""Validation of TOML tables against a schema: every error names the key and what is allowed.

A schema maps key names to :class:`Key` descriptions; unknown keys, missing
required keys, wrong types and out-of-range values raise :class:`SchemaError`
with the table's location (e.g. ``[simulation]`` or ``[[string.sections]] #2``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field


class SchemaError(ValueError):
    """A document does not match its schema."""


@dataclass(frozen=True)
class Key:
    """One key: ``kind`` is number, integer, bool, string, numbers, strings (lists) or tables.

    low/high bound numbers (and each element of numbers), ``open_low`` excludes the
    low bound; ``length`` bounds the length of lists; ``choices`` lists allowed
    strings; ``table`` is the schema of each element of a tables key.
    """

    kind: str
    unit: str = ""
    low: float | None = None
    high: float | None = None
    open_low: bool = False
    required: bool = True
    default: object = None
    length: tuple[int, int] = (0, 1_000_000)
    choices: tuple[str, ...] = ()
    table: Mapping[str, Key] = field(default_factory=dict)
    #: Added to the message when a required key is missing (another way to give it).
    hint: str = ""

    def allowed(self) -> str:
        unit = f" {self.unit}" if self.unit else ""
        parts = []
        if self.low is not None:
            parts.append(f"{'>' if self.open_low else '>='} {self.low:g}{unit}")
        if self.high is not None:
            parts.append(f"<= {self.high:g}{unit}")
        text = " and ".join(parts) or f"any finite value{unit}"
        if self.kind == "integer":
            text = f"an integer {text}"
        return text


def number(
    unit: str = "",
    low: float | None = None,
    high: float | None = None,
    *,
    positive: bool = False,
    required: bool = True,
    default: object = None,
) -> Key:
    """A real number key; ``positive`` means > low (low defaults to 0 then)."""
    if positive and low is None:
        low = 0.0
    return Key("number", unit, low, high, positive, required, default)


def validate(table: object, schema: Mapping[str, Key], where: str) -> dict[str, object]:
    """The table with defaults filled in, or SchemaError naming ``where`` and the key."""
    if not isinstance(table, Mapping):
        raise SchemaError(f"{where} must be a table, got {table!r}")
    unknown = [k for k in table if k not in schema]
    if unknown:
        raise SchemaError(f"{where} unknown key '{unknown[0]}': allowed keys are {', '.join(schema)}")
    result: dict[str, object] = {}
    for name, key in schema.items():
        if name not in table:
            if key.required:
                hint = f"; {key.hint}" if key.hint else ""
                raise SchemaError(
                    f"{where} missing key '{name}' ({key.kind}{' in ' + key.unit if key.unit else ''}{hint})"
                )
            if key.default is not None:
                result[name] = key.default
            continue
        result[name] = _value(table[name], key, f"{where} {name}")
    return result


def _value(value: object, key: Key, where: str) -> object:
    if key.kind == "tables":
        if not isinstance(value, list):
            raise SchemaError(f"{where} must be an array of tables")
        _length(value, key, where)
        return [validate(item, key.table, f"{where} #{i + 1}:") for i, item in enumerate(value)]
    if key.kind == "numbers":
        if not isinstance(value, list):
            raise SchemaError(f"{where} = {value!r} must be a list of numbers")
        _length(value, key, where)
        return [_number(v, key, f"{where}[{i}]") for i, v in enumerate(value)]
    if key.kind == "strings":
        if not (isinstance(value, list) and all(isinstance(v, str) for v in value)):
            raise SchemaError(f"{where} = {value!r} must be a list of strings")
        return value
    if key.kind == "bool":
        if not isinstance(value, bool):
            raise SchemaError(f"{where} = {value!r} must be true or false")
        return value
    if key.kind == "string":
        if not isinstance(value, str) or (key.choices and value not in key.choices):
            allowed = ", ".join(f'"{c}"' for c in key.choices) if key.choices else "a string"
            raise SchemaError(f"{where} = {value!r} is not allowed: allowed {allowed}")
        return value
    return _number(value, key, where)


def _length(value: list, key: Key, where: str) -> None:
    lo, hi = key.length
    if not lo <= len(value) <= hi:
        raise SchemaError(f"{where} has {len(value)} entries: allowed {lo} to {hi}")


def _number(value: object, key: Key, where: str) -> float | int:
    if key.kind == "integer":
        if isinstance(value, bool) or not isinstance(value, int):
            raise SchemaError(f"{where} = {value!r} must be an integer: allowed {key.allowed()}")
    elif isinstance(value, bool) or not isinstance(value, int | float):
        raise SchemaError(f"{where} = {value!r} must be a number: allowed {key.allowed()}")
    elif key.kind == "number":  # list elements keep their type: a sweep may vary an integer key
        value = float(value)
    ok = math.isfinite(value)
    if key.low is not None:
        ok = ok and (value > key.low if key.open_low else value >= key.low)
    if key.high is not None:
        ok = ok and value <= key.high
    if not ok:
        raise SchemaError(f"{where} = {value!r} is out of range: allowed {key.allowed()}")
    return value
