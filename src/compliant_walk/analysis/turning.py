"""How well a walk to a goal turned: the TRUE trunk and feet yaw at the end against the
goal's yaw (``[gait] goal``'s third number, deg), from the simulator's poses, never the
controller's estimate. O has the axes of W (analysis/odometry.py), so yaws in W are yaws in O.
"""

from __future__ import annotations

import numpy as np

from compliant_walk.analysis.log_format import Log, n_rows
from compliant_walk.analysis.series import finite_float

CORNERS_PER_FOOT = 4  # front left, front right, back right, back left (robot/names.py CORNER_KINDS)


def wrap_deg(angle_deg: np.ndarray | float) -> np.ndarray | float:
    """An angle [deg] wrapped into [-180, 180)."""
    return (np.asarray(angle_deg) + 180.0) % 360.0 - 180.0


def trunk_yaw_deg(log: Log) -> np.ndarray | None:
    """(N,) the true trunk yaw in W [deg], from ``base_quat`` (wxyz)."""
    if n_rows(log) < 1 or "base_quat" not in log:
        return None
    w, x, y, z = np.asarray(log["base_quat"], dtype=float).T
    return np.degrees(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


def feet_yaw_deg(log: Log) -> np.ndarray | None:
    """(N, 2) the true yaw of the left and right sole in W [deg], from the sole corners (the
    direction from the back corners' midpoint to the front corners')."""
    if n_rows(log) < 1 or "corner_pos_world" not in log:
        return None
    corners = np.asarray(log["corner_pos_world"], dtype=float).reshape(-1, 2, CORNERS_PER_FOOT, 3)
    heading = corners[:, :, :2, :2].mean(axis=2) - corners[:, :, 2:, :2].mean(axis=2)
    return np.degrees(np.arctan2(heading[..., 1], heading[..., 0]))


def yaw_error_deg(log: Log) -> float | None:
    """deg: |true trunk yaw at the end - the goal's yaw| (shorter way round; None without a goal)."""
    yaw = trunk_yaw_deg(log)
    if yaw is None or "gait_goal" not in log:
        return None
    return finite_float(abs(wrap_deg(yaw[-1] - float(np.asarray(log["gait_goal"])[2]))))


def feet_yaw_error_deg(log: Log) -> float | None:
    """deg: the larger |true sole yaw at the end - the goal's yaw| of the two feet (None without a goal)."""
    feet = feet_yaw_deg(log)
    if feet is None or "gait_goal" not in log:
        return None
    return finite_float(np.max(np.abs(wrap_deg(feet[-1] - float(np.asarray(log["gait_goal"])[2])))))
