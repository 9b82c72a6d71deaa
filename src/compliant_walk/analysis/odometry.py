"""How well the controller's leg odometry knew where the robot was: its CoM in the start
frame O (``com_odometry``) against the true CoM expressed in O.

O, as the controller defines it (controller/estimation/odometry.py): the midpoint of the two sole
centres at the first cycle, with the axes of W (the IMU's reference frame). Its true origin
is the centroid of the eight true sole corners at the first row.
"""

from __future__ import annotations

import numpy as np

from compliant_walk.analysis.log_format import Log, n_rows
from compliant_walk.analysis.series import finite_float

MIN_ROWS = 2


def _paths(log: Log) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(time [s], estimated CoM in O, true CoM in O) [m], or None without odometry."""
    if n_rows(log) < MIN_ROWS or any(k not in log for k in ("com_odometry", "com_true_world", "corner_pos_world")):
        return None
    origin = np.asarray(log["corner_pos_world"][0], dtype=float).mean(axis=0)
    return (np.asarray(log["time"], dtype=float), np.asarray(log["com_odometry"], dtype=float),
            np.asarray(log["com_true_world"], dtype=float) - origin)


def has_odometry(log: Log) -> bool:
    """Whether the log holds an odometry path to draw (its keys, and at least MIN_ROWS rows)."""
    return _paths(log) is not None


def odometry_error(log: Log) -> np.ndarray | None:
    """(N,) horizontal distance between the odometry's CoM and the true one, in O [m]."""
    paths = _paths(log)
    if paths is None:
        return None
    _, est, true = paths
    return np.hypot(est[:, 0] - true[:, 0], est[:, 1] - true[:, 1])


def odometry_error_final(log: Log) -> float | None:
    """m: the odometry's horizontal CoM error at the last row."""
    err = odometry_error(log)
    return None if err is None else finite_float(err[-1])


def odometry_error_max(log: Log) -> float | None:
    """m: the odometry's largest horizontal CoM error."""
    err = odometry_error(log)
    return None if err is None or not np.isfinite(err).any() else finite_float(np.nanmax(err))


def goal_error(log: Log) -> float | None:
    """m: horizontal distance from the true CoM at the end to ``[gait] goal``, in O (None
    without a goal)."""
    paths = _paths(log)
    if paths is None or "gait_goal" not in log:
        return None
    goal = np.asarray(log["gait_goal"], dtype=float)
    end = paths[2][-1]
    return finite_float(np.hypot(end[0] - goal[0], end[1] - goal[1]))


def draw_odometry(axes, log: Log) -> None:
    """``odometry.png``'s two panels on ``axes`` (matplotlib Axes): the top view of the
    estimated and true CoM paths in O, and the horizontal error against time."""
    paths = _paths(log)
    if paths is None:
        raise ValueError("the log has no odometry (com_odometry, com_true_world, corner_pos_world)")
    t, est, true = paths
    top, err_ax = axes
    top.plot(true[:, 0], true[:, 1], color="k", lw=1.4, label="true CoM")
    top.plot(est[:, 0], est[:, 1], color="tab:orange", lw=1.2, ls="--", label="odometry (controller)")
    top.plot(true[-1, 0], true[-1, 1], "o", color="k", ms=4)
    top.plot(est[-1, 0], est[-1, 1], "o", color="tab:orange", ms=4)
    if "gait_goal" in log:
        goal = np.asarray(log["gait_goal"], dtype=float)
        top.plot(goal[0], goal[1], "x", color="tab:green", ms=9, mew=2, label="goal")
    top.set_xlabel("x in O [m]")
    top.set_ylabel("y in O [m]")
    top.set_aspect("equal", adjustable="datalim")
    top.legend(loc="best", fontsize=8)  # after every labelled line
    err_ax.plot(t, 1e3 * np.hypot(est[:, 0] - true[:, 0], est[:, 1] - true[:, 1]), color="tab:red", lw=1.0)
    err_ax.set_xlabel("time [s]")
    err_ax.set_ylabel("horizontal CoM error [mm]")
