"""(2a) Swing-foot trajectory: cubic in time from the lift-off pose to the planned foothold.

Horizontal motion is a rest-to-rest cubic finished by ``horizontal_fraction`` of the swing,
so the last part of the descent is vertical (docs/design.md, "Why the final descent is vertical"). Height rises by a
cubic to ``lift_height_m`` above the higher of start and goal at mid-swing and falls by a
cubic to the goal. The sole's roll and pitch are blended from their lift-off values to
level over the first third of the swing. Positions are the sole centre relative to the
stance sole centre, in G axes [m].

A climb (``climb_clearance_m`` > 0, the dynamic gait): when the goal is more than
``CLIMB_MIN_RISE_M`` above the start (the stance foot stands higher than the swing foot: a
step up the controller's kinematics see), the horizontal motion waits until the height
reference has risen to the goal's height plus the clearance, then takes
``CLIMB_HORIZONTAL_FRACTION`` of the rest of the swing; so a toe that lifts off just before an unseen edge rises above it
before it moves toward it (docs/design.md, "Dynamic gait on terrain").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from compliant_walk.controller.kernels.cubic import cubic_blend
from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.records import new_record, record_dtype

# the sole reference that swing_reference fills (kernels/records.py)
SOLE_REFERENCE = record_dtype(
    ("pos", "f8", 3),  # the sole's position [m]
    ("vel", "f8", 3),  # its velocity [m/s]
    ("rpy", "f8", 3),  # its roll, pitch and yaw [rad] (swing_reference: yaw 0)
)
CLIMB_MIN_RISE_M = 0.01  # a goal this much above the start [m] makes a swing a climb (when climbs are on)
CLIMB_HORIZONTAL_FRACTION = 0.85  # a climb's horizontal motion takes this share of the swing left after its wait


@dataclass(frozen=True)
class SwingTrajectory:
    """One swing, from ``start`` at ``t0_s`` to ``goal`` after ``duration_s``."""

    t0_s: float
    duration_s: float
    start: np.ndarray
    goal: np.ndarray
    lift_height_m: float
    horizontal_fraction: float
    start_roll_pitch: np.ndarray
    climb_clearance_m: float = 0.0

    def __post_init__(self) -> None:
        for name, size in (("start", 3), ("goal", 3), ("start_roll_pitch", 2)):  # what the kernel reads by index
            value = getattr(self, name)
            if np.shape(value) != (size,) or np.asarray(value).dtype != np.float64:
                raise ValueError(f"SwingTrajectory.{name} must be a float64 array of shape ({size},), got {value!r}")

    def phase(self, t_s: float) -> float:
        """Fraction of the swing elapsed, clamped to [0, 1]."""
        return min(1.0, max(0.0, (t_s - self.t0_s) / self.duration_s))

    def at(self, t_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Desired sole position [m], velocity [m/s] and (roll, pitch) [rad] at ``t_s``."""
        out = new_sole_reference()
        self.at_into(t_s, out)
        r = out[0]
        return r.pos, r.vel, r.rpy[:2]

    def at_into(self, t_s: float, out: np.ndarray) -> None:
        """:meth:`at` into ``out`` (a :data:`SOLE_REFERENCE` record): position, velocity, (roll, pitch, 0)."""
        if out.dtype != SOLE_REFERENCE or out.shape != (1,):  # the unchecked kernel writes it
            raise ValueError(f"at_into: out must be a one-element SOLE_REFERENCE record, got {out.dtype} {out.shape}")
        swing_reference.unchecked(t_s - self.t0_s, self.duration_s, self.start, self.goal, self.lift_height_m,
                        self.horizontal_fraction, self.start_roll_pitch, self.climb_clearance_m, out)


def new_sole_reference() -> np.recarray:
    """A zero :data:`SOLE_REFERENCE`."""
    return new_record(SOLE_REFERENCE)


@kernel("void(f8, f8, f8[:], f8[:], f8, f8, f8[:], f8, sole)", writes=("out",), records={"sole": SOLE_REFERENCE})
def swing_reference(elapsed_s, duration, start, goal, lift_height, horizontal_fraction, start_roll_pitch,
                    climb_clearance, out):
    """The swing reference ``elapsed_s`` [s] after lift-off (a kernel filling ``out``, see
    :meth:`SwingTrajectory.at`); positions [m], durations [s], angles [rad]."""
    top = max(start[2], goal[2]) + lift_height
    half = 0.5 * duration
    delay = 0.0  # a climb: the horizontal motion waits for the height (module docstring)
    rise = goal[2] - start[2]
    if climb_clearance > 0.0 and rise > CLIMB_MIN_RISE_M:
        y = min((rise + climb_clearance) / (top - start[2]), 1.0)
        delay = half * (0.5 - math.sin(math.asin(1.0 - 2.0 * y) / 3.0))  # the rising cubic's inverse at y
    fraction = CLIMB_HORIZONTAL_FRACTION if delay > 0.0 else horizontal_fraction
    h, dh, _ = cubic_blend(elapsed_s - delay, fraction * (duration - delay))
    o = out[0]
    pos, vel, rpy = o.pos, o.vel, o.rpy
    for i in range(2):
        pos[i] = start[i] + h * (goal[i] - start[i])
        vel[i] = dh * (goal[i] - start[i])
    if elapsed_s < half:
        h, dh, _ = cubic_blend(elapsed_s, half)
        pos[2] = start[2] + h * (top - start[2])
        vel[2] = dh * (top - start[2])
    else:
        h, dh, _ = cubic_blend(elapsed_s - half, half)
        pos[2] = top + h * (goal[2] - top)
        vel[2] = dh * (goal[2] - top)
    w, _, _ = cubic_blend(elapsed_s, duration / 3.0)
    rpy[0] = (1.0 - w) * start_roll_pitch[0]
    rpy[1] = (1.0 - w) * start_roll_pitch[1]
    rpy[2] = 0.0
