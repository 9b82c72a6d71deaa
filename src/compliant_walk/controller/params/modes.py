"""The named choices of the parameters: the gait mode and the CoM transfer profile.

They are ``StrEnum``s: a member equals its value (``GaitMode.DYNAMIC == "dynamic"``), keys
the per-mode tables as the string does, and writes as the plain string (``str``, f-strings,
JSON, CSV), so a scenario file's ``mode = "dynamic"`` and the run files keep their text.
:func:`choice` turns a string into the member, with a ConfigError naming the key and the
valid values.
"""

from __future__ import annotations

from enum import StrEnum
from typing import TypeVar

from compliant_walk.errors import ConfigError

E = TypeVar("E", bound=StrEnum)


class GaitMode(StrEnum):
    """The gait: CoM over the stance foot, the paper's quasi-dynamic (III-C), or the DCM gait."""

    STATIC = "static"
    QUASI_DYNAMIC = "quasi-dynamic"
    DYNAMIC = "dynamic"


class ComProfile(StrEnum):
    """The CoM transfer profile: the paper's cubic, or a quintic without acceleration steps."""

    CUBIC = "cubic"
    QUINTIC = "quintic"


def choice(enum: type[E], value: object, key: str, source: str | None = None) -> E:
    """``value`` (a member or its string) as the member of ``enum``.

    Raises:
        ConfigError: ``value`` is none of ``enum``'s values; names ``key`` and the valid values.
    """
    if isinstance(value, str):
        try:
            return enum(value)
        except ValueError:
            pass
    valid = ", ".join(f'"{member}"' for member in enum)
    raise ConfigError(f"{value!r} is not valid; expected one of {valid}", key=key, source=source)
