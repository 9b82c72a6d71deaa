"""Typed, range-checked parameters for frozen dataclasses.

A parameter is declared with :func:`param`, which records its unit, valid range and a
one-line description in the field's metadata. :func:`check_fields` validates an instance
(called from ``__post_init__``) and :func:`from_mapping` builds one from a TOML table,
rejecting unknown keys and wrong types with a :class:`ConfigError` that names the key and
the valid range.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any, TypeVar

from compliant_walk.errors import ConfigError

T = TypeVar("T")


def param(default: Any, *, lo: float | None = None, hi: float | None = None, unit: str = "",
          doc: str = "", choices: tuple[str, ...] | None = None, length: int | None = None,
          lo_open: bool = False, hi_open: bool = False) -> Any:
    """A dataclass field with a documented unit and valid range (inclusive unless *_open)."""
    meta = {"lo": lo, "hi": hi, "unit": unit, "doc": doc, "choices": choices,
            "length": length, "lo_open": lo_open, "hi_open": hi_open}
    if isinstance(default, list | dict):
        raise TypeError("use tuples for sequence defaults")
    return dataclasses.field(default=default, metadata=meta)


def describe_range(meta: Mapping[str, Any]) -> str:
    """Human-readable valid range of a parameter, e.g. '(0, 1] m'."""
    if meta.get("choices"):
        return "one of " + ", ".join(f'"{c}"' for c in meta["choices"])
    lo, hi = meta.get("lo"), meta.get("hi")
    left = "(" if meta.get("lo_open") or lo is None else "["
    right = ")" if meta.get("hi_open") or hi is None else "]"
    text = f"{left}{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}{right}"
    if meta.get("length"):
        text = f"{meta['length']} numbers, each in {text}"
    unit = meta.get("unit")
    return f"{text} {unit}".rstrip()


def _check_number(value: Any, meta: Mapping[str, Any], key: str, source: str | None) -> None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"expected a number in {describe_range(meta)}, got {value!r}", key=key, source=source)
    if not math.isfinite(value):
        raise ConfigError(f"must be finite, valid range {describe_range(meta)}", key=key, source=source)
    lo, hi = meta.get("lo"), meta.get("hi")
    bad_lo = lo is not None and (value <= lo if meta.get("lo_open") else value < lo)
    bad_hi = hi is not None and (value >= hi if meta.get("hi_open") else value > hi)
    if bad_lo or bad_hi:
        raise ConfigError(f"{value!r} is out of range; valid range {describe_range(meta)}", key=key, source=source)


def check_value(field: dataclasses.Field, value: Any, key: str, source: str | None = None) -> Any:
    """Validate one value against a field's declared type and range; return it normalised."""
    meta = field.metadata
    default = field.default
    if meta.get("choices") is not None:
        if value not in meta["choices"]:
            raise ConfigError(f"{value!r} is not valid; expected {describe_range(meta)}", key=key, source=source)
        return value
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ConfigError(f"expected true or false, got {value!r}", key=key, source=source)
        return value
    if isinstance(default, str):
        if not isinstance(value, str):
            raise ConfigError(f"expected a string, got {value!r}", key=key, source=source)
        return value
    if isinstance(default, tuple) or meta.get("length"):
        if default is None and value is None:  # an optional list of numbers, not given
            return None
        n = meta.get("length") or len(default)
        if not isinstance(value, list | tuple) or len(value) != n:
            raise ConfigError(f"expected {describe_range(meta)}, got {value!r}", key=key, source=source)
        for item in value:
            _check_number(item, meta, key, source)
        return tuple(float(v) for v in value)
    if isinstance(default, int) and not isinstance(default, bool):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"expected an integer in {describe_range(meta)}, got {value!r}", key=key, source=source)
        _check_number(value, meta, key, source)
        return value
    if default is None:  # optional number
        if value is None:
            return None
        _check_number(value, meta, key, source)
        return float(value)
    _check_number(value, meta, key, source)
    return float(value)


def check_fields(obj: Any, prefix: str = "") -> None:
    """Validate every declared field of a dataclass instance (use in ``__post_init__``)."""
    for field in dataclasses.fields(obj):
        if "lo" not in field.metadata:
            continue
        check_value(field, getattr(obj, field.name), prefix + field.name)


def from_mapping(cls: type[T], table: Mapping[str, Any] | None, *, prefix: str = "",
                 source: str | None = None, **extra: Any) -> T:
    """Build ``cls`` from a TOML table, rejecting unknown keys and bad values."""
    table = dict(table or {})
    fields = {f.name: f for f in dataclasses.fields(cls) if "lo" in f.metadata}
    kwargs: dict[str, Any] = dict(extra)
    for key, value in table.items():
        full = prefix + key
        if key not in fields:
            raise ConfigError(f"unknown key. Valid keys here: {', '.join(sorted(fields))}", key=full, source=source)
        kwargs[key] = check_value(fields[key], value, full, source)
    try:
        return cls(**kwargs)
    except ConfigError as err:
        raise ConfigError(err.detail, key=err.key, source=source) from None


def field_docs(cls: type) -> list[tuple[str, Any, str, str]]:
    """(name, default, valid range, description) for every declared field; for docs and CLI."""
    rows = []
    for f in dataclasses.fields(cls):
        if "lo" in f.metadata:
            rows.append((f.name, f.default, describe_range(f.metadata), f.metadata.get("doc", "")))
    return rows
