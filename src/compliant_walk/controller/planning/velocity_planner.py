"""Velocity commands: the next swings' footholds from a commanded (vx, vy, yaw rate).

A command is a velocity of the midpoint of the soles in the robot's heading frame (x
forward, y left; the heading is the stance foot's yaw) and a yaw rate. One step (a double
support and a swing) lasts T = ``double_support_s + single_support_s``; each swing moves
that midpoint by T times the command:

* forward (backward): the swing foot lands ``vx T`` ahead of the stance foot, so that each
  foothold is one step length ahead of the other foot, as in the paper's plan;
* sideways: the foot on the side of the motion steps out ``2 |vy| T`` past the narrowest
  stance the gait walks (the region's least ``step_width``, 0.2 m in the dynamic gait) and
  the other closes in to it (a pair of swings moves ``2 vy T``; closing to the 0.25 m step
  width instead, 0.2 m/s fell with the mass x 1.1);
* turning: the swing foot lands ``yaw_rate T`` further round the midpoint than the stance
  foot (as a turn in place does; docs/design.md, "Turning").

A zero command plans a closing swing that lands beside the stance foot (the feet side by
side, ``step_width_m`` apart, the same yaw), after which the robot stands on both feet.

The limits of a command (:func:`command_limits`) follow from the gait and the legs: the
forward step is the dynamic gait's longest ``step_length`` (params/gait_region.py), the
backward one its longest backward swing (params/footsteps.py); the widest stance is the one
the swing leg reaches with its knee bent ``touchdown_knee_min_deg`` at the walking CoM height
(planning/reach.py), and sideways no faster than ``SIDEWAYS_WALKED_M_S`` (measured); the turn
per swing is ``TURN_STEP_MAX_DEG`` (params/config.py, from the hip yaw's range).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from compliant_walk.controller.interface.enums import LEFT, Foot
from compliant_walk.controller.params.config import TURN_STEP_MAX_DEG, GaitParams
from compliant_walk.controller.params.footsteps import BACKWARD_STEP_M, rotate_xy
from compliant_walk.controller.params.gait_region import region_of
from compliant_walk.controller.params.modes import GaitMode
from compliant_walk.errors import ConfigError

# the fastest sideways command that walked, per mode [m/s]: the leg's reach alone allows
# 0.262 m/s in the dynamic gait, but 0.24 m/s from standing fell at the third step and 0.26
# m/s after walking forward at the sixth; 0.22 m/s walks (so does 0.2 m/s with the mass x 0.9
# and x 1.1 or 0.003 rad of encoder noise)
SIDEWAYS_WALKED_M_S = {GaitMode.DYNAMIC: 0.22}
HORIZON_SWINGS = 4  # swings planned ahead at each replanning (the DCM ends at rest after them)
ZERO_EPS = 1e-9
COMMAND_NAMES = ("vx_m_s", "vy_m_s", "yaw_rate_deg_s")


@dataclass(frozen=True)
class VelocityCommand:
    """A commanded velocity in the heading frame: ``vx_m_s`` forward, ``vy_m_s`` left [m/s],
    ``yaw_rate_deg_s`` counter-clockwise [deg/s]."""

    vx_m_s: float = 0.0
    vy_m_s: float = 0.0
    yaw_rate_deg_s: float = 0.0

    def __post_init__(self) -> None:
        for name in COMMAND_NAMES:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
                raise ConfigError(f"expected a finite number, got {value!r}", key=f"command.{name}")
            object.__setattr__(self, name, float(value))

    @property
    def is_zero(self) -> bool:
        """Whether it asks the robot to stand."""
        return all(abs(getattr(self, n)) < ZERO_EPS for n in COMMAND_NAMES)


@dataclass(frozen=True)
class Reach:
    """What the swing leg reaches (planning/reach.py's LegGeometry ``legs``): the CoM
    ``com_height_m`` high, ``forward_m`` ahead of and ``inward_m`` in from the stance sole, the
    knee bent at least ``knee_min_deg`` at touchdown; steps of ``step_s`` [s], a sideways walk's
    narrowest stance ``narrow_m`` [m] (:func:`narrowest_stance_m`)."""

    legs: object
    com_height_m: float
    knee_min_deg: float
    forward_m: float
    inward_m: float
    step_s: float
    narrow_m: float

    def widest_m(self, vx_m_s: float) -> float:
        """The widest stance [m] at forward speed ``vx_m_s`` [m/s] (a foothold behind counts as under the hip)."""
        dx, _ = self.legs.touchdown_offsets(max(vx_m_s, 0.0) * self.step_s, 0.0, self.forward_m, self.inward_m)
        return widest_stance_m(self.legs, self.com_height_m, self.knee_min_deg, self.inward_m, dx)

    def sideways_m_s(self, vx_m_s: float) -> float:
        """The largest |vy| [m/s] whose wide foothold the leg reaches at ``vx_m_s``."""
        return max(0.0, self.widest_m(vx_m_s) - self.narrow_m) / (2.0 * self.step_s)


@dataclass(frozen=True)
class CommandLimits:
    """The commands a gait walks: ``vx_m_s`` in [-backward_m_s, forward_m_s], ``|vy_m_s|`` <=
    ``sideways_m_s``, ``|yaw_rate_deg_s|`` <= ``yaw_rate_deg_s`` (all >= 0), and with a
    ``reach``, a forward and a sideways speed together only where the swing leg reaches the
    foothold (:meth:`sideways_at`)."""

    forward_m_s: float
    backward_m_s: float
    sideways_m_s: float
    yaw_rate_deg_s: float
    reach: Reach | None = None

    def sideways_at(self, vx_m_s: float) -> float:
        """The largest |vy| [m/s] at forward speed ``vx_m_s``."""
        return self.sideways_m_s if self.reach is None else min(self.sideways_m_s, self.reach.sideways_m_s(vx_m_s))

    def ranges(self) -> dict[str, tuple[float, float]]:
        """Each command component's valid range, by name."""
        return {"vx_m_s": (-self.backward_m_s, self.forward_m_s), "vy_m_s": (-self.sideways_m_s, self.sideways_m_s),
                "yaw_rate_deg_s": (-self.yaw_rate_deg_s, self.yaw_rate_deg_s)}

    def text(self) -> str:
        """The valid ranges in words."""
        return ", ".join(f"{name} [{lo:.3g}, {hi:.3g}]" for name, (lo, hi) in self.ranges().items())

    def check(self, command: VelocityCommand, key: str = "command", source: str | None = None) -> None:
        """Raise a ConfigError naming ``key`` and the valid ranges if ``command`` is outside them."""
        for name, (lo, hi) in self.ranges().items():
            value = getattr(command, name)
            if not lo - ZERO_EPS <= value <= hi + ZERO_EPS:
                raise ConfigError(f"{name} = {value!r} is outside what the gait walks; valid: {self.text()} "
                                  "(docs/design.md, 'Velocity commands')", key=key, source=source)
        sideways = self.sideways_at(command.vx_m_s)
        if abs(command.vy_m_s) > sideways + ZERO_EPS:
            raise ConfigError(f"vy_m_s = {command.vy_m_s!r} with vx_m_s = {command.vx_m_s!r}: the swing leg does not "
                              f"reach that foothold (forward and out at once); valid at this vx: |vy_m_s| <= "
                              f"{sideways:.3g} (docs/design.md, 'Velocity commands')", key=key, source=source)


def widest_stance_m(legs, com_height_m: float, knee_min_deg: float, inward_m: float, dx_m: float = 0.0) -> float:
    """The widest stance [m] (sole centre to sole centre) whose swing foot the leg reaches with
    its knee bent at least ``knee_min_deg`` with the CoM ``com_height_m`` high and ``inward_m``
    from the stance sole, the ankle ``dx_m`` ahead of the hip (planning/reach.py's LegGeometry ``legs``)."""
    dz = com_height_m - legs.com_above_hip_m - legs.ankle_height_m
    room = legs.reach_m(math.radians(knee_min_deg)) ** 2 - dz * dz - dx_m * dx_m
    return (math.sqrt(room) if room > 0.0 else 0.0) + inward_m + legs.hip_half_width_m


def narrowest_stance_m(gait: GaitParams) -> float:
    """The narrowest stance [m] of a sideways walk: the narrowest step width the gait walks
    (params/gait_region.py), at most its own."""
    return min(gait.step_width_m, region_of(gait).ranges(gait.mode)["step_width"][0])


def command_limits(gait: GaitParams, widest_m: float, reach: Reach | None = None) -> CommandLimits:
    """The limits of a command to ``gait`` (its mode's longest forward and backward steps, its
    step width and timing; ``widest_m`` the widest stance, :func:`widest_stance_m`; ``reach``
    what the swing leg reaches, for a forward and a sideways speed together)."""
    step_s = gait.cycle_s
    ranges = region_of(gait).ranges(gait.mode)
    forward = ranges["step_length"][1]
    backward = BACKWARD_STEP_M.get(gait.mode, abs(ranges["step_length"][0]))
    sideways = max(0.0, widest_m - narrowest_stance_m(gait)) / (2.0 * step_s)
    sideways = min(sideways, SIDEWAYS_WALKED_M_S.get(gait.mode, math.inf))
    return CommandLimits(forward / step_s, backward / step_s, sideways, TURN_STEP_MAX_DEG / step_s, reach)


def plan_swings(stance_xy, stance_yaw_rad: float, stance: Foot, command: VelocityCommand, gait: GaitParams,
                swings: int = HORIZON_SWINGS) -> tuple[np.ndarray, np.ndarray, list[Foot]]:
    """The next ``swings`` footholds (K, 3) [m] in the plan frame, their yaws (K,) [rad] and the
    swinging foot of each, the first swung by the foot other than ``stance`` (on its
    foothold ``stance_xy`` with yaw ``stance_yaw_rad``), at ``command`` throughout; a zero
    command gives one closing swing beside the stance foot."""
    step_s, half = gait.cycle_s, 0.5 * gait.step_width_m
    if command.is_zero:
        swings = 1
    x, y, yaw, foot = float(stance_xy[0]), float(stance_xy[1]), float(stance_yaw_rad), stance
    positions, yaws, sides = [], [], []
    narrow = narrowest_stance_m(gait)
    turn = math.radians(command.yaw_rate_deg_s * step_s)
    for _ in range(swings):
        swing = foot.other
        if command.vy_m_s != 0.0:  # sideways: from the stance foot, the stance narrow or stepped out
            leads = (command.vy_m_s > 0.0) == (swing == LEFT)
            width = narrow + (2.0 * abs(command.vy_m_s) * step_s if leads else 0.0)
            dx, dy = rotate_xy(command.vx_m_s * step_s, width if swing == LEFT else -width, yaw + 0.5 * turn)
            x, y, yaw = x + dx, y + dy, yaw + turn
        else:  # about the midpoint the stance foot stands beside, the feet step_width apart
            ox, oy = rotate_xy(0.0, half if foot == LEFT else -half, yaw)
            dx, dy = rotate_xy(command.vx_m_s * step_s, 0.0, yaw)
            mx, my, yaw = x - ox + dx, y - oy + dy, yaw + turn
            ox, oy = rotate_xy(0.0, half if swing == LEFT else -half, yaw)
            x, y = mx + ox, my + oy
        foot = swing
        positions.append((x, y, 0.0))
        yaws.append(yaw)
        sides.append(swing)
    return np.array(positions).reshape(-1, 3), np.array(yaws), sides
