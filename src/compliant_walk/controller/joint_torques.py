"""(1d) Joint torques, passivity-based: paper eq. (6) with the sign of DESIGN.md section 4.

    tau = -J_s^T f_s - D qd,   J_s = d(r_Sj - r_C)/dq at fixed trunk pose

with f_s the force the ground exerts on the robot at each corner. With sum f_j = m g e_z
the CoM-relative Jacobian yields the gravity torque of every link, the swing leg's
included. Base-orientation (roll, pitch) stabilising moments are added at the supporting
hips, split over the supporting legs in proportion to their share of the vertical load.
"""

from __future__ import annotations

import numpy as np


def eq6_torques(corner_minus_com_jac: np.ndarray, corner_forces: np.ndarray,
                joint_vel: np.ndarray, damping_nms: float) -> np.ndarray:
    """Eq. (6): (nj,) torques from (8, 3, nj) Jacobian columns and (8, 3) forces [N m]."""
    n = corner_minus_com_jac.shape[-1]
    return -(corner_forces.reshape(-1) @ corner_minus_com_jac.reshape(-1, n)) - damping_nms * joint_vel


def base_orientation_moment(trunk_roll_pitch: tuple[float, float], trunk_rate_xy: tuple[float, float],
                            kp_nm_rad: float, kd_nms_rad: float) -> tuple[float, float]:
    """Desired (roll, pitch) moment on the trunk driving it upright [N m]."""
    return (-kp_nm_rad * trunk_roll_pitch[0] - kd_nms_rad * trunk_rate_xy[0],
            -kp_nm_rad * trunk_roll_pitch[1] - kd_nms_rad * trunk_rate_xy[1])


def hip_torques_for_trunk_moment(moment_xy: tuple[float, float], load_share: float) -> tuple[float, float]:
    """(hip roll, hip pitch) torque of one supporting leg carrying ``load_share`` of the
    weight, so that the supporting legs together exert ``moment_xy`` on the trunk [N m].

    A joint torque acts on the child link with +tau and on the parent (the trunk) with
    -tau, hence the minus sign.
    """
    return -load_share * moment_xy[0], -load_share * moment_xy[1]


def swing_gravity_correction(com_jac_z_swing: np.ndarray, weight_n: float, vertical_force_n: float) -> np.ndarray:
    """Torque that tops the swing leg's gravity compensation up to the full weight [N m].

    Eq. (6) compensates the swing leg's gravity with the *desired* total force f_zP. When
    the CoM regulator asks for less than m g (the CoM sits above its target, as it does
    while the swing leg is lifted), the swing leg is under-compensated and sags onto the
    ground early. This adds J_C,swing^T (m g - f_zP) e_z for the swing leg's joints only.
    """
    return (weight_n - vertical_force_n) * com_jac_z_swing
