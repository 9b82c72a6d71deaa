"""(2b) Swing-leg inverse kinematics, analytic.

The leg is hip yaw (locked at 0), hip roll (x), hip pitch (y), knee (y), ankle pitch (y),
ankle roll (x), with the three hip axes meeting at the hip point and the two ankle axes at
the ankle point. With the hip yaw fixed, the five remaining joints place the ankle point
(3) and set the sole's pitch and roll (2); the sole's yaw follows.

Geometry is read from the controller's own MjModel, never from constants.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from compliant_walk.controller.rotations import rot_x, rot_y
from compliant_walk.robot import names, require_id


class LegIK:
    """Analytic IK of one leg, in the trunk frame."""

    def __init__(self, model: mujoco.MjModel, side: str):
        if side not in names.SIDES:
            raise ValueError(f"side must be one of {names.SIDES}, got {side!r}")
        body = lambda n: require_id(model, mujoco.mjtObj.mjOBJ_BODY, n)  # noqa: E731
        self.side = side
        self.hip_in_trunk_m = model.body_pos[body(f"{side}_hip_yaw_link")].copy()
        self.thigh_m = float(-model.body_pos[body(f"{side}_shank")][2])
        self.shank_m = float(-model.body_pos[body(f"{side}_ankle_link")][2])
        site = require_id(model, mujoco.mjtObj.mjOBJ_SITE, names.SOLE_CENTRE_SITES[side])
        self.sole_in_foot_m = model.site_pos[site].copy()
        self.max_reach_m = self.thigh_m + self.shank_m - 1e-4

    def solve(self, ankle_in_trunk_m: np.ndarray, foot_rot_in_trunk: np.ndarray) -> np.ndarray:
        """Joint angles (hip roll, hip pitch, knee, ankle pitch, ankle roll) [rad].

        Args:
            ankle_in_trunk_m: desired ankle point in the trunk frame [m].
            foot_rot_in_trunk: desired 3x3 foot orientation in the trunk frame.
        Out-of-reach targets are pulled back along the hip-ankle line (knee straight).
        """
        px, py, pz = np.asarray(ankle_in_trunk_m, dtype=float) - self.hip_in_trunk_m
        roll = math.atan2(py, -pz)
        xs = px
        zs = -math.hypot(py, pz)
        l1, l2 = self.thigh_m, self.shank_m
        dist = math.hypot(xs, zs)
        if dist > self.max_reach_m:
            xs, zs = xs * self.max_reach_m / dist, zs * self.max_reach_m / dist
            dist = self.max_reach_m
        cos_knee = (dist * dist - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
        knee = math.acos(min(1.0, max(-1.0, cos_knee)))
        a_coef = l1 + l2 * math.cos(knee)
        b_coef = l2 * math.sin(knee)
        pitch = math.atan2(-xs, -zs) - math.atan2(b_coef, a_coef)
        leg = rot_x(roll) @ rot_y(pitch + knee)
        q = leg.T @ foot_rot_in_trunk
        ankle_roll = math.atan2(-q[1, 2], q[1, 1])
        ankle_pitch = math.atan2(-q[2, 0], q[0, 0])
        return np.array([roll, pitch, knee, ankle_pitch, ankle_roll])

    def ankle_from_sole(self, sole_in_trunk_m: np.ndarray, foot_rot_in_trunk: np.ndarray) -> np.ndarray:
        """Ankle point that puts the sole centre at ``sole_in_trunk_m`` [m]."""
        return np.asarray(sole_in_trunk_m) - foot_rot_in_trunk @ self.sole_in_foot_m
