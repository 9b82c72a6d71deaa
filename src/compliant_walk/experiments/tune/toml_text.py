"""Scenario data (a parsed TOML document) back to TOML text, for the tuned scenario files.

Enough of TOML for scenario files: top-level keys, tables (``[gait]``, nested ones as
``[a.b]``) and arrays of tables (``[[push]]``); strings, booleans, integers, floats and
arrays of them. The text is read back and must give the same data (else ValueError).
"""

from __future__ import annotations

import json
import math
import re
import tomllib
from collections.abc import Mapping
from typing import Any

_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(key: str) -> str:
    return key if _BARE.match(key) else json.dumps(key)


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string: JSON's escapes are TOML's
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    raise TypeError(f"no TOML form for {type(value).__name__}: {value!r}")


def _is_table_array(value: Any) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, Mapping) for v in value)


def _body(table: Mapping[str, Any], prefix: str, lines: list[str]) -> None:
    for key, value in table.items():
        if not isinstance(value, Mapping) and not _is_table_array(value):
            lines.append(f"{_key(key)} = {_value(value)}")
    for key, value in table.items():
        name = f"{prefix}{_key(key)}"
        if isinstance(value, Mapping):
            lines += ["", f"[{name}]"]
            _body(value, f"{name}.", lines)
        elif _is_table_array(value):
            for item in value:
                lines += ["", f"[[{name}]]"]
                _body(item, f"{name}.", lines)


def toml_text(data: Mapping[str, Any], header: str = "") -> str:
    """``data`` as TOML, after ``header`` (comment lines, each written with ``# ``)."""
    lines = [f"# {line}".rstrip() for line in header.splitlines()]
    _body(data, "", lines)
    text = "\n".join(lines).lstrip("\n") + "\n"
    if tomllib.loads(text) != dict(data):
        raise ValueError("the TOML text does not read back as the data it was written from")
    return text
