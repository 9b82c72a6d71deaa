"""State estimation from the robot's own sensors: kinematics, CoM, contact Jacobians.

The estimator owns a private MjData of the controller's model (never the plant's). Each
cycle it poses that model from the encoders and the IMU, with the trunk at the origin of a
gravity-aligned frame G (axes of the IMU's reference frame, z up). The support frame S of
the paper (DESIGN.md section 3) is G translated to the centre of the supporting corners;
:meth:`KinematicState.to_support` moves a point from G to S.
"""

from __future__ import annotations

import mujoco
import numpy as np

from compliant_walk.controller.jit import kernel
from compliant_walk.controller.types import SensorReading
from compliant_walk.robot import names, require_id


class KinematicState:
    """What the estimator knows this cycle; positions in G [m], velocities [m/s].

    The arrays are the estimator's buffers, filled in place by each :meth:`KinematicEstimator.update`:
    they hold this cycle's values until the next update, so copy what must outlive the cycle.
    """

    def __init__(self, nv: int):
        self.com = np.zeros(3)                   # (3,) CoM in G
        self.corners = np.zeros((8, 3))          # (8, 3) sole corners in G, order names.CORNER_SITES
        self.corners_from_com = np.zeros((8, 3))  # (8, 3) corners minus CoM
        self.sole_centres = np.zeros((2, 3))     # (2, 3) left, right sole centres in G
        self.trunk_rot = np.zeros((3, 3))        # (3, 3) trunk orientation in G (from the IMU)
        self.corner_minus_com_jac = np.zeros((8, 3, nv))  # d(r_corner - r_C)/dqvel
        self.com_jac = np.zeros((3, nv))         # d r_C / dqvel
        self.corner_vel = np.zeros((8, 3))       # corner velocities in G (trunk at rest in G)
        self.com_vel = np.zeros(3)               # CoM velocity in G (trunk at rest in G)
        self.trunk_rpy = np.zeros(3)             # roll, pitch, yaw [rad]
        self.trunk_rate = np.zeros(3)            # trunk angular velocity in G [rad/s]


class KinematicEstimator:
    """Poses the controller's own model from a :class:`SensorReading`."""

    def __init__(self, model: mujoco.MjModel):
        self.model = model
        self.data = d = mujoco.MjData(model)
        obj = mujoco.mjtObj
        self.trunk_id = require_id(model, obj.mjOBJ_BODY, names.TRUNK_BODY)
        root = require_id(model, obj.mjOBJ_JOINT, names.ROOT_JOINT)
        if model.jnt_type[root] != mujoco.mjtJoint.mjJNT_FREE:
            raise ValueError(f"joint '{names.ROOT_JOINT}' must be a free joint")
        joint_ids = [require_id(model, obj.mjOBJ_JOINT, j) for j in names.JOINTS]
        self.qpos_adr = np.array([model.jnt_qposadr[j] for j in joint_ids], dtype=np.int64)
        self.dof_adr = np.array([model.jnt_dofadr[j] for j in joint_ids], dtype=np.int64)  # int64: kernels take i8
        self.qpos_joints = _as_slice(self.qpos_adr)  # a slice when contiguous: faster to assign
        self.dof_joints = _as_slice(self.dof_adr)
        self.corner_ids = [require_id(model, obj.mjOBJ_SITE, s) for s in names.CORNER_SITES]
        self.point_ids = np.array(self.corner_ids + [require_id(model, obj.mjOBJ_SITE, names.SOLE_CENTRE_SITES[s])
                                                     for s in names.SIDES], dtype=np.int64)
        self.foot_ids = [require_id(model, obj.mjOBJ_BODY, names.FOOT_BODIES[s]) for s in names.SIDES]
        # each corner's Jacobian comes from its body's (one mj_jacBody per foot, not one call per corner)
        self.corner_bodies = sorted({int(model.site_bodyid[s]) for s in self.corner_ids})
        slots = [self.corner_bodies.index(int(model.site_bodyid[s])) for s in self.corner_ids]
        self.corner_slot = np.array(slots, dtype=np.int64)
        self.body_slot_ids = np.array(self.corner_bodies, dtype=np.int64)
        imu = require_id(model, obj.mjOBJ_SITE, names.IMU_SITE)
        self.imu_rot_in_trunk = _site_rot_in_body(model, imu)
        self.imu_aligned = bool(np.allclose(self.imu_rot_in_trunk, np.eye(3)))
        self.total_mass_kg = float(model.body_subtreemass[self.trunk_id])
        nv = model.nv
        d.qpos[:] = 0.0
        d.qvel[:] = 0.0
        # views of MjData's memory, taken once (each attribute read builds a new view)
        self._qpos, self._qvel, self._site_xpos = d.qpos, d.qvel, d.site_xpos
        self._xpos = d.xpos
        self._trunk_com, self._trunk_xmat = d.subtree_com[self.trunk_id], d.xmat[self.trunk_id]  # row views
        self._body_jacp = np.zeros((len(self.corner_bodies), 3, nv))
        self._body_jacr = np.zeros((len(self.corner_bodies), 3, nv))
        self._body_jac_views = [(b, self._body_jacp[k], self._body_jacr[k]) for k, b in enumerate(self.corner_bodies)]
        self._momentum = np.zeros(nv)
        self.state = KinematicState(nv)

    def update(self, reading: SensorReading) -> KinematicState:
        """Pose the model from one reading and return the kinematic state in G (buffers reused)."""
        m, d, st = self.model, self.data, self.state
        if self.imu_aligned:
            quat_trunk, gyro_trunk = reading.imu_quat_wxyz, reading.imu_gyro_rad_s
        else:
            quat_trunk = _trunk_quat_from_imu(reading.imu_quat_wxyz, self.imu_rot_in_trunk)
            gyro_trunk = self.imu_rot_in_trunk @ reading.imu_gyro_rad_s
        qpos, qvel = self._qpos, self._qvel
        qpos[3:7] = quat_trunk        # the trunk stays at the origin of G (qpos[:3] = 0)
        qpos[self.qpos_joints] = reading.joint_pos_rad
        qvel[3:6] = gyro_trunk        # qvel[:3] = 0: G moves with the trunk
        qvel[self.dof_joints] = reading.joint_vel_rad_s
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)  # Jacobians are stale without it (DESIGN.md section 10)
        mujoco.mj_jacSubtreeCom(m, d, st.com_jac, self.trunk_id)
        for body, jacp, jacr in self._body_jac_views:
            mujoco.mj_jacBody(m, d, jacp, jacr, body)
        fill_state(self._site_xpos, self.point_ids, self._trunk_com, self._trunk_xmat,
                   self._xpos, self.body_slot_ids, self._body_jacp, self._body_jacr, self.corner_slot, qvel,
                   st.com_jac, st.com, st.corners, st.corners_from_com, st.sole_centres, st.trunk_rot,
                   st.corner_minus_com_jac, st.corner_vel, st.com_vel, st.trunk_rpy, st.trunk_rate)
        return st

    def foot_rotation(self, side: int) -> np.ndarray:
        """(3, 3) orientation in G of foot ``side`` (0 left, 1 right) in the last pose."""
        return self.data.xmat[self.foot_ids[side]].reshape(3, 3).copy()

    def momentum(self, dofs: np.ndarray) -> np.ndarray:
        """Generalised momentum M[dofs, :] qvel of the last pose [kg m^2/s]."""
        mujoco.mj_crb(self.model, self.data)
        mujoco.mj_mulM(self.model, self.data, self._momentum, self._qvel)
        return self._momentum[dofs]


def _as_slice(index: np.ndarray) -> slice | np.ndarray:
    if np.array_equal(index, np.arange(index[0], index[0] + len(index))):
        return slice(int(index[0]), int(index[0]) + len(index))
    return index


def _site_rot_in_body(model: mujoco.MjModel, site: int) -> np.ndarray:
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, model.site_quat[site])
    return rot.reshape(3, 3)


def _trunk_quat_from_imu(imu_quat: np.ndarray, imu_rot_in_trunk: np.ndarray) -> np.ndarray:
    """Trunk orientation from the IMU's, given how the IMU is mounted in the trunk."""
    r_imu = np.zeros(9)
    mujoco.mju_quat2Mat(r_imu, np.asarray(imu_quat, dtype=float) / np.linalg.norm(imu_quat))
    r_trunk = r_imu.reshape(3, 3) @ imu_rot_in_trunk.T
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, r_trunk.ravel())
    return quat


@kernel("void(f8[:, :], i8[:], f8[:], f8[:], f8[:, :], i8[:], f8[:, :, :], f8[:, :, :], i8[:], f8[:], f8[:, :],"
        " f8[:], f8[:, :], f8[:, :], f8[:, :], f8[:, :], f8[:, :, :], f8[:, :], f8[:], f8[:], f8[:])")
def fill_state(site_xpos, point_ids, subtree_com, trunk_xmat, xpos, body_ids, body_jacp, body_jacr, corner_slot, qvel,
               com_jac, com, corners, corners_from_com, sole_centres, trunk_rot, corner_minus_com_jac, corner_vel,
               com_vel, trunk_rpy, trunk_rate):
    """The kinematic state from a posed model (a kernel; outputs are the arguments after ``com_jac``).

    A corner p on body b moves with v_p = v_b + w_b x (p - x_b), so its Jacobian is
    J_p = Jp_b - [p - x_b]x Jr_b, from the body's translational and rotational Jacobians.
    """
    nv = qvel.shape[0]
    for i in range(3):
        com[i] = subtree_com[i]
        for j in range(3):
            trunk_rot[i, j] = trunk_xmat[3 * i + j]
    for k in range(8):
        for i in range(3):
            corners[k, i] = site_xpos[point_ids[k], i]
            corners_from_com[k, i] = corners[k, i] - com[i]
    for s in range(2):
        for i in range(3):
            sole_centres[s, i] = site_xpos[point_ids[8 + s], i]
    for i in range(3):
        v = 0.0
        for c in range(nv):
            v += com_jac[i, c] * qvel[c]
        com_vel[i] = v
    for k in range(8):
        b = corner_slot[k]
        rx = corners[k, 0] - xpos[body_ids[b], 0]
        ry = corners[k, 1] - xpos[body_ids[b], 1]
        rz = corners[k, 2] - xpos[body_ids[b], 2]
        vx = vy = vz = 0.0
        for c in range(nv):
            wx, wy, wz = body_jacr[b, 0, c], body_jacr[b, 1, c], body_jacr[b, 2, c]
            jx = body_jacp[b, 0, c] + wy * rz - wz * ry
            jy = body_jacp[b, 1, c] + wz * rx - wx * rz
            jz = body_jacp[b, 2, c] + wx * ry - wy * rx
            vx += jx * qvel[c]
            vy += jy * qvel[c]
            vz += jz * qvel[c]
            corner_minus_com_jac[k, 0, c] = jx - com_jac[0, c]
            corner_minus_com_jac[k, 1, c] = jy - com_jac[1, c]
            corner_minus_com_jac[k, 2, c] = jz - com_jac[2, c]
        corner_vel[k, 0], corner_vel[k, 1], corner_vel[k, 2] = vx, vy, vz
    # roll, pitch, yaw of R = Rz Ry Rx (rotations.matrix_to_rpy)
    trunk_rpy[1] = np.arcsin(max(-1.0, min(1.0, -trunk_rot[2, 0])))
    trunk_rpy[0] = np.arctan2(trunk_rot[2, 1], trunk_rot[2, 2])
    trunk_rpy[2] = np.arctan2(trunk_rot[1, 0], trunk_rot[0, 0])
    gyro = qvel[3:6]
    for i in range(3):
        trunk_rate[i] = trunk_rot[i, 0] * gyro[0] + trunk_rot[i, 1] * gyro[1] + trunk_rot[i, 2] * gyro[2]
