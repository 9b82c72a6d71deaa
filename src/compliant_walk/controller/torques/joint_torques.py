"""(1d) Joint torques, passivity-based: paper eq. (6) with the sign derived in (docs/design.md, "Sign of eq. (6)").

    tau = -J_s^T f_s - D qd,   J_s = d(r_Sj - r_C)/dq at fixed trunk pose

with f_s the force the ground exerts on the robot at each corner. With sum f_j = m g e_z
the CoM-relative Jacobian yields the gravity torque of every link, the swing leg's
included. Base-orientation (roll, pitch) stabilising moments are added at the supporting
hips, split over the supporting legs in proportion to their share of the vertical load.
"""

from __future__ import annotations

import numpy as np

from compliant_walk.controller.estimation.estimation import KINEMATIC_STATE
from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.records import new_record, record_dtype
from compliant_walk.robot.names import JOINTS, LEG

# a leg's joints from its first (names.LEG_JOINT_KINDS): 0 hip yaw, 1 hip roll, 2 hip pitch
HIP_YAW, HIP_ROLL, HIP_PITCH = 0, 1, 2
# the gains cycle_torques reads (kernels/records.py; floor_relief.trunk_gains lowers the trunk's)
GAINS = record_dtype(
    ("base_kp", "f8"),  # the trunk's roll/pitch stiffness [N m/rad]
    ("base_kd", "f8"),  # its damping [N m s/rad]
    ("yaw_kp", "f8"),   # the hip-yaw hold's stiffness [N m/rad]
    ("yaw_kd", "f8"),   # its damping [N m s/rad]
)
N_CORNERS = 8
N_JOINTS = len(JOINTS)
# what (1d) keeps of the controller's layout and gains (kernels/records.py), fixed at construction
TORQUES = record_dtype(
    ("joints", "i8", N_JOINTS),   # the joints eq. (6) drives (indices into names.JOINTS), then unused
    ("n_joints", "i8"),           # how many
    ("dof_adr", "i8", N_JOINTS),  # every joint's column in the Jacobians
    ("damping", "f8"),            # eq. (6)'s D [N m s/rad]
    ("drive_yaw", "i8"),          # 1: the controller drives the hip yaws (turning), 0: it holds them
    ("yaw_kp", "f8"),             # the trunk-yaw stiffness [N m/rad] (with drive_yaw)
    ("yaw_kd", "f8"),             # its damping [N m s/rad]
    ("relief", "f8", N_JOINTS),   # per joint, the part of D given back (+relief qd) [N m s/rad]
)


def torque_record(joints: np.ndarray, dof_adr: np.ndarray, nv: int, damping_nms_rad: float, drive_yaw: bool,
                  yaw_kp_nm_rad: float, yaw_kd_nms_rad: float, relief_nms_rad: np.ndarray | None = None) -> np.recarray:
    """The read-only :data:`TORQUES` record of :func:`cycle_torques`, its indices checked once (the
    kernels check no bounds): ``joints`` indices into names.JOINTS, ``dof_adr`` (12,) every joint's
    column (int64, below ``nv``)."""
    joints, dof_adr = np.asarray(joints), np.asarray(dof_adr)
    for name, value, length in (("joints", joints, None), ("dof_adr", dof_adr, N_JOINTS)):
        if value.dtype != np.int64 or value.ndim != 1 or (length is not None and value.shape[0] != length):
            raise ValueError(f"{name} must be an int64 vector of length {length}, got {value.dtype} {value.shape}")
    if joints.size > N_JOINTS or (joints.size and not (0 <= joints.min() and joints.max() < N_JOINTS)):
        raise ValueError(f"joints must index the {N_JOINTS} joints, got {joints}")
    if not (0 <= dof_adr.min() and dof_adr.max() < nv):
        raise ValueError(f"Jacobian columns must be in [0, {nv}), got {dof_adr}")
    record = new_record(TORQUES)
    r = record[0]
    r.joints[:joints.size], r.n_joints, r.dof_adr, r.damping = joints, joints.size, dof_adr, damping_nms_rad
    r.drive_yaw, r.yaw_kp, r.yaw_kd = 1 if drive_yaw else 0, yaw_kp_nm_rad, yaw_kd_nms_rad
    if relief_nms_rad is not None:  # controller/params/loop_budget.py: the light joints' D within the loop budget
        r.relief = relief_nms_rad
    record.flags.writeable = False
    return record


def torque_gains(base_kp_nm_rad: float, base_kd_nms_rad: float, yaw_kp_nm_rad: float, yaw_kd_nms_rad: float) -> np.recarray:
    """The :data:`GAINS` record of :func:`cycle_torques`, read-only."""
    gains = new_record(GAINS)
    g = gains[0]
    g.base_kp, g.base_kd, g.yaw_kp, g.yaw_kd = base_kp_nm_rad, base_kd_nms_rad, yaw_kp_nm_rad, yaw_kd_nms_rad
    gains.flags.writeable = False
    return gains


_RECORDS = {"torques": TORQUES, "kinematics": KINEMATIC_STATE, "gains": GAINS}


@kernel("void(f8[:], torques, gains, kinematics, f8[:, :], f8[:], b1[:], i8, f8, f8)", writes=("tau",),
        records=_RECORDS)
def add_base_terms(tau, torques, gains, kinematics, com_jac, fz, supporting, swing_side, missing_weight_n, yaw_ref):
    """Add to ``tau`` [N m] what :func:`cycle_torques` adds to eq. (6): the trunk moment, the
    swing top-up and the hip-yaw terms, from the (8,) vertical corner loads ``fz`` [N]."""
    c, k, g = torques[0], kinematics[0], gains[0]
    trunk_rpy, trunk_rate, joint_pos, joint_vel, dof_adr = k.trunk_rpy, k.trunk_rate, k.joint_pos, k.joint_vel, c.dof_adr
    base_kp, base_kd, yaw_kp, yaw_kd = g.base_kp, g.base_kd, g.yaw_kp, g.yaw_kd
    drive = c.drive_yaw != 0
    rate_x, rate_y = trunk_rate[0], trunk_rate[1]
    moment_z = 0.0
    if drive:  # the rates in the heading frame; the trunk's yaw moment
        cy, sy = np.cos(trunk_rpy[2]), np.sin(trunk_rpy[2])
        rate_x, rate_y = cy * trunk_rate[0] + sy * trunk_rate[1], -sy * trunk_rate[0] + cy * trunk_rate[1]
        error = trunk_rpy[2] - yaw_ref
        error = np.arctan2(np.sin(error), np.cos(error))
        moment_z = -c.yaw_kp * error - c.yaw_kd * trunk_rate[2]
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



@kernel("void(f8[:], f8[:, :], i8[:], i8, f8)", writes=("tau",))
def add_top_up(tau, com_jac, dof_adr, side, missing_weight_n):
    """Add the swing top-up of :func:`add_base_terms`, J_C,leg^T ``missing_weight_n`` e_z [N m], to
    the five active joints of the leg ``side`` (0 left, 1 right): a leg leaving in double support
    gets its share of it as its load ramps out (contact_schedule.leaving_top_up), so the top-up
    does not step in at lift-off."""
    for j in range(LEG * side + HIP_ROLL, LEG * side + LEG):
        tau[j] += missing_weight_n * com_jac[2, dof_adr[j]]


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


@kernel("void(f8[:], torques, gains, kinematics, f8[:, :, :], f8[:, :], b1[:], i8, f8, f8)", writes=("tau",),
        records=_RECORDS)
def cycle_torques(tau, torques, gains, kinematics, jacobians, corner_forces, supporting, swing_side, missing_weight_n,
                  yaw_ref):
    """Fill the (12,) ``tau`` [N m], the controller's (1d) in one call (docs/design.md, "Cost per
    cycle"): eq. (6) on ``torques.joints`` (:func:`eq6_into`, with the Jacobians ``jacobians``
    (9, 3, nv) of KinematicState: the corners' CoM-relative ones, then the CoM's), then
    :func:`add_base_terms` with the z column of the (8, 3) ``corner_forces`` [N] as the vertical loads.
    ``gains`` the trunk's and the hip-yaw hold's PD (:data:`GAINS`, :func:`torque_gains`); ``kinematics``
    the estimator's record (trunk attitude and rate, joint readings).

    * Trunk: the moment (-Kp roll - Kd wx, -Kp pitch - Kd wy) [N m] is shared by the
      supporting legs in proportion to their vertical load; a joint torque acts on the
      trunk (the parent) with -tau, hence each hip gets -share x moment.
    * Swing leg (``swing_side`` 0 or 1, -1 in double support): eq. (6) compensates its
      gravity with the *desired* total f_zP; when the regulator asks for less than m g the
      leg sags onto the ground early, so J_C,swing^T (m g - f_zP) e_z is added to its joints
      (``missing_weight_n`` = m g - f_zP).
    * Hip yaw, ``drive_yaw`` 0 (locked in the plant): a PD holding it at zero, should the plant not
      lock it. At 1 (free: turning, docs/design.md, "Turning"): the trunk's yaw moment
      -Kp (yaw - ``yaw_ref``) - Kd w_z [N m] (``yaw_ref`` [rad]: turning.TrunkYawReference) is shared by the
      supporting hip yaws as the roll and pitch moments are (the swing leg's hip yaw is the swing
      servo's), and the trunk rates of the roll and pitch damping are taken in the trunk's
      heading frame (G turned by the trunk's yaw), the frame the hip roll and pitch turn in.
    """
    c = torques[0]
    eq6_into(tau, jacobians[:N_CORNERS], corner_forces, c.joints[:c.n_joints], c.dof_adr, kinematics[0].joint_vel,
             c.damping)
    for j in range(N_JOINTS):
        if c.relief[j] != 0.0:
            tau[j] += c.relief[j] * kinematics[0].joint_vel[j]
    add_base_terms(tau, torques, gains, kinematics, jacobians[N_CORNERS], corner_forces[:, 2], supporting, swing_side,
                   missing_weight_n, yaw_ref)
