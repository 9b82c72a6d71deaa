"""How far the actual CoP stays inside the support polygon.

Two polygons are measured, both from the simulator's true corner positions:

* ``cop_margin_min``: the physical support polygon, the convex hull of the corners of every
  foot that bears load in the simulation (more than ``FOOT_LOAD_MIN_N``). A margin near 0
  means a foot is rolling onto an edge or corner; negative only when the CoP leaves the
  loaded soles (it cannot with rigid soles, up to the contact spheres' radius).
* ``cop_margin_planned_min``: the hull of the corners the *controller* treats as supporting.
  It goes negative in the few milliseconds between a swing foot's touchdown and the
  controller noticing it (the controller has no sole sensors), and whenever a foot the
  controller thinks is in the air carries load.
"""

from __future__ import annotations

import numpy as np

from compliant_walk.analysis.geometry import signed_distances_to_hulls
from compliant_walk.analysis.log_format import Log, n_rows
from compliant_walk.analysis.series import finite_min

FOOT_LOAD_MIN_N = 20.0
"""N: a foot is part of the physical support polygon above this simulated vertical force."""

MIN_POLYGON_CORNERS = 3
"""Corners needed for a support polygon."""


def _margins(log: Log, mask: np.ndarray) -> np.ndarray:
    """(N,) signed distance of cop_true_world inside the hull of the masked corners [m]."""
    cop = np.asarray(log["cop_true_world"], dtype=float)[:, :2]
    corners = np.asarray(log["corner_pos_world"], dtype=float)[:, :, :2]
    out = np.full(len(cop), np.nan)
    usable = np.all(np.isfinite(cop), axis=1) & (mask.sum(axis=1) >= MIN_POLYGON_CORNERS)
    patterns = np.unique(mask[usable], axis=0) if usable.any() else []
    for pattern in patterns:
        rows = np.flatnonzero(usable & np.all(mask == pattern, axis=1))
        pts = corners[rows][:, pattern]
        good = np.all(np.isfinite(pts.reshape(len(rows), -1)), axis=1)
        rows, pts = rows[good], pts[good]
        if rows.size:
            out[rows] = signed_distances_to_hulls(cop[rows], pts)
    return out


def _has(log: Log, *keys: str) -> bool:
    return n_rows(log) >= 2 and all(k in log for k in keys)


def loaded_corners(log: Log) -> np.ndarray:
    """(N, 8) True for the corners of feet bearing more than FOOT_LOAD_MIN_N."""
    force = np.nan_to_num(np.asarray(log["corner_force_true"], dtype=float))
    feet = np.stack([force[:, :4].sum(axis=1), force[:, 4:].sum(axis=1)], axis=1) > FOOT_LOAD_MIN_N
    return np.repeat(feet, 4, axis=1)


def cop_margins(log: Log) -> np.ndarray | None:
    """(N,) margins [m] in the physical support polygon, NaN where undefined; None if no data."""
    if not _has(log, "cop_true_world", "corner_pos_world", "corner_force_true"):
        return None
    return _margins(log, loaded_corners(log))


def cop_margins_planned(log: Log) -> np.ndarray | None:
    """(N,) margins [m] in the controller's support polygon (``supporting_corners``)."""
    if not _has(log, "cop_true_world", "corner_pos_world", "supporting_corners"):
        return None
    return _margins(log, np.asarray(log["supporting_corners"], dtype=bool))


def cop_margin_min(log: Log) -> float | None:
    """m: smallest signed distance of the actual CoP inside the physical support polygon."""
    margins = cop_margins(log)
    return None if margins is None else finite_min(margins)


def cop_margin_planned_min(log: Log) -> float | None:
    """m: the same inside the polygon of the corners the controller treats as supporting."""
    margins = cop_margins_planned(log)
    return None if margins is None else finite_min(margins)
