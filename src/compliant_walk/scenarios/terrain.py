"""The ``[terrain]`` table of a scenario: flat ground, a rocker board, a step, a ramp,
stairs, rough ground, patches of other friction, or a course of several end to end.

Terrain is built into the plant only; the controller is never told about it (it walks as
if the ground were flat). ``position`` and ``length`` mean different things for each
terrain type, so each type has its own dataclass and :class:`TerrainSpec` holds the type
plus the one that applies (a course: its segments, each a :class:`TerrainSpec`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from compliant_walk.errors import ConfigError
from compliant_walk.params import check_value, field_docs, param
from compliant_walk.scenarios.terrain_fields import validate_fields
from compliant_walk.scenarios.terrain_shapes import PatchesSpec, RampSpec, RoughSpec, StairsSpec, ZoneSpec

TERRAIN_TYPES = ("flat", "rocker", "step", "ramp", "stairs", "rough", "patches", "course")
SEGMENT_TYPES = ("ramp", "stairs", "rough", "patches", "rocker")
ROCKER_AXES = ("across", "along")
MIN_BOARD_THICKNESS_M = 0.005
STEP_REACH_M = 30.0  # an endless step's platform, as far as the ground reaches
__all__ = ["TERRAIN_TYPES", "SEGMENT_TYPES", "RockerSpec", "StepSpec", "RampSpec", "StairsSpec", "RoughSpec",
           "PatchesSpec", "ZoneSpec", "TerrainSpec", "Placed", "placements", "terrain_from_table",
           "terrain_keys", "terrain_key_docs", "validate_fields", "spec_class"]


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


_SPECS: dict[str, type | None] = {"flat": None, "rocker": RockerSpec, "step": StepSpec, "ramp": RampSpec,
                                  "stairs": StairsSpec, "rough": RoughSpec, "patches": PatchesSpec, "course": None}
_SHAPES = ("rocker", "step", "ramp", "stairs", "rough", "patches")


def spec_class(terrain_type: str) -> type | None:
    """The dataclass of a terrain type's keys (None: flat ground, or a course of segments)."""
    return _SPECS.get(terrain_type)


@dataclass(frozen=True)
class TerrainSpec:
    """The ground of a scenario.

    Attributes:
        type: one of :data:`TERRAIN_TYPES`.
        rocker, step, ramp, stairs, rough, patches: the parameters of that type when it is
            the type (defaults filled in), else None.
        segments: a course's segments in order along x, each a :class:`TerrainSpec` of one of
            :data:`SEGMENT_TYPES`; empty for any other type.
    """

    type: str = "flat"
    rocker: RockerSpec | None = None
    step: StepSpec | None = None
    ramp: RampSpec | None = None
    stairs: StairsSpec | None = None
    rough: RoughSpec | None = None
    patches: PatchesSpec | None = None
    segments: tuple[TerrainSpec, ...] = ()

    def __post_init__(self) -> None:
        if self.type not in TERRAIN_TYPES:
            raise ConfigError(f"{self.type!r} is not valid; expected one of "
                              + ", ".join(f'"{t}"' for t in TERRAIN_TYPES), key="terrain.type")
        if self.type in _SHAPES and getattr(self, self.type) is None:
            object.__setattr__(self, self.type, _SPECS[self.type]())
        for name in _SHAPES:
            spec = getattr(self, name)
            if spec is not None and self.type != name:
                raise ConfigError(f"{name} parameters given but terrain type is {self.type!r}", key="terrain.type")
            expected = _SPECS[name]
            if spec is not None and not isinstance(spec, expected):
                raise ConfigError(f"expected a {expected.__name__}, got {type(spec).__name__}", key=f"terrain.{name}")
        object.__setattr__(self, "segments", tuple(self.segments))
        if self.type != "course" and self.segments:
            raise ConfigError(f"segments given but terrain type is {self.type!r}", key="terrain.type")
        if self.type == "course":
            _check_course(self.segments)

    @property
    def is_flat(self) -> bool:
        """True for level ground everywhere."""
        return self.type == "flat"

    @property
    def shape(self):
        """The parameters of this type (None for flat ground and a course)."""
        return getattr(self, self.type) if self.type in _SHAPES else None

    @property
    def board(self) -> RockerSpec | None:
        """The rocker board, on its own or in a course (at most one), else None."""
        if self.type == "course":
            return next((s.rocker for s in self.segments if s.type == "rocker"), None)
        return self.rocker


def _check_course(segments: tuple[TerrainSpec, ...]) -> None:
    if not segments:
        raise ConfigError("a course needs at least one [[terrain.segments]]", key="terrain.segments")
    end = -math.inf
    for i, seg in enumerate(segments):
        key = f"terrain.segments[{i}]"
        if not isinstance(seg, TerrainSpec) or seg.type not in SEGMENT_TYPES:
            kind = seg.type if isinstance(seg, TerrainSpec) else type(seg).__name__
            raise ConfigError(f"{kind!r} is not valid; expected one of " + ", ".join(f'"{t}"' for t in SEGMENT_TYPES),
                              key=key + ".type")
        start = _start_x(seg)
        if start < end - 1e-9:
            raise ConfigError(f"{start!r} starts before the segment before ends, at {end!r} m; segments go in "
                              f"order along x: valid range [{end!r}, 100.0] m", key=key + ".position")
        if math.isinf(_extent_x(seg)) and i + 1 < len(segments):
            raise ConfigError("only the last segment may go on endlessly", key=key)
        end = start + _extent_x(seg)
    if sum(seg.type == "rocker" for seg in segments) > 1:
        raise ConfigError("a course holds at most one rocker board", key="terrain.segments")


def _start_x(seg: TerrainSpec) -> float:
    """World x where a segment starts [m] (a rocker board: its near edge)."""
    if seg.type == "rocker":
        return seg.rocker.position[0] - 0.5 * seg.rocker.length
    return seg.shape.position


def _extent_x(seg: TerrainSpec) -> float:
    if seg.type == "rocker":
        return seg.rocker.length
    return seg.shape.extent_m


def _rise(seg: TerrainSpec) -> float:
    return seg.shape.rise_m if seg.type in ("ramp", "stairs") else 0.0


@dataclass(frozen=True)
class Placed:
    """A shape where it lies: from world x ``x0`` at ground height ``z0`` to ``x1`` at ``z1`` [m]."""

    spec: TerrainSpec
    x0: float
    z0: float
    x1: float
    z1: float


def placements(terrain: TerrainSpec) -> tuple[Placed, ...]:
    """The shapes of ``terrain`` in order along x, each at the height the ground has where it
    starts (0 before the first); between them and after the last the ground is level. A
    step down is a shape from its edge down; flat ground has none."""
    segments = terrain.segments if terrain.type == "course" else (() if terrain.is_flat else (terrain,))
    out, z = [], 0.0
    for seg in segments:
        if seg.type == "step":
            x0 = seg.step.position
            out.append(Placed(seg, x0, z, x0 + (seg.step.length or STEP_REACH_M), z))
            continue
        x0 = _start_x(seg)
        out.append(Placed(seg, x0, z, x0 + _extent_x(seg), z + _rise(seg)))
        z += _rise(seg)
    return tuple(out)


def terrain_keys(terrain_type: str) -> tuple[str, ...]:
    """The keys a ``[terrain]`` table of this type may hold, ``type`` included, sorted."""
    if terrain_type == "course":
        return ("segments", "type")
    spec = _SPECS[terrain_type]
    names = [f.name for f in dataclasses.fields(spec)] if spec is not None else []
    return tuple(sorted(["type", *names]))


def terrain_from_table(table: Mapping[str, Any] | None, source: str | None = None) -> TerrainSpec:
    """Build a :class:`TerrainSpec` from a TOML ``[terrain]`` table (``None``: flat ground).

    Raises:
        ConfigError: unknown type, a key that does not belong to the type, or a bad value;
            the message names ``source`` and the dotted key.
    """
    try:
        return _from_table(dict(table or {}), "terrain.", TERRAIN_TYPES, source, None)
    except ConfigError as err:
        raise ConfigError(err.detail, key=err.key, source=source) from None


def _from_table(table: dict, prefix: str, types: tuple[str, ...], source: str | None,
                after: float | None) -> TerrainSpec:
    """One terrain (``after``: where the course's previous segment ends, for an unset position)."""
    kind = table.pop("type", "flat" if after is None else None)
    if kind not in types:
        choices = ", ".join(f'"{t}"' for t in types)
        raise ConfigError(f"{kind!r} is not valid; expected one of {choices}", key=prefix + "type", source=source)
    valid = terrain_keys(kind)
    for key in table:
        if key not in valid:
            raise ConfigError(f"unknown key for terrain type '{kind}'. Valid keys: {', '.join(valid)}",
                              key=prefix + key, source=source)
    if kind == "course":
        return TerrainSpec(type=kind, segments=_segments(table.get("segments"), prefix, source))
    spec_cls = _SPECS[kind]
    if spec_cls is None:
        return TerrainSpec(type=kind)
    if kind == "patches":
        return TerrainSpec(type=kind, patches=_patches(table.get("zones"), prefix, source))
    if after is not None and "position" not in table:
        table["position"] = [after + 0.5 * table.get("length", RockerSpec.length), 0.0] if kind == "rocker" else after
    fields = {f.name: f for f in dataclasses.fields(spec_cls)}
    kwargs = {key: check_value(fields[key], value, prefix + key, source) for key, value in table.items()}
    try:
        spec = spec_cls(**kwargs)
    except ConfigError as err:
        raise ConfigError(err.detail, key=prefix + err.key.removeprefix("terrain."), source=source) from None
    return TerrainSpec(type=kind, **{kind: spec})


def _tables(value: Any, key: str, source: str | None) -> list[dict]:
    if not isinstance(value, list) or not value or not all(isinstance(v, Mapping) for v in value):
        raise ConfigError(f"expected one or more [[{key}]] tables, got {value!r}", key=key, source=source)
    return [dict(v) for v in value]


def _patches(value: Any, prefix: str, source: str | None) -> PatchesSpec:
    zones = []
    fields = {f.name: f for f in dataclasses.fields(ZoneSpec)}
    for i, zone in enumerate(_tables(value, prefix + "zones", source)):
        key = f"{prefix}zones[{i}]."
        for name in zone:
            if name not in fields:
                raise ConfigError(f"unknown key. Valid keys here: {', '.join(sorted(fields))}", key=key + name,
                                  source=source)
        zones.append(ZoneSpec(**{n: check_value(fields[n], v, key + n, source) for n, v in zone.items()}))
    try:
        return PatchesSpec(zones=tuple(zones))
    except ConfigError as err:
        raise ConfigError(err.detail, key=prefix + err.key.removeprefix("terrain."), source=source) from None


def _segments(value: Any, prefix: str, source: str | None) -> tuple[TerrainSpec, ...]:
    out: list[TerrainSpec] = []
    end = 0.0
    for i, table in enumerate(_tables(value, prefix + "segments", source)):
        seg = _from_table(table, f"{prefix}segments[{i}].", SEGMENT_TYPES, source, end)
        out.append(seg)
        end = _start_x(seg) + _extent_x(seg)
    return tuple(out)


def terrain_key_docs() -> list[tuple[str, Any, str, str]]:
    """(dotted key, default, valid range, description) of every terrain key, for docs and the CLI."""
    rows: list[tuple[str, Any, str, str]] = [
        ("terrain.type", "flat", "one of " + ", ".join(f'"{t}"' for t in TERRAIN_TYPES),
         "kind of ground; the keys below apply to the type named in brackets")]
    for kind in ("rocker", "step", "ramp", "stairs", "rough"):
        for name, default, valid, doc in field_docs(_SPECS[kind]):
            rows.append((f"terrain.{name}", default, valid, f"[{kind}] {doc}"))
    for name, default, valid, doc in field_docs(ZoneSpec):
        rows.append((f"terrain.zones.{name}", default, valid, f"[patches] {doc} ([[terrain.zones]], in order along x)"))
    rows.append(("terrain.segments", "", "one or more [[terrain.segments]] tables",
                 "[course] each a terrain of type " + ", ".join(f'"{t}"' for t in SEGMENT_TYPES) + " with its "
                 "keys, end to end along x: a segment without position starts where the one before ends"))
    return rows
