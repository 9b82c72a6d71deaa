"""The estimator's kernel: the kinematic state from a posed model (estimation.py poses it).

:func:`fill_state` does the arithmetic after MuJoCo's ``mj_kinematics`` and ``mj_comPos``
in one call: the joint velocities into qvel, the CoM, corners and sole centres, the CoM
Jacobian as ``mj_jacSubtreeCom`` and the corner Jacobians as ``mj_jacBody`` compute them
(from ``cdof``), the CoM and corner velocities, the trunk's orientation and rate. Its
inputs are two named tuples of arrays taken once (:class:`PosedModel`, :class:`TrunkTree`)
and its small outputs one record (:data:`KINEMATIC_STATE`).
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numba
import numpy as np

from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.records import record_dtype
from compliant_walk.controller.kernels.rotations import matrix_to_rpy
from compliant_walk.robot import names

# KinematicState's (estimation.py) small arrays, one record (kernels/records.py): a kernel takes them as one argument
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
COM_JAC = 8  # in KinematicState.jacobians: the 8 corners' (corner - CoM) Jacobians, then the CoM's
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
    chain: np.ndarray         # (nb, nv) int64: each subtree body's dof chain, then -1 (:func:`dof_chains`)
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


def dof_chains(model: mujoco.MjModel, trunk: int) -> tuple[np.ndarray, np.ndarray]:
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
    ``subtree_mass``: :func:`dof_chains`) of each body's mass times the Jacobian of its CoM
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
    corner_minus_com_jac, com_jac = jacobians[:COM_JAC], jacobians[COM_JAC]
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
