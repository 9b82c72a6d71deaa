"""State estimation from the robot's own sensors: kinematics, CoM, contact Jacobians.

The estimator owns a private MjData of the controller's model (never the plant's). Each
cycle it poses that model from the encoders and the IMU, with the trunk at the origin of a
gravity-aligned frame G (axes of the IMU's reference frame, z up). The support frame S of
the paper (DESIGN.md section 3) is G translated to the centre of the supporting corners;
:meth:`KinematicState.to_support` moves a point from G to S.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from compliant_walk.controller.rotations import matrix_to_rpy
from compliant_walk.controller.types import SensorReading
from compliant_walk.robot import names, require_id


@dataclass
class KinematicState:
    """What the estimator knows this cycle; positions in G [m], velocities [m/s]."""

    com: np.ndarray                 # (3,) CoM in G
    corners: np.ndarray             # (8, 3) sole corners in G, order names.CORNER_SITES
    sole_centres: np.ndarray        # (2, 3) left, right sole centres in G
    trunk_rot: np.ndarray           # (3, 3) trunk orientation in G (from the IMU)
    corner_minus_com_jac: np.ndarray  # (8, 3, nv) d(r_corner - r_C)/dqvel
    com_jac: np.ndarray             # (3, nv) d r_C / dqvel
    corner_vel: np.ndarray          # (8, 3) corner velocities in G (trunk at rest in G)
    com_vel: np.ndarray             # (3,) CoM velocity in G (trunk at rest in G)
    trunk_rpy: tuple[float, float, float]  # roll, pitch, yaw [rad]
    trunk_rate: np.ndarray          # (3,) trunk angular velocity in G [rad/s]


class KinematicEstimator:
    """Poses the controller's own model from a :class:`SensorReading`."""

    def __init__(self, model: mujoco.MjModel):
        self.model = model
        self.data = mujoco.MjData(model)
        obj = mujoco.mjtObj
        self.trunk_id = require_id(model, obj.mjOBJ_BODY, names.TRUNK_BODY)
        root = require_id(model, obj.mjOBJ_JOINT, names.ROOT_JOINT)
        if model.jnt_type[root] != mujoco.mjtJoint.mjJNT_FREE:
            raise ValueError(f"joint '{names.ROOT_JOINT}' must be a free joint")
        joint_ids = [require_id(model, obj.mjOBJ_JOINT, j) for j in names.JOINTS]
        self.qpos_adr = np.array([model.jnt_qposadr[j] for j in joint_ids])
        self.dof_adr = np.array([model.jnt_dofadr[j] for j in joint_ids])
        self.qpos_joints = _as_slice(self.qpos_adr)  # a slice when contiguous: faster to assign
        self.dof_joints = _as_slice(self.dof_adr)
        self.corner_ids = [require_id(model, obj.mjOBJ_SITE, s) for s in names.CORNER_SITES]
        self.point_ids = np.array(self.corner_ids + [require_id(model, obj.mjOBJ_SITE, names.SOLE_CENTRE_SITES[s])
                                                     for s in names.SIDES])
        self.foot_ids = [require_id(model, obj.mjOBJ_BODY, names.FOOT_BODIES[s]) for s in names.SIDES]
        imu = require_id(model, obj.mjOBJ_SITE, names.IMU_SITE)
        self.imu_rot_in_trunk = _site_rot_in_body(model, imu)
        self.imu_aligned = bool(np.allclose(self.imu_rot_in_trunk, np.eye(3)))
        self.total_mass_kg = float(model.body_subtreemass[self.trunk_id])
        nv = model.nv
        self.data.qpos[:] = 0.0
        self.data.qvel[:] = 0.0
        self._jac_com = np.zeros((3, nv))
        self._corner_jac = np.zeros((8, 3, nv))
        self._mass_matrix = np.zeros((nv, nv))

    def update(self, reading: SensorReading) -> KinematicState:
        """Pose the model from one reading and return the kinematic state in G."""
        m, d = self.model, self.data
        if self.imu_aligned:
            quat_trunk = reading.imu_quat_wxyz
        else:
            quat_trunk = _trunk_quat_from_imu(reading.imu_quat_wxyz, self.imu_rot_in_trunk)
        d.qpos[3:7] = quat_trunk      # the trunk stays at the origin of G (qpos[:3] = 0)
        d.qpos[self.qpos_joints] = reading.joint_pos_rad
        gyro_trunk = reading.imu_gyro_rad_s if self.imu_aligned else self.imu_rot_in_trunk @ reading.imu_gyro_rad_s
        d.qvel[3:6] = gyro_trunk      # qvel[:3] = 0: G moves with the trunk
        d.qvel[self.dof_joints] = reading.joint_vel_rad_s
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)  # Jacobians are stale without it (DESIGN.md section 10)
        mujoco.mj_jacSubtreeCom(m, d, self._jac_com, self.trunk_id)
        for k, site in enumerate(self.corner_ids):
            mujoco.mj_jacSite(m, d, self._corner_jac[k], None, site)
        com_vel = self._jac_com @ d.qvel
        corner_vel = self._corner_jac @ d.qvel
        trunk_rot = d.xmat[self.trunk_id].reshape(3, 3).copy()
        points = d.site_xpos[self.point_ids]  # fancy indexing copies: 8 corners, 2 sole centres
        return KinematicState(
            com=d.subtree_com[self.trunk_id].copy(),
            corners=points[:8],
            sole_centres=points[8:],
            trunk_rot=trunk_rot,
            corner_minus_com_jac=self._corner_jac - self._jac_com[None],
            com_jac=self._jac_com.copy(),
            corner_vel=corner_vel,
            com_vel=com_vel,
            trunk_rpy=matrix_to_rpy(trunk_rot.tolist()),  # floats from lists: faster than numpy scalars
            trunk_rate=trunk_rot @ gyro_trunk,
        )


    def foot_rotation(self, side: int) -> np.ndarray:
        """(3, 3) orientation in G of foot ``side`` (0 left, 1 right) in the last pose."""
        return self.data.xmat[self.foot_ids[side]].reshape(3, 3).copy()

    def momentum(self, dofs: np.ndarray) -> np.ndarray:
        """Generalised momentum M[dofs, :] qvel of the last pose [kg m^2/s]."""
        mujoco.mj_crb(self.model, self.data)
        mujoco.mj_fullM(self.model, self.data, self._mass_matrix)
        return self._mass_matrix[dofs] @ self.data.qvel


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
