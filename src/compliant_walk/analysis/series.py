"""Derived time series shared by the metrics and the figures.

All functions take a run log (see :mod:`compliant_walk.analysis.log_format`) and return
numpy arrays with one row per control cycle unless stated otherwise. Feet are indexed
0 = left, 1 = right, as in ``names.SIDES``.
"""

from __future__ import annotations

import math

import numpy as np

from compliant_walk.analysis.log_format import Log
from compliant_walk.controller.interface.enums import Foot, Support

MAX_PLOT_POINTS = 5000
"""At most this many points per plotted line."""

BOARD_LIMIT_BAND_DEG = 0.5
"""deg: the board is "at a limit" within this of its extreme angle."""

BOARD_MIN_RANGE_DEG = 1.0
"""deg: a board whose angle spans less than this never tipped."""


def intervals(mask: np.ndarray) -> list[tuple[int, int]]:
    """Contiguous runs of True in a boolean series.

    Args:
        mask: (N,) booleans.

    Returns:
        (start, stop) index pairs, start inclusive, stop exclusive, in time order.
    """
    m = np.asarray(mask, dtype=bool).ravel()
    if m.size == 0:
        return []
    edges = np.diff(np.concatenate(([0], m.astype(np.int8), [0])))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return [(int(a), int(b)) for a, b in zip(starts, stops, strict=True)]


def foot_supporting(log: Log, foot: Foot | int) -> np.ndarray:
    """Whether a foot supports the robot, by the gait phase in ``support``.

    Args:
        log: run log.
        foot: Foot.LEFT (0) or Foot.RIGHT (1).

    Returns:
        (N,) booleans: True in double support and in that foot's single support.
    """
    support = np.asarray(log["support"]).astype(int)
    return (support == Support.DOUBLE) | (support == Support.on(Foot(foot)))


def sole_centres(log: Log) -> np.ndarray:
    """True sole centres, the mean of each foot's four corners.

    Returns:
        (N, 2, 3) world positions [m], feet left then right.
    """
    corners = np.asarray(log["corner_pos_world"], dtype=float)
    return corners.reshape(len(corners), 2, 4, 3).mean(axis=2)


def to_world(log: Log, key: str) -> np.ndarray:
    """A support-frame series (``com_desired``, ``com_estimated``, ``cop_desired``) in W.

    Returns:
        (N, 3) world positions [m]: value in S + ``support_origin_world``.
    """
    return np.asarray(log[key], dtype=float) + np.asarray(log["support_origin_world"], dtype=float)


def stride(n: int, max_points: int = MAX_PLOT_POINTS) -> int:
    """Index step that keeps at most ``max_points`` of ``n`` samples (1 for short series)."""
    return max(1, math.ceil(n / max(1, max_points)))


def board_limit_states(angle_deg: np.ndarray) -> np.ndarray:
    """Which limit the board rests at in each cycle.

    Args:
        angle_deg: (N,) board tilt [deg].

    Returns:
        (N,) int: -1 within ``BOARD_LIMIT_BAND_DEG`` of the minimum angle, +1 within it of
        the maximum, 0 in between (and everywhere when the range is under
        ``BOARD_MIN_RANGE_DEG`` or the angle is not finite).
    """
    a = np.asarray(angle_deg, dtype=float).ravel()
    states = np.zeros(a.size, dtype=int)
    finite = np.isfinite(a)
    if not finite.any():
        return states
    lo, hi = float(a[finite].min()), float(a[finite].max())
    if hi - lo < BOARD_MIN_RANGE_DEG:
        return states
    states[finite & (a <= lo + BOARD_LIMIT_BAND_DEG)] = -1
    states[finite & (a >= hi - BOARD_LIMIT_BAND_DEG)] = 1
    return states


def board_tips(angle_deg: np.ndarray) -> list[tuple[int, int]]:
    """Limit-to-limit swings of the board.

    Returns:
        One (leave, arrive) index pair per swing: the last cycle at the old limit and the
        first cycle at the other one.
    """
    states = board_limit_states(angle_deg)
    at_limit = np.flatnonzero(states != 0)
    if at_limit.size < 2:
        return []
    s = states[at_limit]
    change = np.flatnonzero(s[1:] != s[:-1])
    return [(int(at_limit[i]), int(at_limit[i + 1])) for i in change]


def board_rocking_interval(log: Log) -> tuple[float, float] | None:
    """Time span in which the board rocked: from leaving a limit first to the last arrival.

    Returns:
        (start, end) [s], or None without a board or when it never tipped.
    """
    if "board_angle_deg" not in log:
        return None
    tips = board_tips(log["board_angle_deg"])
    if not tips:
        return None
    t = np.asarray(log["time"], dtype=float)
    return float(t[tips[0][0]]), float(t[tips[-1][1]])


def trunk_tilt_deg(base_quat_wxyz: np.ndarray) -> np.ndarray:
    """Angle between the trunk's z axis and the world's vertical.

    Args:
        base_quat_wxyz: (N, 4) unit quaternions, trunk to world.

    Returns:
        (N,) tilt [deg].
    """
    q = np.asarray(base_quat_wxyz, dtype=float).reshape(-1, 4)
    norm2 = np.sum(q * q, axis=1)
    norm2 = np.where(norm2 > 0, norm2, np.nan)
    r22 = 1.0 - 2.0 * (q[:, 1] ** 2 + q[:, 2] ** 2) / norm2
    return np.degrees(np.arccos(np.clip(r22, -1.0, 1.0)))


def finite_float(x: object) -> float | None:
    """``x`` as a float when it is a finite number, else None (JSON-able)."""
    if x is None:
        return None
    try:
        value = float(x)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def _finite(x: np.ndarray) -> np.ndarray:
    flat = np.asarray(x, dtype=float).ravel()
    return flat[np.isfinite(flat)]


def finite_rms(x: np.ndarray) -> float | None:
    """Root mean square of the finite entries, or None when there are none."""
    f = _finite(x)
    return finite_float(np.sqrt(np.mean(f * f))) if f.size else None


def finite_max(x: np.ndarray) -> float | None:
    """Largest finite entry, or None when there are none."""
    f = _finite(x)
    return finite_float(f.max()) if f.size else None


def finite_min(x: np.ndarray) -> float | None:
    """Smallest finite entry, or None when there are none."""
    f = _finite(x)
    return finite_float(f.min()) if f.size else None
