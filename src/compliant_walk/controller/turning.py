"""The trunk's yaw reference while turning (docs/design.md, "Turning").

Over each swing the reference turns, by a cubic, from where it is to midway between the
stance foot's planned yaw and the swing's foothold yaw; in double support it holds. The
swing foot's yaw relative to the trunk then goes from -turn_step/2 to +turn_step/2.
"""

from __future__ import annotations

import math

import numpy as np


def wrap_rad(angle_rad: float) -> float:
    """The angle in [-pi, pi] [rad]."""
    return math.atan2(math.sin(angle_rad), math.cos(angle_rad))


def heading_rad(rot: np.ndarray) -> float:
    """The yaw [rad] of a (3, 3) orientation (R = Rz Ry Rx)."""
    return math.atan2(rot[1, 0], rot[0, 0])


def turned_xy(vector: np.ndarray, yaw_rad: float) -> np.ndarray:
    """``vector`` (3,) with its x, y turned by ``yaw_rad`` about z (in place; returned)."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    vector[0], vector[1] = c * vector[0] - s * vector[1], s * vector[0] + c * vector[1]
    return vector


class TrunkYawReference:
    """The trunk's yaw reference [rad] in G: :meth:`swing` at each lift-off, :meth:`at` each cycle."""

    def __init__(self) -> None:
        self._t0_s, self._duration_s, self._start, self._end = 0.0, 0.0, 0.0, 0.0

    def swing(self, t_s: float, duration_s: float, stance_yaw_rad: float, foothold_yaw_rad: float) -> None:
        """A swing of ``duration_s`` [s] begins at ``t_s`` [s]: turn to between the two yaws [rad]."""
        start = self.at(t_s)
        self._t0_s, self._duration_s, self._start = t_s, duration_s, start
        self._end = start + wrap_rad(0.5 * (stance_yaw_rad + foothold_yaw_rad) - start)

    def at(self, t_s: float) -> float:
        """The reference at ``t_s`` [s] [rad] (a few float operations: it runs every cycle)."""
        duration = self._duration_s
        w = min(1.0, max(0.0, (t_s - self._t0_s) / duration)) if duration > 0.0 else 1.0
        return self._start + (3.0 - 2.0 * w) * w * w * (self._end - self._start)
