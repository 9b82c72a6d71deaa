"""(1d) Joint torques, passivity-based: paper eq. (6) with the sign derived in (docs/design.md, "Sign of eq. (6)").

    tau = -J_s^T f_s - D qd,   J_s = d(r_Sj - r_C)/dq at fixed trunk pose

with f_s the force the ground exerts on the robot at each corner. With sum f_j = m g e_z
the CoM-relative Jacobian yields the gravity torque of every link, the swing leg's
included. Base-orientation (roll, pitch) stabilising moments are added at the supporting
hips, split over the supporting legs in proportion to their share of the vertical load.
"""

from __future__ import annotations

import numpy as np

from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.robot.names import JOINTS, LEG

# a leg's joints from its first (names.LEG_JOINT_KINDS): 0 hip yaw, 1 hip roll, 2 hip pitch
HIP_YAW, HIP_ROLL, HIP_PITCH = 0, 1, 2
# the gains vector assemble_torques and cycle_torques read
G_BASE_KP, G_BASE_KD, G_YAW_KP, G_YAW_KD = 0, 1, 2, 3  # trunk [N m/rad, N m s/rad], hip-yaw hold [same]
N_GAINS = 4
N_CORNERS = 8
# the yaw vector assemble_torques reads: 1 where the controller drives the hip yaws (else 0: the hold),
# the trunk-yaw stiffness [N m/rad] and damping [N m s/rad], this cycle's time [s], and the trunk yaw
# reference's ramp (controller/torques/turning.py): its start time [s], duration [s], start and end [rad]
Y_DRIVE, Y_KP, Y_KD, Y_TIME, Y_T0, Y_DURATION, Y_START, Y_END = range(8)
N_YAW = 8


@kernel("f8(f8[:])")
def yaw_reference(yaw):
    """The trunk's yaw reference [rad] at ``yaw[Y_TIME]``: a cubic from ``Y_START`` to ``Y_END``
    over ``Y_DURATION`` from ``Y_T0`` (the end at once when the duration is 0)."""
    duration = yaw[Y_DURATION]
    w = min(1.0, max(0.0, (yaw[Y_TIME] - yaw[Y_T0]) / duration)) if duration > 0.0 else 1.0
    return yaw[Y_START] + (3.0 - 2.0 * w) * w * w * (yaw[Y_END] - yaw[Y_START])


def yaw_vector(drive: bool, kp_nm_rad: float, kd_nms_rad: float) -> np.ndarray:
    """The (8,) yaw vector of :func:`assemble_torques` (its reference at 0; the controller moves it)."""
    yaw = np.zeros(N_YAW)
    yaw[Y_DRIVE], yaw[Y_KP], yaw[Y_KD] = 1.0 if drive else 0.0, kp_nm_rad, kd_nms_rad
    return yaw


def torque_gains(base_kp_nm_rad: float, base_kd_nms_rad: float, yaw_kp_nm_rad: float, yaw_kd_nms_rad: float) -> np.ndarray:
    """The (4,) gains vector of :func:`assemble_torques`, read-only."""
    gains = np.empty(N_GAINS)
    gains[G_BASE_KP], gains[G_BASE_KD], gains[G_YAW_KP], gains[G_YAW_KD] = (base_kp_nm_rad, base_kd_nms_rad,
                                                                              yaw_kp_nm_rad, yaw_kd_nms_rad)
    gains.flags.writeable = False
    return gains


def check_torque_layout(joints: np.ndarray, dofs: np.ndarray, dof_adr: np.ndarray, gains: np.ndarray, nv: int) -> None:
    """Check, once, the arrays the controller hands :func:`cycle_torques`
    every cycle (the kernels check no bounds): ``joints`` indices
    into names.JOINTS, ``dofs`` their columns, ``dof_adr`` (12,) every joint's column (all
    int64, columns below ``nv``) and the (4,) float64 ``gains``."""
    n = len(JOINTS)
    for name, value, length in (("joints", joints, None), ("dofs", dofs, joints.shape[0]), ("dof_adr", dof_adr, n)):
        if value.dtype != np.int64 or value.ndim != 1 or (length is not None and value.shape[0] != length):
            raise ValueError(f"{name} must be an int64 vector of length {length}, got {value.dtype} {value.shape}")
    if joints.size and not (0 <= joints.min() and joints.max() < n):
        raise ValueError(f"joints must index the {n} joints, got {joints}")
    if dof_adr.size and not (0 <= dof_adr.min() and dof_adr.max() < nv and 0 <= dofs.min() and dofs.max() < nv):
        raise ValueError(f"Jacobian columns must be in [0, {nv}), got {dof_adr} and {dofs}")
    if gains.shape != (N_GAINS,) or gains.dtype != np.float64:
        raise ValueError(f"gains must be a float64 vector of length {N_GAINS}, got {gains.dtype} {gains.shape}")


@kernel("void(f8[:], f8[:], f8[:], f8[:], b1[:], i8, f8[:, :], i8[:], f8, f8[:], f8[:], f8[:], f8[:])", writes=("tau",))
def add_base_terms(tau, trunk_rpy, trunk_rate, fz, supporting, swing_side, com_jac, dof_adr, missing_weight_n,
                   joint_pos, joint_vel, gains, yaw):
    """Add to ``tau`` [N m] what :func:`assemble_torques` adds to eq. (6): the trunk moment, the
    swing top-up and the hip-yaw terms, from the (8,) vertical corner loads ``fz`` [N]."""
    base_kp, base_kd, yaw_kp, yaw_kd = gains[G_BASE_KP], gains[G_BASE_KD], gains[G_YAW_KP], gains[G_YAW_KD]
    drive = yaw[Y_DRIVE] != 0.0
    rate_x, rate_y = trunk_rate[0], trunk_rate[1]
    moment_z = 0.0
    if drive:  # the rates in the heading frame; the trunk's yaw moment
        cy, sy = np.cos(trunk_rpy[2]), np.sin(trunk_rpy[2])
        rate_x, rate_y = cy * trunk_rate[0] + sy * trunk_rate[1], -sy * trunk_rate[0] + cy * trunk_rate[1]
        error = trunk_rpy[2] - yaw_reference(yaw)
        error = np.arctan2(np.sin(error), np.cos(error))
        moment_z = -yaw[Y_KP] * error - yaw[Y_KD] * trunk_rate[2]
    moment_x = -base_kp * trunk_rpy[0] - base_kd * rate_x
    moment_y = -base_kp * trunk_rpy[1] - base_kd * rate_y
    load_left = load_right = 0.0  # the supporting corners' vertical load per foot [N]
    for k in range(N_CORNERS):
        if supporting[k]:
            if k < N_CORNERS // 2:
                load_left += fz[k]
            else:
                load_right += fz[k]
    total = max(load_left + load_right, 1e-9)
    for side in range(2):
        share = (load_left if side == 0 else load_right) / total
        tau[LEG * side + HIP_ROLL] -= share * moment_x
        tau[LEG * side + HIP_PITCH] -= share * moment_y
        if drive and side != swing_side:
            tau[LEG * side + HIP_YAW] -= share * moment_z
    if swing_side >= 0:
        for j in range(LEG * swing_side + HIP_ROLL, LEG * swing_side + LEG):
            tau[j] += missing_weight_n * com_jac[2, dof_adr[j]]
    if not drive:
        for j in (HIP_YAW, LEG + HIP_YAW):
            tau[j] -= yaw_kp * joint_pos[j] + yaw_kd * joint_vel[j]



@kernel("void(f8[:], f8[:], i8[:], f8[:], f8[:], f8[:], b1[:], i8, f8[:, :], i8[:], f8, f8[:], f8[:], f8[:], f8[:])",
        writes=("tau",))
def assemble_torques(tau, eq6, joints, trunk_rpy, trunk_rate, fz, supporting, swing_side, com_jac, dof_adr,
                     missing_weight_n, joint_pos, joint_vel, gains, yaw):
    """Fill the (12,) ``tau`` [N m]: eq. (6) on ``joints``, the trunk-upright moment at the
    supporting hips, the swing leg's gravity top-up, and the hip-yaw hold; ``gains`` are
    (trunk Kp [N m/rad], trunk Kd [N m s/rad], yaw Kp, yaw Kd) at the indices ``G_*``
    (:func:`torque_gains`).

    * Trunk: the moment (-Kp roll - Kd wx, -Kp pitch - Kd wy) [N m] is shared by the
      supporting legs in proportion to their vertical load; a joint torque acts on the
      trunk (the parent) with -tau, hence each hip gets -share x moment.
    * Swing leg (``swing_side`` 0 or 1, -1 in double support): eq. (6) compensates its
      gravity with the *desired* total f_zP; when the regulator asks for less than m g the
      leg sags onto the ground early, so J_C,swing^T (m g - f_zP) e_z is added to its joints
      (``missing_weight_n`` = m g - f_zP).
    * Hip yaw, ``yaw`` (:func:`yaw_vector`) at ``Y_DRIVE`` 0 (locked in the plant): a PD holding
      it at zero, should the plant not lock it. At 1 (free: turning, docs/design.md, "Turning"):
      the trunk's yaw moment -Kp (yaw - yaw_ref) - Kd w_z [N m] (yaw_ref: :func:`yaw_reference`) is shared by the supporting
      hip yaws as the roll and pitch moments are (the swing leg's hip yaw is the swing
      servo's), and the trunk rates of the roll and pitch damping are taken in the trunk's
      heading frame (G turned by the trunk's yaw), the frame the hip roll and pitch turn in.
    """
    for j in range(tau.shape[0]):
        tau[j] = 0.0
    for c in range(joints.shape[0]):
        tau[joints[c]] = eq6[c]
    add_base_terms(tau, trunk_rpy, trunk_rate, fz, supporting, swing_side, com_jac, dof_adr, missing_weight_n,
                   joint_pos, joint_vel, gains, yaw)


@kernel("void(f8[:], f8[:, :, :], f8[:, :], i8[:], i8[:], f8[:], f8)", writes=("tau",))
def eq6_into(tau, corner_minus_com_jac, corner_forces, joints, dof_adr, joint_vel, damping_nms_rad):
    """Fill the (12,) ``tau`` [N m] with eq. (6) on the joints ``joints`` (their columns
    ``dof_adr[joints]`` of the (8, 3, nv) Jacobian), -sum_j J_sj^T f_j - D qd, from the (8, 3)
    corner forces and the (12,) joint velocities; 0 on the other joints."""
    for j in range(tau.shape[0]):
        tau[j] = 0.0
    for c in range(joints.shape[0]):
        joint = joints[c]
        column = dof_adr[joint]
        acc = 0.0
        for k in range(corner_forces.shape[0]):
            for i in range(3):
                acc += corner_minus_com_jac[k, i, column] * corner_forces[k, i]
        tau[joint] = -acc - damping_nms_rad * joint_vel[joint]


@kernel("void(f8[:], f8[:, :, :], f8[:, :], i8[:], i8[:], f8[:], f8[:], f8, f8[:], f8[:], b1[:], i8, f8[:, :], f8, "
        "f8[:], f8[:])", writes=("tau",))
def cycle_torques(tau, corner_minus_com_jac, corner_forces, joints, dof_adr, joint_pos, joint_vel, damping_nms_rad,
                  trunk_rpy, trunk_rate, supporting, swing_side, com_jac, missing_weight_n, gains, yaw):
    """The controller's (1d) in one call (docs/design.md, "Cost per cycle"): :func:`eq6_into`,
    then :func:`add_base_terms` with the z column of ``corner_forces`` as the vertical loads;
    the same torques as :func:`eq6_into` followed by :func:`assemble_torques`."""
    eq6_into(tau, corner_minus_com_jac, corner_forces, joints, dof_adr, joint_vel, damping_nms_rad)
    add_base_terms(tau, trunk_rpy, trunk_rate, corner_forces[:, 2], supporting, swing_side, com_jac, dof_adr,
                   missing_weight_n, joint_pos, joint_vel, gains, yaw)
