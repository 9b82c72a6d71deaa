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
    return -np.einsum("kij,ki->j", corner_minus_com_jac, corner_forces) - damping_nms * joint_vel


def base_orientation_moment(trunk_roll_pitch: np.ndarray, trunk_rate_xy: np.ndarray,
                            kp_nm_rad: float, kd_nms_rad: float) -> np.ndarray:
    """Desired (roll, pitch) moment on the trunk driving it upright [N m]."""
    return -kp_nm_rad * trunk_roll_pitch - kd_nms_rad * trunk_rate_xy


def hip_torques_for_trunk_moment(moment_xy: np.ndarray, load_share: np.ndarray) -> np.ndarray:
    """Hip (roll, pitch) torques of (left, right) that exert ``moment_xy`` on the trunk.

    A joint torque acts on the child link with +tau and on the parent (the trunk) with
    -tau, hence the minus sign. Returns (2, 2): [side, (roll, pitch)] [N m].
    """
    return -load_share[:, None] * moment_xy[None, :]
