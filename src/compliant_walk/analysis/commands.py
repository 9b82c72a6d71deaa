"""How well a walk followed its velocity commands (``[[command]]``): summary.json's
``command_windows``, from the TRUE CoM and trunk yaw, never the controller's estimate.

Each command's window runs from its ``time`` to the next command's (or the end of the run).
Its first step is skipped: the step under way when the command comes was planned at the
previous one, and the first step planned at the new one (from the touchdown that ends it)
carries the change of speed, so the average starts at the second touchdown after the
command. While the robot walks it ends at a later touchdown an even number of steps on, the
last in the window, so that it spans whole pairs of steps and the CoM's sway from foot to
foot averages out. A window with fewer than two steps after that (a stop: after its closing
step the robot stands) is averaged from there, or from the command when there is no such
touchdown, to its end. The CoM's velocity is turned into the trunk's heading sample by
sample (the robot's heading frame), so ``vx`` and ``vy`` are forward and left whatever the
heading; the yaw rate is the trunk yaw's change over the span.
"""

from __future__ import annotations

import numpy as np

from compliant_walk.analysis.log_format import Log, n_rows
from compliant_walk.analysis.series import finite_float
from compliant_walk.analysis.turning import trunk_yaw_deg

SPEED_TOL_M_S = 0.05  # |measured - commanded| forward (the requirement) [m/s]
SIDEWAYS_TOL_M_S = 0.1  # ... sideways [m/s]
YAW_RATE_TOL_DEG_S = 3.0  # ... of the yaw rate [deg/s]


def window_span(time_s: np.ndarray, step_index: np.ndarray, start_s: float, end_s: float) -> tuple[int, int]:
    """The rows [i0, i1) averaged over the window [``start_s``, ``end_s``) (module docstring)."""
    inside = np.flatnonzero((time_s >= start_s) & (time_s < end_s))
    if len(inside) < 2:
        return int(inside[0]) if len(inside) else 0, int(inside[0]) if len(inside) else 0
    touchdowns = inside[1:][np.diff(step_index[inside]) != 0]
    if len(touchdowns) >= 4:  # the second touchdown, and the last one an even number of steps on
        pairs = (len(touchdowns) - 2) // 2
        return int(touchdowns[1]), int(touchdowns[1 + 2 * pairs])
    first = int(touchdowns[1]) if len(touchdowns) >= 2 else int(inside[0])
    return first, int(inside[-1]) + 1


def command_windows(log: Log) -> list[dict] | None:
    """Per command of the log's ``command_schedule`` ((K, 4): time [s], vx, vy [m/s], yaw rate
    [deg/s]): the window's span (``from_s``, ``to_s``), the ``command`` and the ``measured``
    [vx, vy, yaw rate], their ``error`` and whether it is ``within`` the tolerances
    (forward 0.05 m/s, sideways 0.1 m/s, 3 deg/s). None without a schedule."""
    if "command_schedule" not in log or n_rows(log) < 2:
        return None
    schedule = np.asarray(log["command_schedule"], dtype=float).reshape(-1, 4)
    time_s = np.asarray(log["time"], dtype=float)
    com = np.asarray(log["com_true_world"], dtype=float)[:, :2]
    steps = np.asarray(log["step_index"])
    yaw = np.unwrap(np.radians(trunk_yaw_deg(log)))
    vel = np.gradient(com, time_s, axis=0)
    c, s = np.cos(yaw), np.sin(yaw)
    heading = np.stack([c * vel[:, 0] + s * vel[:, 1], -s * vel[:, 0] + c * vel[:, 1]], axis=1)
    out = []
    for k, (t0, vx, vy, rate) in enumerate(schedule):
        t1 = schedule[k + 1, 0] if k + 1 < len(schedule) else time_s[-1] + 1e-9
        i0, i1 = window_span(time_s, steps, t0, t1)
        if i1 - i0 < 2:
            measured = [None, None, None]
            error = [None, None, None]
            within = False
        else:
            span = time_s[i1 - 1] - time_s[i0]
            mean = heading[i0:i1].mean(axis=0)
            measured = [float(mean[0]), float(mean[1]), float(np.degrees(yaw[i1 - 1] - yaw[i0]) / span)]
            error = [float(abs(m - c)) for m, c in zip(measured, (vx, vy, rate), strict=True)]
            within = error[0] <= SPEED_TOL_M_S and error[1] <= SIDEWAYS_TOL_M_S and error[2] <= YAW_RATE_TOL_DEG_S
        out.append({"time": float(t0), "command": [float(vx), float(vy), float(rate)],
                    "from_s": finite_float(time_s[i0]) if len(time_s) else None,
                    "to_s": finite_float(time_s[max(i1 - 1, i0)]) if len(time_s) else None,
                    "measured": measured, "error": error, "within": bool(within)})
    return out
