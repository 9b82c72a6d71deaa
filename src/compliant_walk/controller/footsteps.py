"""Footholds toward a goal: the plan of a walk to ``[gait] goal = [x, y, yaw]``.

The goal is where the midpoint of the two sole centres should end, in the plan frame (the
start frame O: the midpoint of the soles at the start, x forward). Forward and backward
travel is split into swings of at most ``|step_length_m|``, alternating feet as in the
paper's plan (each foot lands one step ahead of the other); sideways travel into pairs of
swings of at most ``LATERAL_STEP_M``: the foot on the side of the motion steps out and the
other closes in, so the stance is never narrower than ``step_width_m``. A last swing brings
the trailing foot beside the other, so the walk ends standing at the goal, feet
``step_width_m`` apart (docs/design.md, "Walking to a goal").
"""

from __future__ import annotations

import math

import numpy as np

from compliant_walk.controller.enums import LEFT, RIGHT, Foot
from compliant_walk.errors import ConfigError

LATERAL_STEP_M = 0.05  # the most a swing moves a foot sideways [m]
EPS_M = 1e-9


def _counts(goal_xy: tuple[float, float], step_length_m: float) -> tuple[int, int, int]:
    """(forward swings, sideways pairs, swings in all, the closing one included)."""
    dx, dy = goal_xy
    if abs(dx) > EPS_M and abs(step_length_m) < EPS_M:
        raise ConfigError(f"0 m with a goal {dx!r} m ahead or behind: with a goal, |step_length| is the longest "
                          "forward or backward swing; valid: not 0", key="gait.step_length")
    n_x = math.ceil(abs(dx) / abs(step_length_m) - EPS_M) if abs(dx) > EPS_M else 0
    pairs = math.ceil(abs(dy) / LATERAL_STEP_M - EPS_M) if abs(dy) > EPS_M else 0
    advancing = max(n_x, 2 * pairs)
    if advancing == 0:
        return 0, 0, 0
    # the last advancing swing lands at the goal; so did the one before it unless it lagged
    before_done = n_x <= advancing - 1 and 2 * pairs - 1 <= advancing - 1
    return n_x, pairs, advancing + (0 if before_done else 1)


def swings_to_goal(goal_xy: tuple[float, float], step_length_m: float) -> int:
    """How many swings the walk to ``goal_xy`` [m] takes (0 when it is where the robot stands)."""
    return _counts(goal_xy, step_length_m)[2]


def goal_footholds(goal_xy: tuple[float, float], step_length_m: float,
                   step_width_m: float) -> tuple[np.ndarray, list[Foot]]:
    """The swings' footholds (K, 3) in the plan frame [m] (sole centres, flat ground) and the
    swinging foot of each, for a walk from feet at (0, +-w/2) to feet at goal +- (0, w/2)."""
    dx, dy = goal_xy
    n_x, pairs, n = _counts(goal_xy, step_length_m)
    half = 0.5 * step_width_m
    first = LEFT if dy > EPS_M else RIGHT  # the foot on the side of a sideways motion leads
    positions, sides = [], []
    for k in range(1, n + 1):
        side = first if k % 2 == 1 else first.other
        x = dx * min(k, n_x) / n_x if n_x else 0.0
        y = dy * min(math.ceil(k / 2), pairs) / pairs if pairs else 0.0
        positions.append((x, y + (half if side == LEFT else -half), 0.0))
        sides.append(side)
    return np.array(positions).reshape(-1, 3), sides
