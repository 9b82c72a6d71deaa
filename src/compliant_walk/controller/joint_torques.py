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

LEG = 6  # joints per leg in names.JOINTS; index 0 of each leg is the hip yaw, 1 hip roll, 2 hip pitch


@kernel("f8[:](f8[:, :, :], f8[:, :], i8[:], i8[:], f8[:], f8)")
def eq6_torques(corner_minus_com_jac, corner_forces, dofs, joints, joint_vel, damping_nms):
    """Eq. (6) for the joints ``joints`` (their columns ``dofs`` of the (8, 3, nv) Jacobian):
    -sum_j J_sj^T f_j - D qd [N m], from the (8, 3) corner forces and the (12,) joint velocities."""
    tau = np.empty(dofs.shape[0])
    for c in range(dofs.shape[0]):
        acc = 0.0
        for k in range(corner_forces.shape[0]):
            for i in range(3):
                acc += corner_minus_com_jac[k, i, dofs[c]] * corner_forces[k, i]
        tau[c] = -acc - damping_nms * joint_vel[joints[c]]
    return tau


@kernel("void(f8[:], f8[:], i8[:], f8[:], f8[:], f8[:], b1[:], i8, f8[:, :], i8[:], f8, f8[:], f8[:], f8[:])", writes=("tau",))
def assemble_torques(tau, eq6, joints, trunk_rpy, trunk_rate, fz, supporting, swing_side, com_jac, dof_adr,
                     missing_weight_n, joint_pos, joint_vel, gains):
    """Fill the (12,) ``tau`` [N m]: eq. (6) on ``joints``, the trunk-upright moment at the
    supporting hips, the swing leg's gravity top-up, and the hip-yaw hold; ``gains`` are
    (trunk Kp [N m/rad], trunk Kd [N m s/rad], yaw Kp, yaw Kd).

    * Trunk: the moment (-Kp roll - Kd wx, -Kp pitch - Kd wy) [N m] is shared by the
      supporting legs in proportion to their vertical load; a joint torque acts on the
      trunk (the parent) with -tau, hence each hip gets -share x moment.
    * Swing leg (``swing_side`` 0 or 1, -1 in double support): eq. (6) compensates its
      gravity with the *desired* total f_zP; when the regulator asks for less than m g the
      leg sags onto the ground early, so J_C,swing^T (m g - f_zP) e_z is added to its joints
      (``missing_weight_n`` = m g - f_zP).
    * Hip yaw (locked in the plant): a PD holding it at zero, should the plant not lock it.
    """
    base_kp, base_kd, yaw_kp, yaw_kd = gains[0], gains[1], gains[2], gains[3]
    for j in range(tau.shape[0]):
        tau[j] = 0.0
    for c in range(joints.shape[0]):
        tau[joints[c]] = eq6[c]
    moment_x = -base_kp * trunk_rpy[0] - base_kd * trunk_rate[0]
    moment_y = -base_kp * trunk_rpy[1] - base_kd * trunk_rate[1]
    load = np.zeros(2)
    for k in range(8):
        if supporting[k]:
            load[k // 4] += fz[k]
    total = max(load[0] + load[1], 1e-9)
    for side in range(2):
        share = load[side] / total
        tau[LEG * side + 1] -= share * moment_x
        tau[LEG * side + 2] -= share * moment_y
    if swing_side >= 0:
        for j in range(LEG * swing_side + 1, LEG * swing_side + LEG):
            tau[j] += missing_weight_n * com_jac[2, dof_adr[j]]
    for j in (0, LEG):
        tau[j] -= yaw_kp * joint_pos[j] + yaw_kd * joint_vel[j]

