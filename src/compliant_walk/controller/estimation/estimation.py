"""State estimation from the robot's own sensors: kinematics, CoM, contact Jacobians.

The estimator owns a private MjData of the controller's model (never the plant's). Each
cycle it poses that model from the encoders and the IMU, with the trunk at the origin of a
gravity-aligned frame G (axes of the IMU's reference frame, z up). The support frame S of
the paper (docs/design.md, "S, the support frame") is G translated to the centre of the supporting corners
(the controller's Diagnostics derive S-frame values from G when they are read).

The arithmetic after MuJoCo's kinematics is one kernel, :func:`fill_state`.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numba
import numpy as np

from compliant_walk.controller.estimation.imu_mount import pose_trunk_and_joints
from compliant_walk.controller.interface.types import SensorReading
from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.linalg import symmetric_rows_times
from compliant_walk.controller.kernels.records import new_record, record_dtype
from compliant_walk.controller.kernels.rotations import matrix_to_rpy
from compliant_walk.robot import names, require_id
from compliant_walk.robot.robot_names import TAEMU_NAMES, RobotNames

# KinematicState's small arrays, one record (kernels/records.py): a kernel takes them as one argument
KINEMATIC_STATE = record_dtype(
    ("com", "f8", 3),                    # CoM in G [m]
    ("corners", "f8", (8, 3)),           # sole corners in G [m], order names.CORNER_SITES
    ("corners_from_com", "f8", (8, 3)),  # corners minus CoM [m]
    ("sole_centres", "f8", (2, 3)),      # left, right sole centres in G [m]
    ("trunk_rot", "f8", (3, 3)),         # trunk orientation in G (from the IMU)
    ("corner_vel", "f8", (8, 3)),        # corner velocities in G, trunk at rest in G [m/s]
    ("com_vel", "f8", 3),                # CoM velocity in G, trunk at rest in G [m/s]
    ("trunk_rpy", "f8", 3),              # roll, pitch, yaw [rad]
    ("trunk_rate", "f8", 3),             # trunk angular velocity in G [rad/s]
    ("joint_pos", "f8", len(names.JOINTS)),  # the reading's joint angles [rad], order names.JOINTS
    ("joint_vel", "f8", len(names.JOINTS)),  # its joint velocities [rad/s]
)
N_POINT_SITES = 10  # the estimator's point sites: the 8 corners, then the 2 sole centres
_COM_JAC = 8  # in KinematicState.jacobians: the 8 corners' (corner - CoM) Jacobians, then the CoM's
_JAC_P, _JAC_R = 0, 1  # per body in the body Jacobians: translational, rotational (3, nv) each


class PosedModel(NamedTuple):
    """The arrays of the estimator's MjData that :func:`fill_state` reads (views taken once), and
    ``qvel``, which it fills."""

    site_xpos: np.ndarray    # (nsite, 3) [m]
    xpos: np.ndarray         # (nbody, 3) body frames [m]
    xipos: np.ndarray        # (nbody, 3) body CoMs [m]
    cdof: np.ndarray         # (nv, 6) the dofs' motion axes (mj_comPos)
    subtree_com: np.ndarray  # (3,) the trunk's subtree CoM [m]
    trunk_xmat: np.ndarray   # (9,) the trunk's orientation, row-major
    qvel: np.ndarray         # (nv,) the low-passed gyro at 3:6 and the joint velocities [rad/s]


class TrunkTree(NamedTuple):
    """What :func:`fill_state` knows of the model: fixed at construction (``body_jac`` its scratch)."""

    points: np.ndarray        # (10,) int64: the 8 corner and 2 sole-centre sites
    corner_slots: np.ndarray  # (8,) int64: each corner's slot in ``slot_bodies``
    slot_bodies: np.ndarray   # (n,) int64: the bodies that carry corners
    chain: np.ndarray         # (nb, nv) int64: each subtree body's dof chain, then -1 (:func:`_dof_chains`)
    subtree_mass: np.ndarray  # (nb,) their masses [kg]
    dof_adr: np.ndarray       # (12,) int64: each joint's column in qvel
    body_jac: np.ndarray      # (n, 2, 3, nv) scratch: each slot body's translational and rotational Jacobian
    trunk: int                # the trunk's body id
    inverse_mass: float       # 1 / the subtree's mass [1/kg]


_F8_1, _F8_2, _I8_1, _I8_2 = (numba.types.Array(t, n, "A") for t, n in ((numba.float64, 1), (numba.float64, 2),
                                                                        (numba.int64, 1), (numba.int64, 2)))
POSED_MODEL = numba.types.NamedTuple((_F8_2, _F8_2, _F8_2, _F8_2, _F8_1, _F8_1, _F8_1), PosedModel)
TRUNK_TREE = numba.types.NamedTuple((_I8_1, _I8_1, _I8_1, _I8_2, _F8_1, _I8_1, numba.types.Array(numba.float64, 4, "A"),
                                     numba.int64, numba.float64), TrunkTree)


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
        self.jacobians = np.zeros((_COM_JAC + 1, 3, nv))       # the buffer behind the two Jacobians below
        self.corner_minus_com_jac = self.jacobians[:_COM_JAC]  # (8, 3, nv) d(r_corner - r_C)/dqvel
        self.com_jac = self.jacobians[_COM_JAC]                # (3, nv) d r_C / dqvel


class KinematicEstimator:
    """Poses the controller's own model from a :class:`SensorReading`."""

    def __init__(self, model: mujoco.MjModel, gyro_alpha: float = 1.0, robot: RobotNames = TAEMU_NAMES):
        """``gyro_alpha``: the per-cycle gain of a first-order low-pass on the gyro (1: none);
        the filtered rate is what every velocity of the state sees (CoM and corner
        velocities, the trunk rate, the swing leg's momentum). ``robot``: the names in ``model``."""
        self.model = model
        self.gyro_alpha = gyro_alpha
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
        chain, subtree_mass = _dof_chains(model, self.trunk_id)
        self._tree = TrunkTree(self.point_ids, np.array(slots, dtype=np.int64),
                               np.array(self.corner_bodies, dtype=np.int64), chain, subtree_mass, self.dof_adr,
                               np.zeros((len(self.corner_bodies), 2, 3, nv)), int(self.trunk_id),
                               float(1.0 / model.body_subtreemass[self.trunk_id]))  # as mj_jacSubtreeCom scales
        self._mass = d.M  # the mass matrix's lower triangle (mj_crb), CSR in MjModel's M_rowadr, M_rownnz, M_colind
        # the last two dofs arrays momentum() checked (the legs'; the same objects are taken as checked: the
        # controller's own, whose values never change)
        self._dofs_seen: tuple[np.ndarray | None, np.ndarray | None] = (None, None)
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
        mujoco.mj_kinematics(m, d)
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

    def momentum(self, dofs: np.ndarray) -> np.ndarray:
        """Generalised momentum M[dofs, :] qvel of the last pose [kg m^2/s]."""
        seen = self._dofs_seen  # the unchecked kernel reads by index: each dofs array is checked when first seen
        if dofs is not seen[0] and dofs is not seen[1]:
            if dofs.dtype != np.int64 or dofs.ndim != 1 or (dofs.size and not (0 <= dofs.min() and dofs.max() < self.model.nv)):
                raise ValueError(f"momentum: int64 dof columns in [0, {self.model.nv}) expected, got {dofs!r}")
            self._dofs_seen = (seen[1], dofs)
        mujoco.mj_crb(self.model, self.data)
        out = np.empty(dofs.shape[0])
        symmetric_rows_times.unchecked(self._mass, *self._mass_layout, self._qvel, dofs, out)  # views taken once
        return out


def _dof_chains(model: mujoco.MjModel, trunk: int) -> tuple[np.ndarray, np.ndarray]:
    """For the bodies of the trunk's subtree (trunk first; MuJoCo numbers a subtree's bodies
    consecutively): (n, nv) the dofs that move each body (its dof ancestor chain, as mj_jac
    walks it), then -1, and (n,) their masses [kg]. Every such body's root must be the trunk."""
    bodies = [trunk]
    for b in range(trunk + 1, model.nbody):
        if model.body_parentid[b] < trunk:
            break
        bodies.append(b)
    chain = np.full((len(bodies), model.nv), -1, dtype=np.int64)
    for row, b in enumerate(bodies):
        if model.body_rootid[b] != trunk:
            raise ValueError(f"body {b} is not in the trunk's tree (its root is body {model.body_rootid[b]})")
        while b and not model.body_dofnum[b]:  # a body without dofs moves with its parent
            b = model.body_parentid[b]
        i, n = (model.body_dofadr[b] + model.body_dofnum[b] - 1 if b else -1), 0
        while i >= 0:
            chain[row, n], n = i, n + 1
            i = model.dof_parentid[i]
    return chain, model.body_mass[bodies].copy()


@kernel("UniTuple(f8, 3)(f8[:, :], i8, f8, f8, f8)")
def jacobian_column(cdof, dof, ox, oy, oz):
    """Column ``dof`` of the translational Jacobian of a point at offset (ox, oy, oz) [m] from its
    tree's CoM, on a body the dof moves, as mj_jac computes it: cdof_lin + cdof_ang x offset."""
    return (cdof[dof, 3] + (cdof[dof, 1] * oz - cdof[dof, 2] * oy),
            cdof[dof, 4] + (cdof[dof, 2] * ox - cdof[dof, 0] * oz),
            cdof[dof, 5] + (cdof[dof, 0] * oy - cdof[dof, 1] * ox))


def _site_rot_in_body(model: mujoco.MjModel, site: int) -> np.ndarray:
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, model.site_quat[site])
    return rot.reshape(3, 3)


@kernel("void(posed, tree, f8[:], f8, f8[:], f8[:], f8[:, :, :], state)", writes=("posed", "tree", "jacobians", "state"),
        records={"posed": POSED_MODEL, "tree": TRUNK_TREE, "state": KINEMATIC_STATE})
def fill_state(posed, tree, gyro, gyro_alpha, joint_pos, joint_vel, jacobians, state):
    """The kinematic state from a posed model (a kernel; fills ``jacobians``, the corners' and the
    CoM's of :class:`KinematicState`, and its small arrays, the record ``state``).
    First the velocities: qvel[3:6] += ``gyro_alpha`` (``gyro`` - qvel[3:6]) (the trunk's rate
    [rad/s], low-passed; qvel holds the filter's state), ``joint_vel`` [rad/s] into qvel at
    ``tree.dof_adr``; ``posed``: :class:`PosedModel`, ``tree``: :class:`TrunkTree`. The joint
    readings ``joint_pos`` [rad] and ``joint_vel`` are copied into ``state`` too.

    The CoM Jacobian is mj_jacSubtreeCom's: sum over the trunk's subtree (``chain``,
    ``subtree_mass``: :func:`_dof_chains`) of each body's mass times the Jacobian of its CoM
    ``xipos``, times ``inverse_mass`` (1 / the subtree's mass). Each corner body's
    translational and rotational Jacobians (into ``body_jac``) are mj_jacBody's. A corner p
    on body b moves with v_p = v_b + w_b x (p - x_b), so its Jacobian is
    J_p = Jp_b - [p - x_b]x Jr_b.
    """
    site_xpos, xpos, xipos, cdof = posed.site_xpos, posed.xpos, posed.xipos, posed.cdof
    subtree_com, trunk_xmat, qvel = posed.subtree_com, posed.trunk_xmat, posed.qvel
    chain, subtree_mass, trunk, inverse_mass = tree.chain, tree.subtree_mass, tree.trunk, tree.inverse_mass
    points, corner_slots, slot_bodies, body_jac, dof_adr = (tree.points, tree.corner_slots, tree.slot_bodies,
                                                            tree.body_jac, tree.dof_adr)
    nv = qvel.shape[0]
    corner_minus_com_jac, com_jac = jacobians[:_COM_JAC], jacobians[_COM_JAC]
    for i in range(3):  # qvel[3:6] keeps the low-passed rate from cycle to cycle (nothing else writes it)
        qvel[3 + i] += gyro_alpha * (gyro[i] - qvel[3 + i])
    for j in range(joint_vel.shape[0]):
        qvel[dof_adr[j]] = joint_vel[j]
    s = state[0]
    for j in range(s.joint_pos.shape[0]):
        s.joint_pos[j], s.joint_vel[j] = joint_pos[j], joint_vel[j]
    com, com_vel, corners, from_com = s.com, s.com_vel, s.corners, s.corners_from_com
    sole_centres, trunk_rot, corner_vel, trunk_rpy, trunk_rate = (s.sole_centres, s.trunk_rot, s.corner_vel,
                                                                  s.trunk_rpy, s.trunk_rate)
    for i in range(3):
        com[i] = subtree_com[i]
        for j in range(3):
            trunk_rot[i, j] = trunk_xmat[3 * i + j]
    for k in range(8):
        for i in range(3):
            corners[k, i] = site_xpos[points[k], i]
            from_com[k, i] = corners[k, i] - com[i]
    for f in range(2):
        for i in range(3):
            sole_centres[f, i] = site_xpos[points[8 + f], i]
    for i in range(3):
        for c in range(nv):
            com_jac[i, c] = 0.0
    for row in range(chain.shape[0]):  # mj_jacSubtreeCom: the bodies' CoM Jacobians, mass-weighted
        body, mass = trunk + row, subtree_mass[row]
        ox, oy, oz = xipos[body, 0] - subtree_com[0], xipos[body, 1] - subtree_com[1], xipos[body, 2] - subtree_com[2]
        for n in range(nv):
            c = chain[row, n]
            if c < 0:
                break
            jx, jy, jz = jacobian_column(cdof, c, ox, oy, oz)
            com_jac[0, c] += jx * mass
            com_jac[1, c] += jy * mass
            com_jac[2, c] += jz * mass
    for i in range(3):
        v = 0.0
        for c in range(nv):
            com_jac[i, c] *= inverse_mass
            v += com_jac[i, c] * qvel[c]
        com_vel[i] = v
    for slot in range(body_jac.shape[0]):  # mj_jacBody (the other columns stay 0)
        body = slot_bodies[slot]
        ox, oy, oz = xpos[body, 0] - subtree_com[0], xpos[body, 1] - subtree_com[1], xpos[body, 2] - subtree_com[2]
        for n in range(nv):
            c = chain[body - trunk, n]
            if c < 0:
                break
            jx, jy, jz = jacobian_column(cdof, c, ox, oy, oz)
            body_jac[slot, _JAC_P, 0, c], body_jac[slot, _JAC_P, 1, c], body_jac[slot, _JAC_P, 2, c] = jx, jy, jz
            for i in range(3):
                body_jac[slot, _JAC_R, i, c] = cdof[c, i]
    for k in range(8):
        b = corner_slots[k]   # the corner's body slot
        body = slot_bodies[b]
        rx = corners[k, 0] - xpos[body, 0]
        ry = corners[k, 1] - xpos[body, 1]
        rz = corners[k, 2] - xpos[body, 2]
        vx = vy = vz = 0.0
        for c in range(nv):
            wx, wy, wz = body_jac[b, _JAC_R, 0, c], body_jac[b, _JAC_R, 1, c], body_jac[b, _JAC_R, 2, c]
            jx = body_jac[b, _JAC_P, 0, c] + wy * rz - wz * ry
            jy = body_jac[b, _JAC_P, 1, c] + wz * rx - wx * rz
            jz = body_jac[b, _JAC_P, 2, c] + wx * ry - wy * rx
            vx += jx * qvel[c]
            vy += jy * qvel[c]
            vz += jz * qvel[c]
            corner_minus_com_jac[k, 0, c] = jx - com_jac[0, c]
            corner_minus_com_jac[k, 1, c] = jy - com_jac[1, c]
            corner_minus_com_jac[k, 2, c] = jz - com_jac[2, c]
        corner_vel[k, 0], corner_vel[k, 1], corner_vel[k, 2] = vx, vy, vz
    trunk_rpy[0], trunk_rpy[1], trunk_rpy[2] = matrix_to_rpy(trunk_rot)  # R = Rz Ry Rx
    for i in range(3):
        trunk_rate[i] = trunk_rot[i, 0] * qvel[3] + trunk_rot[i, 1] * qvel[4] + trunk_rot[i, 2] * qvel[5]
