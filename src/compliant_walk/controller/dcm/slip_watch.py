"""Dynamic gait: the swings slow their forward motion once a stance foot has turned on the floor.

The swing foot's forward acceleration, a step width beside the stance foot, needs a yaw moment
that only the stance sole's friction gives (the hip yaws are locked). The horizontal motion is a
rest-to-rest cubic over ``horizontal_fraction`` of the swing, whose acceleration peaks at
6 d / T_h^2, so the moment it asks falls with the square of that time (docs/design.md, "The
swing's horizontal motion and the sole's friction"). A stance foot that turned more than
``swing_slip_turn_deg`` (2.5) over one single support, its yaw in G from its sole corners (the
controller's own kinematics and IMU), says the floor holds less than the swing asks: every later
swing ends its horizontal motion at ``swing_slip_horizontal_fraction`` of the swing instead (the
dynamic mode: 0.8 for 0.7, 0.77 of the peak acceleration). Each later single support that turns as
much again raises it by as much (0.1) up to ``swing_slip_most_fraction`` (0.9, 0.6 of the mode's
peak acceleration): a floor that still slips under the slowed swing gets a slower one.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from compliant_walk.controller.interface.enums import SINGLE
from compliant_walk.controller.torques.turning import wrap_rad

TURNS_KEPT = 32  # the single supports whose turn SlipWatch.turns_rad keeps (the last ones: a long walk allocates nothing)
CORNERS_PER_FOOT = 4  # front left, front right, back right, back left (robot/names.CORNER_KINDS)


def sole_yaw_rad(corners: np.ndarray, foot: int) -> float:
    """The yaw in G [rad] of foot ``foot``'s sole: its back-to-front direction from its corners (8, 3)."""
    c = corners[CORNERS_PER_FOOT * foot:CORNERS_PER_FOOT * (foot + 1)]
    dx = float(c[0, 0] + c[1, 0] - c[2, 0] - c[3, 0])
    dy = float(c[0, 1] + c[1, 1] - c[2, 1] - c[3, 1])
    return math.atan2(dy, dx)


class SlipWatch:
    """Call :meth:`enter_phase` at every phase's start (DynamicGait.enter_phase, after the swing's
    lift-off): it measures each single support's turn of the stance foot and slows the swings."""

    def __init__(self, turn_deg: float, slowed_fraction: float, most_fraction: float | None = None):
        self.turn_rad = math.radians(turn_deg)   # 0: never slows
        self.slowed_fraction = slowed_fraction
        self.most_fraction = slowed_fraction if most_fraction is None else max(most_fraction, slowed_fraction)
        self._raise = 0.0                        # each later raise [swing fraction]: the first one's
        self.turns_rad: deque[float] = deque(maxlen=TURNS_KEPT)  # the last single supports' turns of their stance foot [rad]
        self.slowed = False                      # the swings are slowed (from the next lift-off on)
        self._stance: int | None = None
        self._yaw0 = 0.0

    def enter_phase(self, state, phase, swing) -> None:
        """``state``: the estimator's KinematicState; ``phase``: the one starting; ``swing``: the
        gait's SwingLeg, whose ``horizontal_fraction`` the next swings start with."""
        if self.turn_rad <= 0.0:
            return
        if phase.kind == SINGLE:
            self._stance, self._yaw0 = int(phase.stance), sole_yaw_rad(state.corners, int(phase.stance))
            return
        if self._stance is None:
            return
        turn = wrap_rad(sole_yaw_rad(state.corners, self._stance) - self._yaw0)
        self._stance = None
        self.turns_rad.append(turn)
        if abs(turn) <= self.turn_rad:
            return
        if not self.slowed:
            self.slowed = True
            self._raise = max(self.slowed_fraction - swing.horizontal_fraction, 0.0)
            swing.horizontal_fraction = max(swing.horizontal_fraction, self.slowed_fraction)
        elif swing.horizontal_fraction < self.most_fraction:
            swing.horizontal_fraction = min(swing.horizontal_fraction + self._raise, self.most_fraction)
