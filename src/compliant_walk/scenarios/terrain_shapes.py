"""Ground shapes of the ``[terrain]`` table beyond the rocker board and the step: a ramp,
stairs, rough ground (a heightfield), patches of other friction and stiffness, and their
extent along x (a course puts them end to end).

Each shape starts at world x = ``position`` at the height the ground has there (0 for a
terrain of its own) and, as a terrain of its own, the level ground after it goes on
endlessly at the height where it ends. The controller is never told about any of it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from compliant_walk.errors import ConfigError
from compliant_walk.params import param
from compliant_walk.scenarios.terrain_fields import validate_fields

MAX_SEED = 2**31 - 1


@dataclass(frozen=True)
class RampSpec:
    """A plane slope up (``angle_deg`` > 0) or down, then level ground at the height it reached."""

    angle_deg: float = param(8.0, lo=-20.0, hi=20.0, unit="deg", doc="slope; negative: down")
    position: float = param(0.7, lo=-100.0, hi=100.0, unit="m", doc="world x where the slope starts")
    length: float = param(1.5, lo=0.0, lo_open=True, hi=20.0, unit="m", doc="length along the slope")

    def __post_init__(self) -> None:
        validate_fields(self, "terrain.")

    @property
    def extent_m(self) -> float:
        """Length along x [m]."""
        return self.length * math.cos(math.radians(self.angle_deg))

    @property
    def rise_m(self) -> float:
        """Height gained from start to end [m] (negative: down)."""
        return self.length * math.sin(math.radians(self.angle_deg))


@dataclass(frozen=True)
class StairsSpec:
    """A flight of equal steps, up (``rise`` > 0) or down; the last tread goes on level."""

    steps: int = param(5, lo=1, hi=50, doc="number of steps")
    rise: float = param(0.1, lo=-0.2, hi=0.2, unit="m", doc="height of each step; negative: down")
    run: float = param(0.3, lo=0.05, hi=2.0, unit="m", doc="depth of each tread along x")
    position: float = param(0.7, lo=-100.0, hi=100.0, unit="m", doc="world x of the first step's edge")

    def __post_init__(self) -> None:
        validate_fields(self, "terrain.")
        if self.rise == 0.0:
            raise ConfigError("0.0 is not valid: stairs need a rise; valid range [-0.2, 0.2] m, not 0",
                              key="terrain.rise")

    @property
    def extent_m(self) -> float:
        """From the first edge to the end of the last tread, one run long [m] (as a terrain of
        its own, the last tread goes on)."""
        return self.steps * self.run

    @property
    def rise_m(self) -> float:
        return self.steps * self.rise


@dataclass(frozen=True)
class RoughSpec:
    """Uneven ground: a heightfield of smooth random bumps and hollows around the ground's
    level, ``amplitude`` at the highest and lowest, built at build time from ``seed``."""

    amplitude: float = param(0.02, lo=0.0, lo_open=True, hi=0.1, unit="m",
                             doc="largest height above and depth below the level ground")
    wavelength: float = param(0.4, lo=0.1, hi=5.0, unit="m", doc="typical distance from a bump to the next")
    seed: int = param(0, lo=0, hi=MAX_SEED, doc="seed of the random heights")
    position: float = param(0.5, lo=-100.0, hi=100.0, unit="m",
                            doc="world x where the rough ground starts (it fades in over one wavelength)")
    length: float | None = param(None, lo=0.0, lo_open=True, hi=20.0, unit="m",
                                 doc="extent along x before level ground again (it fades out over one "
                                     "wavelength); unset: 10 m")

    def __post_init__(self) -> None:
        validate_fields(self, "terrain.")
        if self.length is not None and self.length < 2.0 * self.wavelength:
            raise ConfigError(f"{self.length!r} is shorter than two wavelengths ({2 * self.wavelength!r} m): "
                              f"valid range [{2 * self.wavelength!r}, 20.0] m for this wavelength",
                              key="terrain.length")

    @property
    def extent_m(self) -> float:
        return ROUGH_DEFAULT_LENGTH_M if self.length is None else self.length

    @property
    def rise_m(self) -> float:
        return 0.0


ROUGH_DEFAULT_LENGTH_M = 10.0


@dataclass(frozen=True)
class ZoneSpec:
    """One patch of ground along x with its own friction and contact stiffness."""

    position: float = param(1.0, lo=-100.0, hi=100.0, unit="m", doc="world x where the patch starts")
    length: float = param(1.0, lo=0.0, lo_open=True, hi=100.0, unit="m", doc="patch extent along x")
    friction: float = param(0.3, lo=0.0, lo_open=True, hi=3.0, doc="sliding friction coefficient on the patch")
    stiffness: float | None = param(None, lo=0.002, hi=0.2, unit="s",
                                    doc="MuJoCo solref time constant on the patch (larger: softer); unset: "
                                        "as the rest of the ground")

    def __post_init__(self) -> None:
        validate_fields(self, "terrain.zones.")


@dataclass(frozen=True)
class PatchesSpec:
    """Level ground with zones of other friction and stiffness (``[[terrain.zones]]``), in
    order along x, not overlapping."""

    zones: tuple[ZoneSpec, ...] = (ZoneSpec(),)

    def __post_init__(self) -> None:
        zones = tuple(self.zones)
        object.__setattr__(self, "zones", zones)
        if not zones:
            raise ConfigError("patches need at least one [[terrain.zones]]", key="terrain.zones")
        for i, zone in enumerate(zones):
            if not isinstance(zone, ZoneSpec):
                raise ConfigError(f"expected a ZoneSpec, got {type(zone).__name__}", key=f"terrain.zones[{i}]")
            if i and zone.position < zones[i - 1].position + zones[i - 1].length - 1e-9:
                end = zones[i - 1].position + zones[i - 1].length
                raise ConfigError(f"{zone.position!r} overlaps the zone before, which ends at {end!r} m; zones "
                                  f"go in order along x: valid range [{end!r}, 100.0] m",
                                  key=f"terrain.zones[{i}].position")

    @property
    def position(self) -> float:
        return self.zones[0].position

    @property
    def extent_m(self) -> float:
        return self.zones[-1].position + self.zones[-1].length - self.zones[0].position

    @property
    def rise_m(self) -> float:
        return 0.0
