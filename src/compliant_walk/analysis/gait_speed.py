"""Measures of the dynamic gait: walking speed over the middle steps, and where the
commanded CoP lies in the support polygon.

* ``mean_speed_m_s``: forward (world x) travel of the true CoM over the middle steps divided
  by their time: from the cycle the step counter reaches ``first`` to the one it reaches
  ``first + MIDDLE_STEPS`` (for a walk of N >= MIDDLE_STEPS + 2 steps, ``first`` =
  (N - MIDDLE_STEPS) // 2: the middle 10 of 20 are steps 5 to 15); a shorter walk drops its
  first and last step. Starting from rest and stopping are left out.
* ``cop_desired_margin_min``: the smallest signed distance [m] of the commanded CoP inside
  the hull of the corners the controller treats as supporting (their true positions);
  ``cop_desired_inside_fraction`` the share of cycles with it inside (margin >= 0).
"""

from __future__ import annotations

import numpy as np

from compliant_walk.analysis.cop_margin import MIN_POLYGON_CORNERS
from compliant_walk.analysis.geometry import signed_distances_to_hulls
from compliant_walk.analysis.log_format import Log, n_rows
from compliant_walk.analysis.series import finite_float, finite_min, to_world

MIDDLE_STEPS = 10


def middle_steps(steps: int) -> tuple[int, int] | None:
    """(first, last) step counts between which the speed is measured, or None (too few steps)."""
    if steps >= MIDDLE_STEPS + 2:
        first = (steps - MIDDLE_STEPS) // 2
        return first, first + MIDDLE_STEPS
    return (1, steps - 1) if steps >= 3 else None


def mean_speed_m_s(log: Log) -> float | None:
    """m/s: the true CoM's forward speed over the middle steps (module docstring)."""
    if n_rows(log) < 2 or any(k not in log for k in ("step_index", "com_true_world", "footstep_plan")):
        return None
    window = middle_steps(len(log["footstep_plan"]) - 2)  # the plan holds the two starting feet
    if window is None:
        return None
    step = np.asarray(log["step_index"])
    reached = [np.flatnonzero(step >= k) for k in window]
    if not all(r.size for r in reached):
        return None
    i, j = reached[0][0], reached[1][0]
    t = np.asarray(log["time"], dtype=float)
    com = np.asarray(log["com_true_world"], dtype=float)
    return finite_float((com[j, 0] - com[i, 0]) / (t[j] - t[i])) if t[j] > t[i] else None


def cop_desired_margins(log: Log) -> np.ndarray | None:
    """(N,) signed distance [m] of the commanded CoP inside the controller's support polygon."""
    keys = ("cop_desired", "support_origin_world", "corner_pos_world", "supporting_corners")
    if n_rows(log) < 2 or any(k not in log for k in keys):
        return None
    cop = to_world(log, "cop_desired")[:, :2]
    corners = np.asarray(log["corner_pos_world"], dtype=float)[:, :, :2]
    mask = np.asarray(log["supporting_corners"], dtype=bool)
    out = np.full(len(cop), np.nan)
    usable = np.all(np.isfinite(cop), axis=1) & (mask.sum(axis=1) >= MIN_POLYGON_CORNERS)
    for pattern in (np.unique(mask[usable], axis=0) if usable.any() else []):
        rows = np.flatnonzero(usable & np.all(mask == pattern, axis=1))
        out[rows] = signed_distances_to_hulls(cop[rows], corners[rows][:, pattern])
    return out


def cop_desired_margin_min(log: Log) -> float | None:
    """m: smallest margin of the commanded CoP inside the controller's support polygon."""
    margins = cop_desired_margins(log)
    return None if margins is None else finite_min(margins)


def cop_desired_inside_fraction(log: Log) -> float | None:
    """Share of cycles whose commanded CoP lies inside the controller's support polygon."""
    margins = cop_desired_margins(log)
    if margins is None:
        return None
    ok = np.isfinite(margins)
    return finite_float(np.mean(margins[ok] >= 0.0)) if ok.any() else None
