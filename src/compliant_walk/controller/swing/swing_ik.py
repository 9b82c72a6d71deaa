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

from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.linalg import times_vector, transpose_times
from compliant_walk.controller.kernels.rotations import rpy_to_matrix
from compliant_walk.robot import names, require_id


class LegIK:
    """Analytic IK of one leg, in the trunk frame."""

    def __init__(self, model: mujoco.MjModel, side: str):
        if side not in names.SIDES:
            raise ValueError(f"side must be one of {names.SIDES}, got {side!r}")
        body = lambda n: require_id(model, mujoco.mjtObj.mjOBJ_BODY, n)  # noqa: E731
        self.side = side
        self.hip_in_trunk_m = model.body_pos[body(names.HIP_BODIES[side])].copy()
        self.thigh_m = float(-model.body_pos[body(names.SHANK_BODIES[side])][2])
        self.shank_m = float(-model.body_pos[body(names.ANKLE_BODIES[side])][2])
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
        q = np.empty(5)
        _solve(np.asarray(ankle_in_trunk_m, dtype=float), np.asarray(foot_rot_in_trunk, dtype=float),
               self.hip_in_trunk_m, self.thigh_m, self.shank_m, self.max_reach_m, q)
        return q

    def ankle_from_sole(self, sole_in_trunk_m: np.ndarray, foot_rot_in_trunk: np.ndarray) -> np.ndarray:
        """Ankle point that puts the sole centre at ``sole_in_trunk_m`` [m]."""
        return np.asarray(sole_in_trunk_m) - foot_rot_in_trunk @ self.sole_in_foot_m

    def solve_sole_in_g(self, sole_g: np.ndarray, roll_pitch_yaw: np.ndarray, trunk_rot: np.ndarray, q: np.ndarray) -> None:
        """The joint angles ``q`` (5,) that put the sole centre at ``sole_g`` [m] with the
        orientation Rz(yaw) Ry(pitch) Rx(roll), both in G, given the trunk orientation in G."""
        sole_ik_in_g.unchecked(sole_g, roll_pitch_yaw, trunk_rot, self.hip_in_trunk_m, self.sole_in_foot_m, self.thigh_m,
                     self.shank_m, self.max_reach_m, q)


@kernel("void(f8[:], f8[:, :], f8[:], f8, f8, f8, f8[:])", writes=("q",))
def _solve(ankle_in_trunk, foot_rot_in_trunk, hip_in_trunk, thigh, shank, max_reach, q):
    """The analytic IK (a kernel filling ``q`` [rad]); see :meth:`LegIK.solve`. Positions and
    the thigh, shank and reach lengths in metres, in the trunk frame."""
    px = ankle_in_trunk[0] - hip_in_trunk[0]
    py = ankle_in_trunk[1] - hip_in_trunk[1]
    pz = ankle_in_trunk[2] - hip_in_trunk[2]
    roll = math.atan2(py, -pz)
    xs = px
    zs = -math.hypot(py, pz)
    dist = math.hypot(xs, zs)
    if dist > max_reach:
        xs, zs = xs * max_reach / dist, zs * max_reach / dist
        dist = max_reach
    cos_knee = (dist * dist - thigh * thigh - shank * shank) / (2.0 * thigh * shank)
    knee = math.acos(min(1.0, max(-1.0, cos_knee)))
    a_coef = thigh + shank * math.cos(knee)
    b_coef = shank * math.sin(knee)
    pitch = math.atan2(-xs, -zs) - math.atan2(b_coef, a_coef)
    # the foot's orientation relative to the shank: (Rx(roll) Ry(pitch + knee))^T R_foot
    ca, sa, cb, sb = math.cos(roll), math.sin(roll), math.cos(pitch + knee), math.sin(pitch + knee)
    shank_rot = np.array([[cb, 0.0, sb], [sa * sb, ca, -sa * cb], [-ca * sb, sa, ca * cb]])
    rel = transpose_times(shank_rot, foot_rot_in_trunk)
    q[0], q[1], q[2] = roll, pitch, knee
    q[3] = math.atan2(-rel[2, 0], rel[0, 0])   # ankle pitch
    q[4] = math.atan2(-rel[1, 2], rel[1, 1])   # ankle roll


@kernel("void(f8[:], f8[:], f8[:, :], f8[:], f8[:], f8, f8, f8, f8[:])", writes=("q",))
def sole_ik_in_g(sole_g, roll_pitch_yaw, trunk_rot, hip_in_trunk, sole_in_foot, thigh, shank, max_reach, q):
    """:meth:`LegIK.solve_sole_in_g` as a kernel: targets moved into the trunk frame, then
    solved (lengths [m], angles [rad])."""
    foot_t = transpose_times(trunk_rot, rpy_to_matrix(roll_pitch_yaw[0], roll_pitch_yaw[1], roll_pitch_yaw[2]))
    offset = times_vector(foot_t, sole_in_foot)
    ankle_t = np.empty(3)
    for i in range(3):
        ankle_t[i] = trunk_rot[0, i] * sole_g[0] + trunk_rot[1, i] * sole_g[1] + trunk_rot[2, i] * sole_g[2] - offset[i]
    _solve(ankle_t, foot_t, hip_in_trunk, thigh, shank, max_reach, q)
