"""(2b) Swing-leg inverse kinematics, analytic.

The leg is hip yaw (locked at 0), hip roll (x), hip pitch (y), knee (y), ankle pitch (y),
ankle roll (x), with the three hip axes meeting at the hip point and the two ankle axes at
the ankle point. With the hip yaw fixed, the five remaining joints place the ankle point
(3) and set the sole's pitch and roll (2); the sole's yaw follows.

Geometry is read from the controller's own MjModel, never from constants: the joint
anchors at the zero pose, the trunk at the origin. A leg whose axes or anchors do not fit
this chain (e.g. a pitch-roll-yaw hip) gets the differential IK of
``swing/differential_ik.py`` instead (:func:`leg_ik`).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.linalg import times_vector, transpose_times
from compliant_walk.controller.kernels.rotations import rpy_to_matrix
from compliant_walk.robot import names, require_id
from compliant_walk.robot.robot_names import TAEMU_NAMES, RobotNames

AXES = ((0, 0, 1), (1, 0, 0), (0, 1, 0), (0, 1, 0), (0, 1, 0), (1, 0, 0))  # yaw, roll, pitch, knee, ankle pitch, roll
AXIS_TOL = 1e-6  # [rad, m]: how far the zero pose may be from the chain the closed form solves


class NotAnalytic(ValueError):
    """The leg does not have the yaw-roll-pitch hip, straight zero pose and crossing axes of the closed form."""


class LegIK:
    """Analytic IK of one leg, in the trunk frame."""

    def __init__(self, model: mujoco.MjModel, side: str, robot: RobotNames = TAEMU_NAMES):
        """Raises NotAnalytic when the leg's zero pose does not fit the closed form."""
        if side not in names.SIDES:
            raise ValueError(f"side must be one of {names.SIDES}, got {side!r}")
        self.side = side
        leg = robot.leg_joints[side]
        joints = [require_id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in leg]
        data = mujoco.MjData(model)
        data.qpos[:] = model.qpos0
        data.qpos[:3] = 0.0                  # the trunk at the origin, level
        data.qpos[3:7] = (1.0, 0.0, 0.0, 0.0)
        mujoco.mj_kinematics(model, data)
        trunk = require_id(model, mujoco.mjtObj.mjOBJ_BODY, robot.trunk_body)
        rot_t = data.xmat[trunk].reshape(3, 3)
        anchors = [rot_t.T @ (data.xanchor[j] - data.xpos[trunk]) for j in joints]
        axes = [rot_t.T @ data.xaxis[j] for j in joints]
        foot = int(model.jnt_bodyid[joints[5]])
        fits = (all(np.allclose(a, b, atol=AXIS_TOL) for a, b in zip(axes, AXES, strict=True))
                and np.allclose(anchors[1], anchors[2], atol=AXIS_TOL) and np.allclose(anchors[4], anchors[5], atol=AXIS_TOL)
                and np.allclose(anchors[3][:2], anchors[2][:2], atol=AXIS_TOL)
                and np.allclose(anchors[4][:2], anchors[2][:2], atol=AXIS_TOL)
                and np.allclose(data.xmat[foot].reshape(3, 3), rot_t, atol=AXIS_TOL))
        if not fits:
            raise NotAnalytic(f"leg {side}: not a yaw-roll-pitch hip with a straight zero pose")
        self.hip_in_trunk_m = anchors[2].copy()
        # whether the hip yaw turns the leg about the hip point (sole_ik_in_g_yaw needs it)
        self.yaw_through_hip = bool(np.allclose(anchors[0][:2], anchors[2][:2], atol=AXIS_TOL))
        self.thigh_m = float(anchors[2][2] - anchors[3][2])
        self.shank_m = float(anchors[3][2] - anchors[4][2])
        site = require_id(model, mujoco.mjtObj.mjOBJ_SITE, robot.sole_centre_sites[side])
        foot_origin = rot_t.T @ (data.xpos[foot] - data.xpos[trunk])
        # the sole centre from the ankle point, foot frame (the foot body's origin is that point in TaeMu)
        self.sole_in_foot_m = model.site_pos[site].copy() + (foot_origin - anchors[4])
        self.max_reach_m = self.thigh_m + self.shank_m - 1e-4

    def sole_angles(self, sole_in_trunk_m: np.ndarray, foot_rot_in_trunk: np.ndarray) -> np.ndarray:
        """Joint angles (hip roll, hip pitch, knee, ankle pitch, ankle roll) [rad] that put
        the sole centre at ``sole_in_trunk_m`` [m] with the foot orientation given, trunk frame."""
        return self.solve(self.ankle_from_sole(sole_in_trunk_m, foot_rot_in_trunk), foot_rot_in_trunk)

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


@kernel("f8(f8[:], f8[:], f8[:, :], f8[:], f8[:], f8, f8, f8, f8[:])", writes=("q",))
def sole_ik_in_g_yaw(sole_g, roll_pitch_yaw, trunk_rot, hip_in_trunk, sole_in_foot, thigh, shank, max_reach, q):
    """:func:`sole_ik_in_g` with the hip yaw free (turning): returns the hip yaw [rad] that
    turns the leg to the foot's yaw in the trunk frame, and fills ``q`` (5,) with the other
    joints, solved in the frame the hip yaw turns (the hip yaw axis passes through the hip
    point, as LegIK checks: the roll and pitch axes meet it there). The sole's orientation
    is Rz(yaw) Ry(pitch) Rx(roll) in G (docs/design.md, "Turning")."""
    foot_t = transpose_times(trunk_rot, rpy_to_matrix(roll_pitch_yaw[0], roll_pitch_yaw[1], roll_pitch_yaw[2]))
    hip_yaw = math.atan2(foot_t[1, 0], foot_t[0, 0])
    offset = times_vector(foot_t, sole_in_foot)
    ankle_t = np.empty(3)
    for i in range(3):
        ankle_t[i] = trunk_rot[0, i] * sole_g[0] + trunk_rot[1, i] * sole_g[1] + trunk_rot[2, i] * sole_g[2] - offset[i]
    c, s = math.cos(hip_yaw), math.sin(hip_yaw)
    dx, dy = ankle_t[0] - hip_in_trunk[0], ankle_t[1] - hip_in_trunk[1]
    ankle_t[0] = hip_in_trunk[0] + c * dx + s * dy  # Rz(-hip_yaw) about the hip point
    ankle_t[1] = hip_in_trunk[1] - s * dx + c * dy
    foot_h = np.empty((3, 3))
    for j in range(3):
        foot_h[0, j] = c * foot_t[0, j] + s * foot_t[1, j]
        foot_h[1, j] = -s * foot_t[0, j] + c * foot_t[1, j]
        foot_h[2, j] = foot_t[2, j]
    _solve(ankle_t, foot_h, hip_in_trunk, thigh, shank, max_reach, q)
    return hip_yaw
