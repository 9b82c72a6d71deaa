"""Scalar measures of a run, computed from its log, and the run's summary.

Each metric is a small function of the log (see :mod:`compliant_walk.analysis.log_format`)
returning a JSON-able value, or None when it is undefined: fewer than 2 cycles, a missing
key, or no sample that qualifies. :data:`METRICS` gathers them by their summary.json name
and :func:`summarize` builds summary.json's dict from a simulation result.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from compliant_walk.analysis import series
from compliant_walk.analysis.commands import command_windows
from compliant_walk.analysis.cop_margin import cop_margin_min, cop_margin_planned_min
from compliant_walk.analysis.gait_speed import cop_desired_inside_fraction, cop_desired_margin_min, mean_speed_m_s
from compliant_walk.analysis.log_format import Log, n_rows
from compliant_walk.analysis.odometry import goal_error, odometry_error_final, odometry_error_max
from compliant_walk.analysis.series import finite_float, finite_max, finite_min, finite_rms
from compliant_walk.analysis.turning import feet_yaw_deg, feet_yaw_error_deg, wrap_deg, yaw_error_deg

MetricValue = float | int | dict[str, float | None] | None

MIN_ROWS = 2
"""Cycles a log needs for any metric to be defined."""

SLIP_SETTLE_S = 0.3
"""s: touchdown settling skipped at the start of each stance before measuring slip."""

CONTACT_FORCE_MIN_N = 1.0
"""N: a supporting corner counts as in contact above this simulated force."""

def _get(log: Log | None, *keys: str) -> list[np.ndarray] | None:
    """The arrays under ``keys`` as floats, or None if the log is too short or lacks one."""
    if n_rows(log) < MIN_ROWS or any(k not in log for k in keys):
        return None
    return [np.asarray(log[k], dtype=float) for k in keys]


def _true_com_ends(log: Log) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(all rows, first finite row, last finite row) of ``com_true_world`` [m], or None."""
    got = _get(log, "com_true_world")
    if got is None:
        return None
    com = got[0]
    ok = np.flatnonzero(np.all(np.isfinite(com), axis=1))
    return (com, com[ok[0]], com[ok[-1]]) if ok.size else None


def distance_forward(log: Log) -> float | None:
    """m: true world x travelled by the CoM, last sample minus first."""
    ends = _true_com_ends(log)
    return None if ends is None else finite_float(ends[2][0] - ends[1][0])


def lateral_drift(log: Log) -> float | None:
    """m: true world y of the CoM at the end minus at the start."""
    ends = _true_com_ends(log)
    return None if ends is None else finite_float(ends[2][1] - ends[1][1])


def _com_error(log: Log) -> np.ndarray | None:
    got = _get(log, "com_desired", "com_estimated")
    return None if got is None else np.linalg.norm((got[0] - got[1])[:, :2], axis=1)


def com_error_rms(log: Log) -> float | None:
    """m: RMS of the horizontal distance between desired and estimated CoM."""
    err = _com_error(log)
    return None if err is None else finite_rms(err)


def com_error_max(log: Log) -> float | None:
    """m: largest horizontal distance between desired and estimated CoM."""
    err = _com_error(log)
    return None if err is None else finite_max(err)


def com_estimate_error_rms(log: Log) -> float | None:
    """m: RMS 3-D distance of the estimated CoM from the true one, both in S."""
    got = _get(log, "com_estimated", "com_true_world", "support_origin_world")
    if got is None:
        return None
    est, true_w, origin = got
    return finite_rms(np.linalg.norm(est - (true_w - origin), axis=1))


def corner_force_error_rms(log: Log) -> float | None:
    """N: RMS of desired minus simulated corner force over supporting corners in contact."""
    got = _get(log, "corner_force_desired", "corner_force_true", "supporting_corners")
    if got is None:
        return None
    desired, true = got[0], got[1]
    with np.errstate(invalid="ignore"):
        use = np.asarray(log["supporting_corners"], dtype=bool) & (true > CONTACT_FORCE_MIN_N)
    return finite_rms((desired - true)[use])


def _largest_within_stances(log: Log, change: Callable[[int, np.ndarray], np.ndarray]) -> float | None:
    """The largest of ``change(foot, rows)`` over every contiguous interval in which a foot
    supports (by ``support``), ``rows`` its cycles from ``SLIP_SETTLE_S`` after the interval
    starts (touchdown settling skipped); None without the log's poses."""
    got = _get(log, "corner_pos_world", "time", "support")
    if got is None:
        return None
    t = got[1]
    worst: float | None = None
    for foot in (0, 1):
        for start, stop in series.intervals(series.foot_supporting(log, foot)):
            idx = start + np.flatnonzero(t[start:stop] >= t[start] + SLIP_SETTLE_S - 1e-9)
            if idx.size == 0:
                continue
            value = finite_max(change(foot, idx))
            if value is not None and (worst is None or value > worst):
                worst = value
    return worst


def foot_slip_max(log: Log) -> float | None:
    """m: largest horizontal slide of a supporting foot's sole centre within one stance (from
    ``SLIP_SETTLE_S`` after the stance began)."""
    if _get(log, "corner_pos_world", "time", "support") is None:
        return None
    centres = series.sole_centres(log)[:, :, :2]
    return _largest_within_stances(log, lambda foot, idx: np.linalg.norm(centres[idx, foot] - centres[idx[0], foot],
                                                                         axis=1))


def foot_turn_max_deg(log: Log) -> float | None:
    """deg: largest turn of a supporting foot about the vertical within one stance (its true sole
    yaw against the yaw it had ``SLIP_SETTLE_S`` after the stance began), over the walk: a foot
    that pivots on a corner or an edge turns without its sole centre sliding much."""
    yaw = feet_yaw_deg(log)
    if yaw is None:
        return None
    return _largest_within_stances(log, lambda foot, idx: np.abs(wrap_deg(yaw[idx, foot] - yaw[idx[0], foot])))


def torque_jump_max(log: Log) -> float | None:
    """N m: largest change of a desired joint torque between two consecutive cycles."""
    got = _get(log, "tau_desired")
    return None if got is None else finite_max(np.abs(np.diff(got[0], axis=0)))


def torque_max(log: Log) -> float | None:
    """N m: largest magnitude of a desired joint torque."""
    got = _get(log, "tau_desired")
    return None if got is None else finite_max(np.abs(got[0]))


def controller_time_us(log: Log) -> dict[str, float | None]:
    """us: median, 99th percentile and maximum wall time of a controller call."""
    got = _get(log, "controller_time_us")
    x = np.asarray([]) if got is None else got[0][np.isfinite(got[0])]
    if x.size == 0:
        return {"median": None, "p99": None, "max": None}
    return {"median": finite_float(np.median(x)), "p99": finite_float(np.percentile(x, 99)), "max": finite_max(x)}


def com_drift_max(log: Log) -> float | None:
    """m: largest horizontal distance of the true CoM from its first value (standing)."""
    ends = _true_com_ends(log)
    return None if ends is None else finite_max(np.linalg.norm(ends[0][:, :2] - ends[1][:2], axis=1))


def trunk_tilt_max_deg(log: Log) -> float | None:
    """deg: largest tilt of the trunk's z axis from the vertical."""
    got = _get(log, "base_quat")
    return None if got is None else finite_max(series.trunk_tilt_deg(got[0]))


def max_terrain_height_reached(log: Log) -> float | None:
    """m: highest mean height of the supporting corners in contact, over all cycles (~0 on flat ground).

    Corners count when the controller treats them as supporting and their simulated force
    exceeds ``CONTACT_FORCE_MIN_N``, so a foot still in the air at a scheduled touchdown
    does not count as ground stood on.
    """
    got = _get(log, "corner_pos_world", "supporting_corners", "corner_force_true")
    if got is None:
        return None
    with np.errstate(invalid="ignore"):
        mask = np.asarray(log["supporting_corners"], dtype=bool) & (got[2] > CONTACT_FORCE_MIN_N)
    z = np.where(mask, got[0][:, :, 2], 0.0).sum(axis=1)
    count = mask.sum(axis=1)
    return finite_max(z[count > 0] / count[count > 0])


def board_angle_min_deg(log: Log) -> float | None:
    """deg: smallest board tilt."""
    got = _get(log, "board_angle_deg")
    return None if got is None else finite_min(got[0])


def board_angle_max_deg(log: Log) -> float | None:
    """deg: largest board tilt."""
    got = _get(log, "board_angle_deg")
    return None if got is None else finite_max(got[0])


def board_tip_count(log: Log) -> int | None:
    """Limit-to-limit swings of the board (0 when its angle spans under 1 deg)."""
    got = _get(log, "board_angle_deg")
    return None if got is None else len(series.board_tips(got[0]))


METRICS: dict[str, Callable[[Log], MetricValue]] = {
    "distance_forward": distance_forward,
    "com_error_rms": com_error_rms,
    "com_error_max": com_error_max,
    "com_estimate_error_rms": com_estimate_error_rms,
    "cop_margin_min": cop_margin_min,
    "cop_margin_planned_min": cop_margin_planned_min,
    "corner_force_error_rms": corner_force_error_rms,
    "foot_slip_max": foot_slip_max,
    "foot_turn_max_deg": foot_turn_max_deg,
    "torque_jump_max": torque_jump_max,
    "torque_max": torque_max,
    "controller_time_us": controller_time_us,
    "com_drift_max": com_drift_max,
    "trunk_tilt_max_deg": trunk_tilt_max_deg,
    "lateral_drift": lateral_drift,
    "max_terrain_height_reached": max_terrain_height_reached,
    "odometry_error_final": odometry_error_final,
    "odometry_error_max": odometry_error_max,
    "mean_speed_m_s": mean_speed_m_s,
    "cop_desired_margin_min": cop_desired_margin_min,
    "cop_desired_inside_fraction": cop_desired_inside_fraction,
    "goal_error": goal_error,
    "yaw_error_deg": yaw_error_deg,
    "feet_yaw_error_deg": feet_yaw_error_deg,
    "command_windows": command_windows,
}
"""Metrics of every run, by summary.json name."""

BOARD_METRICS: dict[str, Callable[[Log], MetricValue]] = {
    "board_angle_min_deg": board_angle_min_deg,
    "board_angle_max_deg": board_angle_max_deg,
    "board_tip_count": board_tip_count,
}
"""Metrics added when the log has ``board_angle_deg``."""


def summarize(result: Any) -> dict[str, Any]:
    """summary.json of a run.

    Args:
        result: a simulation result with attributes ``scenario`` (``.name``,
            ``.gait.steps``, ``.gait.step_length_m``), ``log``, ``fell``, ``fall_time`` [s or
            None], ``steps_completed``, ``sim_time`` [s], ``wall_time_s`` [s],
            ``interrupted`` and ``error`` (None, or an exception or message); optionally
            ``sensor_faults``, ``safe_mode_time`` [s or None] and ``safe_mode_reason``.

    Returns:
        A JSON-able dict: the run's facts, every entry of :data:`METRICS`, the board
        metrics when the log has a board, ``real_time_factor`` (simulated over wall time),
        ``sensor_faults`` (bad readings), ``safe_mode_time`` [s or None], ``safe_mode_reason``,
        ``interrupted`` and ``error`` (str or None). Undefined values are None.
    """
    log = result.log if result.log is not None else {}
    scenario = result.scenario
    gait = getattr(scenario, "gait", None)
    steps_planned = getattr(gait, "steps", None)
    sim_time = finite_float(result.sim_time)
    wall = finite_float(getattr(result, "wall_time_s", None))
    out: dict[str, Any] = {
        "scenario": str(getattr(scenario, "name", scenario)),
        "fell": bool(result.fell),
        "fall_time": finite_float(result.fall_time),
        "steps_completed": int(result.steps_completed),
        "steps_planned": None if steps_planned is None else int(steps_planned),
        "sim_time": sim_time,
    }
    for name, metric in METRICS.items():
        out[name] = metric(log)
    if "board_angle_deg" in log:
        for name, metric in BOARD_METRICS.items():
            out[name] = metric(log)
    out["real_time_factor"] = finite_float(sim_time / wall) if sim_time is not None and wall else None
    out["sensor_faults"] = int(getattr(result, "sensor_faults", 0))
    out["safe_mode_time"] = finite_float(getattr(result, "safe_mode_time", None))
    out["safe_mode_reason"] = getattr(result, "safe_mode_reason", None)
    out["interrupted"] = bool(result.interrupted)
    out["error"] = None if result.error is None else str(result.error)
    return out
