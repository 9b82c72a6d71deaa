"""The ``[terrain]`` table of a scenario: flat ground, a rocker board or a step.

Terrain is built into the plant only; the controller is never told about it (it walks as
if the ground were flat). ``position`` and ``length`` mean different things for a rocker
board and a step, so each terrain type has its own dataclass and :class:`TerrainSpec`
holds the type plus the one that applies.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from compliant_walk.errors import ConfigError
from compliant_walk.params import check_value, field_docs, param

TERRAIN_TYPES = ("flat", "rocker", "step")
ROCKER_AXES = ("across", "along")
MIN_BOARD_THICKNESS_M = 0.005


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


@dataclass(frozen=True)
class RockerSpec:
    """A rocker board: a rigid board on a hinge that the robot's weight tips (paper III-B, III-C)."""

    length: float = param(1.2, lo=0.0, lo_open=True, hi=10.0, unit="m",
                          doc="board extent along the walking direction x")
    width: float = param(0.9, lo=0.0, lo_open=True, hi=10.0, unit="m", doc="board extent along y")
    axis: str = param("across", choices=ROCKER_AXES,
                      doc="across: rocking axis along y (paper III-B); along: axis along x (III-C)")
    axis_height: float = param(0.07, lo=0.0, lo_open=True, hi=0.3, unit="m", doc="rocking axis above the floor")
    max_slope_deg: float = param(5.0, lo=0.0, lo_open=True, hi=45.0, hi_open=True, unit="deg",
                                 doc="tilt at which the board's edge rests on the floor")
    position: tuple = param((1.0, 0.0), length=2, unit="m", doc="board centre in world x, y")
    mass: float = param(15.0, lo=0.0, lo_open=True, hi=1000.0, unit="kg", doc="board mass")

    def __post_init__(self) -> None:
        validate_fields(self, "terrain.")
        half = 0.5 * (self.length if self.axis == "across" else self.width)
        if self.underside_depth_m < MIN_BOARD_THICKNESS_M:
            limit = math.degrees(math.asin(min(1.0, (self.axis_height - MIN_BOARD_THICKNESS_M) / half)))
            raise ConfigError(f"{self.max_slope_deg!r} deg cannot be reached: a board {2 * half} m across its axis, "
                              f"hinged {self.axis_height} m up, touches the floor before that; valid range "
                              f"(0, {limit:.2f}) deg for this length and axis_height", key="terrain.max_slope_deg")

    @property
    def underside_depth_m(self) -> float:
        """Board thickness below the axis (its top passes through the axis) so that the
        edge rests on the floor exactly at ``max_slope_deg`` [m]."""
        half = 0.5 * (self.length if self.axis == "across" else self.width)
        slope = math.radians(self.max_slope_deg)
        return (self.axis_height - half * math.sin(slope)) / math.cos(slope)


@dataclass(frozen=True)
class StepSpec:
    """A step in the ground across the walking direction: up (height > 0) or down (< 0)."""

    height: float = param(0.05, lo=-0.2, hi=0.2, unit="m", doc="step height; negative for a step down")
    position: float = param(0.8, lo=-100.0, hi=100.0, unit="m", doc="world x of the step edge")
    length: float | None = param(None, lo=0.0, lo_open=True, hi=100.0, unit="m",
                                 doc="platform length before the ground returns to 0; unset: endless")

    def __post_init__(self) -> None:
        validate_fields(self, "terrain.")


_SPECS: dict[str, type | None] = {"flat": None, "rocker": RockerSpec, "step": StepSpec}


@dataclass(frozen=True)
class TerrainSpec:
    """The ground of a scenario.

    Attributes:
        type: "flat", "rocker" or "step".
        rocker: board parameters when ``type == "rocker"`` (defaults filled in), else None.
        step: step parameters when ``type == "step"`` (defaults filled in), else None.
    """

    type: str = "flat"
    rocker: RockerSpec | None = None
    step: StepSpec | None = None

    def __post_init__(self) -> None:
        if self.type not in TERRAIN_TYPES:
            raise ConfigError(f"{self.type!r} is not valid; expected one of "
                              + ", ".join(f'"{t}"' for t in TERRAIN_TYPES), key="terrain.type")
        if self.type == "rocker" and self.rocker is None:
            object.__setattr__(self, "rocker", RockerSpec())
        if self.type == "step" and self.step is None:
            object.__setattr__(self, "step", StepSpec())
        for name in ("rocker", "step"):
            spec = getattr(self, name)
            if spec is not None and self.type != name:
                raise ConfigError(f"{name} parameters given but terrain type is {self.type!r}", key="terrain.type")
            expected = _SPECS[name]
            if spec is not None and expected is not None and not isinstance(spec, expected):
                raise ConfigError(f"expected a {expected.__name__}, got {type(spec).__name__}", key=f"terrain.{name}")

    @property
    def is_flat(self) -> bool:
        """True for level ground everywhere."""
        return self.type == "flat"


def terrain_keys(terrain_type: str) -> tuple[str, ...]:
    """The keys a ``[terrain]`` table of this type may hold, ``type`` included, sorted."""
    spec = _SPECS[terrain_type]
    names = [f.name for f in dataclasses.fields(spec)] if spec is not None else []
    return tuple(sorted(["type", *names]))


def terrain_from_table(table: Mapping[str, Any] | None, source: str | None = None) -> TerrainSpec:
    """Build a :class:`TerrainSpec` from a TOML ``[terrain]`` table (``None``: flat ground).

    Raises:
        ConfigError: unknown type, a key that does not belong to the type, or a bad value;
            the message names ``source`` and the dotted key.
    """
    table = dict(table or {})
    kind = table.pop("type", "flat")
    if kind not in TERRAIN_TYPES:
        choices = ", ".join(f'"{t}"' for t in TERRAIN_TYPES)
        raise ConfigError(f"{kind!r} is not valid; expected one of {choices}", key="terrain.type", source=source)
    valid = terrain_keys(kind)
    for key in table:
        if key not in valid:
            raise ConfigError(f"unknown key for terrain type '{kind}'. Valid keys: {', '.join(valid)}",
                              key=f"terrain.{key}", source=source)
    spec_cls = _SPECS[kind]
    if spec_cls is None:
        return TerrainSpec(type=kind)
    fields = {f.name: f for f in dataclasses.fields(spec_cls)}
    kwargs = {key: check_value(fields[key], value, f"terrain.{key}", source) for key, value in table.items()}
    try:
        spec = spec_cls(**kwargs)
    except ConfigError as err:
        raise ConfigError(err.detail, key=err.key, source=source) from None
    return TerrainSpec(type=kind, **{kind: spec})


def terrain_key_docs() -> list[tuple[str, Any, str, str]]:
    """(dotted key, default, valid range, description) of every terrain key, for docs and the CLI."""
    rows: list[tuple[str, Any, str, str]] = [
        ("terrain.type", "flat", "one of " + ", ".join(f'"{t}"' for t in TERRAIN_TYPES),
         "kind of ground; the keys below apply to the type named in brackets")]
    for kind, spec in (("rocker", RockerSpec), ("step", StepSpec)):
        for name, default, valid, doc in field_docs(spec):
            rows.append((f"terrain.{name}", default, valid, f"[{kind}] {doc}"))
    return rows
