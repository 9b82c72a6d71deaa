"""The trunk's yaw reference while turning (docs/design.md, "Turning"), and small helpers.

Over each swing the reference turns, by a cubic, from where it is to midway between the
stance foot's planned yaw and the swing's foothold yaw; in double support it holds. The
swing foot's yaw relative to the trunk then goes from -turn_step/2 to +turn_step/2.
"""

from __future__ import annotations

import math

import numpy as np

from compliant_walk.controller.params.footsteps import rotate_xy
from compliant_walk.controller.torques.joint_torques import Y_DURATION, Y_END, Y_START, Y_T0, Y_TIME, yaw_reference


def wrap_rad(angle_rad: float) -> float:
    """The angle in [-pi, pi] [rad]."""
    return math.atan2(math.sin(angle_rad), math.cos(angle_rad))


def turned_xy(vector: np.ndarray, yaw_rad: float) -> np.ndarray:
    """``vector`` (3,) with its x, y turned by ``yaw_rad`` about z (in place; returned)."""
    vector[0], vector[1] = rotate_xy(vector[0], vector[1], yaw_rad)
    return vector


class TrunkYawReference:
    """The trunk's yaw reference [rad] in G, kept in the yaw vector of joint_torques.py (whose
    kernel evaluates it each cycle): :meth:`swing` at each lift-off."""

    def __init__(self, yaw: np.ndarray) -> None:
        self.yaw = yaw  # the (8,) yaw vector of joint_torques.assemble_torques

    def swing(self, t_s: float, duration_s: float, stance_yaw_rad: float, foothold_yaw_rad: float) -> None:
        """A swing of ``duration_s`` [s] begins at ``t_s`` [s]: turn to between the two yaws [rad]."""
        start = self.at(t_s)
        yaw = self.yaw
        yaw[Y_T0], yaw[Y_DURATION], yaw[Y_START] = t_s, duration_s, start
        yaw[Y_END] = start + wrap_rad(0.5 * (stance_yaw_rad + foothold_yaw_rad) - start)

    def at(self, t_s: float) -> float:
        """The reference at ``t_s`` [s] [rad]."""
        self.yaw[Y_TIME] = t_s
        return yaw_reference(self.yaw)
