"""State estimation from the robot's own sensors: kinematics, CoM, contact Jacobians.

The estimator owns a private MjData of the controller's model (never the plant's). Each
cycle it poses that model from the encoders and the IMU, with the trunk at the origin of a
gravity-aligned frame G (axes of the IMU's reference frame, z up). The support frame S of
the paper (docs/design.md, "S, the support frame") is G translated to the centre of the supporting corners
(the controller's Diagnostics derive S-frame values from G when they are read).

The arithmetic after MuJoCo's kinematics is one kernel, :func:`fill_state` (kinematics_kernel.py).
"""

from __future__ import annotations

import mujoco
import numpy as np

from compliant_walk.controller.estimation.imu_levelling import ImuLevelling, Levelling
from compliant_walk.controller.estimation.imu_mount import pose_trunk_and_joints
from compliant_walk.controller.estimation.kinematics_kernel import (  # the blocks import KINEMATIC_STATE from here too
    COM_JAC,
    KINEMATIC_STATE,
    N_POINT_SITES,
    PosedModel,
    TrunkTree,
    dof_chains,
    fill_state,
)
from compliant_walk.controller.interface.types import SensorReading
from compliant_walk.controller.kernels.jit import CheckedOnce
from compliant_walk.controller.kernels.linalg import symmetric_rows_times
from compliant_walk.controller.kernels.records import new_record
from compliant_walk.robot import names, require_id
from compliant_walk.robot.robot_names import TAEMU_NAMES, RobotNames


class KinematicState:
    """What the estimator knows this cycle; positions in G [m], velocities [m/s].

    The arrays are the estimator's buffers, filled in place by each :meth:`KinematicEstimator.update`:
    they hold this cycle's values until the next update, so copy what must outlive the cycle.
    """

    def __init__(self, nv: int):
        self.record = new_record(KINEMATIC_STATE)  # the small arrays below, as one kernel argument
        r = self.record[0]
        self.com, self.corners, self.corners_from_com = r.com, r.corners, r.corners_from_com  # views of the record
        self.sole_centres, self.trunk_rot, self.corner_vel = r.sole_centres, r.trunk_rot, r.corner_vel
        self.com_vel, self.trunk_rpy, self.trunk_rate = r.com_vel, r.trunk_rpy, r.trunk_rate
        self.joint_pos, self.joint_vel = r.joint_pos, r.joint_vel  # (12,) the reading's, copied [rad, rad/s]
        self.jacobians = np.zeros((COM_JAC + 1, 3, nv))       # the buffer behind the two Jacobians below
        self.corner_minus_com_jac = self.jacobians[:COM_JAC]  # (8, 3, nv) d(r_corner - r_C)/dqvel
        self.com_jac = self.jacobians[COM_JAC]                # (3, nv) d r_C / dqvel


class KinematicEstimator:
    """Poses the controller's own model from a :class:`SensorReading`."""

    def __init__(self, model: mujoco.MjModel, gyro_alpha: float = 1.0, robot: RobotNames = TAEMU_NAMES,
                 levelling: ImuLevelling | None = None):
        """``gyro_alpha``: the per-cycle gain of a first-order low-pass on the gyro (1: none);
        the filtered rate is what every velocity of the state sees (CoM and corner
        velocities, the trunk rate, the swing leg's momentum). ``robot``: the names in ``model``.
        ``levelling``: the IMU's tilt levelled at the start from the soles (imu_levelling.py;
        None: the IMU's orientation as it reads)."""
        self.model = model
        self.gyro_alpha = gyro_alpha
        self.levelling = levelling
        self._gyro_started = False
        self.data = d = mujoco.MjData(model)
        obj = mujoco.mjtObj
        self.trunk_id = require_id(model, obj.mjOBJ_BODY, robot.trunk_body)
        root = require_id(model, obj.mjOBJ_JOINT, robot.root_joint)
        if model.jnt_type[root] != mujoco.mjtJoint.mjJNT_FREE:
            raise ValueError(f"joint '{robot.root_joint}' must be a free joint")
        joint_ids = [require_id(model, obj.mjOBJ_JOINT, j) for j in robot.joints]
        self.qpos_adr = np.array([model.jnt_qposadr[j] for j in joint_ids], dtype=np.int64)
        self.dof_adr = np.array([model.jnt_dofadr[j] for j in joint_ids], dtype=np.int64)  # int64: kernels take i8
        self.corner_ids = [require_id(model, obj.mjOBJ_SITE, s) for s in robot.corner_sites]
        self.point_ids = np.array(self.corner_ids + [require_id(model, obj.mjOBJ_SITE, robot.sole_centre_sites[s])
                                                     for s in names.SIDES], dtype=np.int64)
        self.foot_ids = [require_id(model, obj.mjOBJ_BODY, robot.foot_body[s]) for s in names.SIDES]
        # each corner's Jacobian comes from its body's (one mj_jacBody per foot, not one call per corner)
        self.corner_bodies = sorted({int(model.site_bodyid[s]) for s in self.corner_ids})
        slots = [self.corner_bodies.index(int(model.site_bodyid[s])) for s in self.corner_ids]
        if len(self.point_ids) != N_POINT_SITES:
            raise ValueError(f"8 corner and 2 sole-centre sites expected, got {len(self.point_ids)}")
        imu = require_id(model, obj.mjOBJ_SITE, robot.imu_site)
        self.imu_rot_in_trunk = _site_rot_in_body(model, imu)
        self.imu_aligned = bool(np.allclose(self.imu_rot_in_trunk, np.eye(3)))
        self._mount = np.ascontiguousarray(self.imu_rot_in_trunk)  # for pose_trunk_and_joints
        self._gyro = np.zeros(3)  # the trunk's rate this cycle [rad/s]
        self.total_mass_kg = float(model.body_subtreemass[self.trunk_id])
        nv = model.nv
        d.qpos[:] = 0.0
        d.qvel[:] = 0.0
        # views of MjData's memory, taken once (each attribute read builds a new view)
        self._qpos, self._qvel = d.qpos, d.qvel
        self._posed = PosedModel(d.site_xpos, d.xpos, d.xipos, d.cdof, d.subtree_com[self.trunk_id],
                                 d.xmat[self.trunk_id], d.qvel)  # the trunk's rows: views
        chain, subtree_mass = dof_chains(model, self.trunk_id)
        self._tree = TrunkTree(self.point_ids, np.array(slots, dtype=np.int64),
                               np.array(self.corner_bodies, dtype=np.int64), chain, subtree_mass, self.dof_adr,
                               np.zeros((len(self.corner_bodies), 2, 3, nv)), int(self.trunk_id),
                               float(1.0 / model.body_subtreemass[self.trunk_id]))  # as mj_jacSubtreeCom scales
        self._mass = d.M  # the mass matrix's lower triangle (mj_crb), CSR in MjModel's M_rowadr, M_rownnz, M_colind
        # the last two dofs arrays momentum() checked (the legs'; the same objects are taken as checked: the
        # controller's own, whose values never change)
        self._dofs_checked = CheckedOnce(self._check_dofs, slots=2)
        self._mass_layout = tuple(np.asarray(a, dtype=np.int64) for a in (model.M_rowadr, model.M_rownnz, model.M_colind))
        self.state = KinematicState(nv)

    def update(self, reading: SensorReading) -> KinematicState:
        """Pose the model from one reading and return the kinematic state in G (buffers reused)."""
        m, d, st = self.model, self.data, self.state
        # the trunk stays at the origin of G (qpos[:3] = 0): qpos[3:7] its orientation, then the joints
        pose_trunk_and_joints.unchecked(reading.imu_quat_wxyz, reading.imu_gyro_rad_s, reading.joint_pos_rad,
                                        not self.imu_aligned, self._mount, self._qpos, self.qpos_adr, self._gyro)
        alpha = self.gyro_alpha if self._gyro_started else 1.0  # the first reading starts the low-pass
        self._gyro_started = True
        levelling = self.levelling
        if levelling is not None:
            levelling.correct(self._qpos[3:7], reading.time_s)
        mujoco.mj_kinematics(m, d)
        if levelling is not None and levelling.state is Levelling.MEASURING:
            levelling.observe_corners(d.site_xpos[self.corner_ids], reading.time_s)
        mujoco.mj_comPos(m, d)  # the Jacobians need its cdof (docs/design.md, "Jacobians, boards and other pitfalls")
        # the Jacobians are the kernel's, from cdof as mj_jacSubtreeCom and mj_jacBody compute them (the same
        # arithmetic, three MuJoCo calls fewer; docs/design.md, "Cost per cycle"); qvel (the gyro low-passed,
        # then the joint velocities; qvel[:3] = 0: G moves with the trunk) is filled by the kernel too
        fill_state.unchecked(self._posed, self._tree, self._gyro, alpha, reading.joint_pos_rad, reading.joint_vel_rad_s,
                             st.jacobians, st.record)
        return st

    def foot_rotation(self, side: int) -> np.ndarray:
        """(3, 3) orientation in G of foot ``side`` (0 left, 1 right) in the last pose."""
        return self.data.xmat[self.foot_ids[side]].reshape(3, 3).copy()

    def _check_dofs(self, dofs: np.ndarray) -> None:
        if dofs.dtype != np.int64 or dofs.ndim != 1 or (dofs.size and not (0 <= dofs.min() and dofs.max() < self.model.nv)):
            raise ValueError(f"momentum: int64 dof columns in [0, {self.model.nv}) expected, got {dofs!r}")

    def momentum(self, dofs: np.ndarray) -> np.ndarray:
        """Generalised momentum M[dofs, :] qvel of the last pose [kg m^2/s]."""
        self._dofs_checked(dofs)  # the unchecked kernel reads by index: each dofs array is checked when first seen
        mujoco.mj_crb(self.model, self.data)
        out = np.empty(dofs.shape[0])
        symmetric_rows_times.unchecked(self._mass, *self._mass_layout, self._qvel, dofs, out)  # views taken once
        return out


def _site_rot_in_body(model: mujoco.MjModel, site: int) -> np.ndarray:
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, model.site_quat[site])
    return rot.reshape(3, 3)
