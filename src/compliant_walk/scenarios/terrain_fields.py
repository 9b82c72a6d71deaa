"""Validation of the terrain tables' frozen dataclasses."""

from __future__ import annotations

import dataclasses
from typing import Any

from compliant_walk.params import check_value


def validate_fields(obj: Any, prefix: str) -> None:
    """Check every declared field of a frozen dataclass and store its normalised value.

    Like :func:`compliant_walk.params.check_fields`, but lists become tuples and integers
    given for float fields become floats, so instances stay hashable and comparable.
    """
    for field in dataclasses.fields(obj):
        if "lo" not in field.metadata:
            continue
        value = check_value(field, getattr(obj, field.name), prefix + field.name)
        object.__setattr__(obj, field.name, value)
