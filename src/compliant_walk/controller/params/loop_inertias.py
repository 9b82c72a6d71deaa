"""The inertias the loop budget designs with, from the controller's own M(q) (loop_budget.py).

Two views of one joint, both from M(q) in the plan's standing pose (:func:`stance_qpos`):

- **held** (:func:`inertia_block`): the block of M over the legs' joints, the floating base
  held. A slow motion sees it: the trunk is held by its attitude loop, so the swing leg's
  planned motion costs ``M_held qdd`` (the swing's feedforward, swing/swing_cycle.py).
- **free** (:func:`single_support_inverse_inertia`): the stance foot fixed to the ground and
  everything else free, ``M^-1 - M^-1 J^T (J M^-1 J^T)^-1 J M^-1`` with J the stance foot's
  6 x nv Jacobian. A fast loop sees it: at its crossover no other loop holds the trunk, so a
  swing hip's torque turns the trunk as well as the leg. Its joint's inertia is
  ``1 / (M_c^-1)_jj`` (TaeMu's swing hip pitch: 0.50 kg m^2 free against 1.68 held; the
  stance hip pitch, which carries the trunk's moment, 0.90).
"""

from __future__ import annotations

import mujoco
import numpy as np

from compliant_walk.robot import require_id

HIP_ROLL, HIP_PITCH = 1, 2  # in a leg's six joints (names.joints: hip yaw, hip roll, hip pitch, ...)
LEG_JOINTS = slice(1, 6)    # a leg's servoed joints, hip roll to ankle roll


def _posed(model: mujoco.MjModel, qpos: np.ndarray) -> tuple[mujoco.MjData, np.ndarray]:
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    return data, full


def joint_dofs(model: mujoco.MjModel, names) -> np.ndarray:
    """(12,) the dof of each of ``names.joints``."""
    return model.jnt_dofadr[[require_id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in names.joints]]


def inertia_block(model: mujoco.MjModel, dof_adr: np.ndarray, qpos: np.ndarray) -> np.ndarray:
    """The block of M(q) [kg m^2] of the dofs ``dof_adr`` at the configuration ``qpos`` (the base held)."""
    _, full = _posed(model, qpos)
    return full[np.ix_(dof_adr, dof_adr)].copy()


def single_support_inverse_inertia(model: mujoco.MjModel, names, qpos: np.ndarray, stance: int) -> np.ndarray:
    """(nv, nv) the inverse inertia [1/(kg m^2)] with the sole of foot ``stance`` (0 left, 1 right)
    fixed to the ground and every other dof free (module docstring)."""
    data, full = _posed(model, qpos)
    minv = np.linalg.inv(full)
    foot = require_id(model, mujoco.mjtObj.mjOBJ_BODY, names.foot_bodies[stance])
    jac_p, jac_r = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    mujoco.mj_jacBody(model, data, jac_p, jac_r, foot)
    jac = np.vstack((jac_p, jac_r))
    through = minv @ jac.T
    return minv - through @ np.linalg.solve(jac @ through, through.T)


def free_inertias(model: mujoco.MjModel, names, qpos: np.ndarray, stance: int) -> np.ndarray:
    """(12,) each joint's inertia [kg m^2] on one foot ``stance``, everything else free:
    ``1 / (M_c^-1)_jj`` (:func:`single_support_inverse_inertia`)."""
    return joint_inertias(single_support_inverse_inertia(model, names, qpos, stance), joint_dofs(model, names))


def joint_inertias(inverse_inertia: np.ndarray, dof_adr: np.ndarray) -> np.ndarray:
    """Each dof of ``dof_adr``'s inertia [kg m^2] under the (nv, nv) ``inverse_inertia``: ``1 / (M^-1)_jj``."""
    return 1.0 / np.diag(inverse_inertia)[dof_adr]


def coupled_mode(inverse_inertia: np.ndarray, gains: np.ndarray, crossovers: np.ndarray) -> tuple[float, np.ndarray]:
    """The servoed joints' strongest coupled mode: the largest eigenvalue and its unit eigenvector of
    ``N_ij = W_ij sqrt(g_i g_j) / (w_i w_j)``, with ``W`` (n, n) their block of the free inverse
    inertia [1/(kg m^2)], ``g`` (n,) each PD's gain |kp + j w kd| at the frequencies ``w`` (n,)
    [rad/s], each joint's crossover. Each joint alone crosses over there (``N_jj = 1``); a mode of
    several joints (a swing hip pitch and knee moving against each other) has a larger loop gain,
    the eigenvalue, and so crosses over higher than any of its joints (1.43 x the loop gain at TaeMu's budgeted swing gains)."""
    w = np.asarray(inverse_inertia, dtype=float)
    scale = np.sqrt(np.asarray(gains, dtype=float)) / np.asarray(crossovers, dtype=float)
    values, vectors = np.linalg.eigh(scale[:, None] * w * scale[None, :])
    return float(values[-1]), vectors[:, -1]


def stance_qpos(model: mujoco.MjModel, names, iks, step_width_m: float, com_height_m: float,
                iterations: int = 20) -> np.ndarray:
    """The configuration [qpos] of the robot standing with its soles ``step_width_m`` apart and its
    CoM ``com_height_m`` above them, trunk level, from the leg IKs ``iks`` (left, right; ``sole_angles``)."""
    data = mujoco.MjData(model)
    trunk = require_id(model, mujoco.mjtObj.mjOBJ_BODY, names.trunk_body)
    qpos_adr = [model.jnt_qposadr[require_id(model, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in names.joints]
    z, x = com_height_m, 0.0
    for _ in range(iterations):
        data.qpos[:] = model.qpos0
        data.qpos[:3], data.qpos[3:7] = (0.0, 0.0, z), (1.0, 0.0, 0.0, 0.0)
        for side, ik in enumerate(iks):
            y = 0.5 * step_width_m * (1.0 if side == 0 else -1.0)
            data.qpos[[qpos_adr[6 * side + k] for k in range(1, 6)]] = ik.sole_angles(np.array([x, y, -z]), np.eye(3))
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        x, z = float(data.subtree_com[trunk][0]), z + com_height_m - float(data.subtree_com[trunk][2])
    return data.qpos.copy()


def hip_reaction_map(model: mujoco.MjModel, names, qpos: np.ndarray) -> np.ndarray:
    """(2, 2, 2) for a swing leg ``s`` (0 left, 1 right), the stance hip's (roll, pitch) torques [N m]
    that cancel on the trunk the moment of the swing hip's (roll, pitch) torques: ``map[s] @ tau_swing``.
    A hip torque tau about its axis a turns the trunk by -tau a; the stance hip's must sum to the
    opposite (least squares over its two axes, in the trunk frame at ``qpos``). Mirrored legs give -I."""
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    joints = [require_id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in names.joints]
    trunk_rot = data.xmat[require_id(model, mujoco.mjtObj.mjOBJ_BODY, names.trunk_body)].reshape(3, 3)
    axes = [np.column_stack([trunk_rot.T @ data.xaxis[joints[6 * side + k]] for k in (HIP_ROLL, HIP_PITCH)])
            for side in (0, 1)]
    out = np.empty((2, 2, 2))
    for swing in (0, 1):
        out[swing] = -np.linalg.lstsq(axes[1 - swing], axes[swing], rcond=None)[0]
    return out
