"""The trunk's yaw reference while turning (docs/design.md, "Turning"), and small helpers.

Over each swing the reference turns, by a cubic, from where it is to midway between the
stance foot's planned yaw and the swing's foothold yaw; in double support it holds. The
swing foot's yaw relative to the trunk then goes from -turn_step/2 to +turn_step/2.
"""

from __future__ import annotations

import math

import numpy as np

from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.records import new_record, record_dtype
from compliant_walk.controller.params.footsteps import rotate_xy

# the reference's ramp (kernels/records.py), written only by TrunkYawReference
YAW_RAMP = record_dtype(
    ("t0", "f8"),        # its start [s]
    ("duration", "f8"),  # [s] (0: the end at once)
    ("start", "f8"),     # the reference at t0 [rad]
    ("end", "f8"),       # at t0 + duration and after [rad]
)


def wrap_rad(angle_rad: float) -> float:
    """The angle in [-pi, pi] [rad]."""
    return math.atan2(math.sin(angle_rad), math.cos(angle_rad))


def turned_xy(vector: np.ndarray, yaw_rad: float) -> np.ndarray:
    """``vector`` (3,) with its x, y turned by ``yaw_rad`` about z (in place; returned)."""
    vector[0], vector[1] = rotate_xy(vector[0], vector[1], yaw_rad)
    return vector


@kernel("f8(ramp, f8)", records={"ramp": YAW_RAMP})
def yaw_reference(ramp, t_s):
    """The trunk's yaw reference [rad] at ``t_s`` [s]: a cubic from ``start`` to ``end`` over
    ``duration`` from ``t0`` (the end at once when the duration is 0)."""
    r = ramp[0]
    duration = r.duration
    w = min(1.0, max(0.0, (t_s - r.t0) / duration)) if duration > 0.0 else 1.0
    return r.start + (3.0 - 2.0 * w) * w * w * (r.end - r.start)


class TrunkYawReference:
    """The trunk's yaw reference [rad] in G: :meth:`swing` at each lift-off, :meth:`at` each cycle
    (the torques of joint_torques.cycle_torques take it)."""

    def __init__(self) -> None:
        self.ramp = new_record(YAW_RAMP)  # at 0 until the first swing

    def swing(self, t_s: float, duration_s: float, stance_yaw_rad: float, foothold_yaw_rad: float) -> None:
        """A swing of ``duration_s`` [s] begins at ``t_s`` [s]: turn to between the two yaws [rad]."""
        start = self.at(t_s)
        r = self.ramp[0]
        r.t0, r.duration, r.start = t_s, duration_s, start
        r.end = start + wrap_rad(0.5 * (stance_yaw_rad + foothold_yaw_rad) - start)

    def at(self, t_s: float) -> float:
        """The reference at ``t_s`` [s] [rad]."""
        return yaw_reference.unchecked(self.ramp, t_s)
