"""One cycle of the swing leg's (2a)-(2c) as a single kernel.

The same arithmetic as calling, in turn, the trajectory (``swing_reference``), the anchor's
low-pass (``low_pass``), the IK (``sole_ik_in_g``), the desired joint rates by difference
and the servo (``servo_torque``) with its lift-off ramp, in one compiled call instead of a
dozen numpy and dispatch calls: 9 us a swing cycle before, 3-4 us after (measured in the
dynamic gait, whose median cycle is a swing cycle). Its inputs are packed into a few
arrays, since numba's dispatch costs about 0.1 us per argument.
"""

from __future__ import annotations

from compliant_walk.controller.estimation.estimation import STATE_CORNER_VEL, STATE_ROT, STATE_RPY, STATE_SOLES
from compliant_walk.controller.kernels.cubic import cubic_blend
from compliant_walk.controller.kernels.filters import low_pass
from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.swing.joint_servo import N_JOINTS, servo_torque
from compliant_walk.controller.swing.retarget import N_PATH_ROWS, add_shift
from compliant_walk.controller.swing.swing_ik import sole_ik_in_g, sole_ik_in_g_yaw
from compliant_walk.controller.swing.swing_trajectory import N_SW_ROWS, SW_POS, SW_RPY, swing_reference

# the parameter vector: the swing's duration [s], lift [m] and horizontal fraction; the
# anchor's low-pass gain; the leg's thigh, shank and reach [m]; the control period [s]; the
# servo's softening (phase, hip/knee and ankle scales) and ramp-in time [s]; 1 where the
# anchor's filter predicts with the stance sole's velocity (the dynamic gait), 0 where not; 1 where the
# hip yaw is driven (turning), the sole's yaw in G at lift-off and at the foothold [rad] and the hip-yaw
# servo's Kp [N m/rad] and Kd [N m s/rad]; a climb's clearance [m] (swing_trajectory.py; 0: no climbs); the two
# times [s after lift-off] of a mid-swing retarget's shift (controller/swing/retarget.py)
(P_DURATION, P_LIFT, P_HORIZONTAL, P_ALPHA, P_THIGH, P_SHANK, P_REACH, P_PERIOD, P_SOFTEN_FROM, P_LEG_SCALE,
 P_ANKLE_SCALE, P_RAMP_IN, P_PREDICT, P_DRIVE_YAW, P_YAW_START, P_YAW_GOAL, P_YAW_KP, P_YAW_KD, P_CLIMB,
 P_SHIFT_TIMES) = range(20)
N_PARAMS = 21  # P_SHIFT_TIMES takes two
# the (3,) hip-yaw buffer: last cycle's target [rad], this cycle's rate [rad/s], its PD [N m]
Y_PREV, Y_RATE, Y_PD = 0, 1, 2
CORNERS_PER_FOOT = 4
# rows of the (6, 3) path: the sole's start and goal from the stance sole [m], its lift-off (roll, pitch, 0) [rad],
# then a retarget's shift (rows retarget.PATH_SHIFT*)
PATH_START, PATH_GOAL, PATH_ROLL_PITCH = 0, 1, 2
# rows of the (2, 3) leg geometry: the hip in the trunk frame, the sole centre in the foot frame [m]
GEO_HIP, GEO_SOLE = 0, 1
# rows of the (4, 5) joint buffer: last cycle's targets [rad], this cycle's targets [rad], rates [rad/s], PD [N m]
J_PREV, J_DES, J_RATE, J_PD = 0, 1, 2, 3
N_JOINT_ROWS = 4
# SwingLeg keeps all of the above in one buffer (the kernel then takes one argument for them), as named views:
# the parameters, the path, the anchor, the joint buffer, the servo gains (2, 5), the (2a) reference
# (swing_trajectory.SW_*), the hip-yaw buffer and the two legs' geometries (left, right); their offsets, sizes
_SIZES = (N_PARAMS, N_PATH_ROWS * 3, 3, N_JOINT_ROWS * N_JOINTS, 2 * N_JOINTS, N_SW_ROWS * 3, 3, 2 * 2 * 3)
B_PARAMS, B_PATH, B_ANCHOR, B_JOINTS, B_GAINS, B_REF, B_YAW, B_GEOMETRY, N_BUFFER = (
    sum(_SIZES[:k]) for k in range(len(_SIZES) + 1))


def buffer_views(buffer):
    """The named views of a (N_BUFFER,) swing buffer: params, path, anchor, joints, gains, ref, yaw_joint, and
    the (2, 2, 3) geometries of both legs (the kernel below takes the same views)."""
    return (buffer[B_PARAMS:B_PATH], buffer[B_PATH:B_ANCHOR].reshape((N_PATH_ROWS, 3)), buffer[B_ANCHOR:B_JOINTS],
            buffer[B_JOINTS:B_GAINS].reshape((N_JOINT_ROWS, N_JOINTS)), buffer[B_GAINS:B_REF].reshape((2, N_JOINTS)),
            buffer[B_REF:B_YAW].reshape((N_SW_ROWS, 3)), buffer[B_YAW:B_GEOMETRY],
            buffer[B_GEOMETRY:N_BUFFER].reshape((2, 2, 3)))


@kernel("void(f8, f8[::1], f8[::1], i8, i8, b1, f8[:], f8[:], i8, f8[:])", writes=("buffer", "tau"))
def swing_cycle(elapsed_s, buffer, vectors, stance, side, has_prev, q, qd, first_joint, tau):
    """The swing PD (row ``J_PD`` of ``joints``) [N m], added to ``tau`` (12,) at
    ``first_joint``, ``elapsed_s`` [s] after lift-off. ``ref`` (3, 3) receives the sole
    reference in G, ``anchor`` the low-passed stance sole [m]; ``has_prev``: whether row
    ``J_PREV`` holds last cycle's targets (else the desired rates are zero); ``gains``
    (2, 5): Kp [N m/rad], Kd [N m s/rad]. With ``P_PREDICT`` set, the anchor's filter is
    complementary: it moves with the ``stance`` foot's corner velocity (``corner_vel`` (8, 3)
    in G [m/s], from the joint rates) and is pulled to the measured sole by the low-pass,
    so it has the low-pass's noise rejection without its lag (v tau: 2.5 cm at 0.5 m/s
    and 0.05 s). With ``P_DRIVE_YAW`` set the sole's yaw goes from ``P_YAW_START`` to
    ``P_YAW_GOAL`` with the horizontal motion, the hip yaw (joint ``first_joint`` - 1) comes
    from the IK and gets its own PD (``yaw_joint``, rows ``Y_*``), ramped in and softened as
    the hip's; without it the sole's yaw follows ``trunk_yaw`` [rad] and the hip yaw is left
    to the hold of joint_torques.py. ``buffer``: SwingLeg's (N_BUFFER,) buffer (:func:`buffer_views`; the
    geometry of leg ``side``); ``vectors``: the buffer of ``KinematicState``, whence the stance sole, the
    corner velocities, the trunk's rotation and yaw (one argument for four)."""
    params, path, anchor = buffer[B_PARAMS:B_PATH], buffer[B_PATH:B_ANCHOR].reshape((N_PATH_ROWS, 3)), buffer[B_ANCHOR:B_JOINTS]
    joints, gains = buffer[B_JOINTS:B_GAINS].reshape((N_JOINT_ROWS, N_JOINTS)), buffer[B_GAINS:B_REF].reshape((2, N_JOINTS))
    ref, yaw_joint = buffer[B_REF:B_YAW].reshape((N_SW_ROWS, 3)), buffer[B_YAW:B_GEOMETRY]
    geometry = buffer[B_GEOMETRY + 6 * side:B_GEOMETRY + 6 * side + 6].reshape((2, 3))
    stance_sole = vectors[STATE_SOLES + 3 * stance:STATE_SOLES + 3 * stance + 3]
    corner_vel = vectors[STATE_CORNER_VEL:STATE_CORNER_VEL + 24].reshape((8, 3))
    trunk_rot = vectors[STATE_ROT:STATE_ROT + 9].reshape((3, 3))
    trunk_yaw = vectors[STATE_RPY + 2]
    duration = params[P_DURATION]
    swing_reference(elapsed_s, duration, path[PATH_START], path[PATH_GOAL], params[P_LIFT], params[P_HORIZONTAL],
                    path[PATH_ROLL_PITCH, :2], params[P_CLIMB], ref)
    add_shift(elapsed_s, path, params[P_SHIFT_TIMES:P_SHIFT_TIMES + 2], ref)
    if params[P_PREDICT] != 0.0:
        dt = params[P_PERIOD]
        for i in range(3):
            v = 0.0
            for k in range(CORNERS_PER_FOOT * stance, CORNERS_PER_FOOT * (stance + 1)):
                v += corner_vel[k, i]
            anchor[i] += dt * v / CORNERS_PER_FOOT
    low_pass(anchor, stance_sole, params[P_ALPHA])
    for i in range(3):
        ref[SW_POS, i] += anchor[i]
    drive_yaw = params[P_DRIVE_YAW] != 0.0
    hip_yaw = 0.0
    if drive_yaw:
        h, _, _ = cubic_blend(elapsed_s, params[P_HORIZONTAL] * duration)
        ref[SW_RPY, 2] = params[P_YAW_START] + h * (params[P_YAW_GOAL] - params[P_YAW_START])
        hip_yaw = sole_ik_in_g_yaw(ref[SW_POS], ref[SW_RPY], trunk_rot, geometry[GEO_HIP], geometry[GEO_SOLE],
                                   params[P_THIGH], params[P_SHANK], params[P_REACH], joints[J_DES])
    else:
        ref[SW_RPY, 2] = trunk_yaw
        sole_ik_in_g(ref[SW_POS], ref[SW_RPY], trunk_rot, geometry[GEO_HIP], geometry[GEO_SOLE], params[P_THIGH],
                     params[P_SHANK], params[P_REACH], joints[J_DES])
    rate = 1.0 / params[P_PERIOD]
    for j in range(N_JOINTS):
        joints[J_RATE, j] = (joints[J_DES, j] - joints[J_PREV, j]) * rate if has_prev else 0.0
        joints[J_PREV, j] = joints[J_DES, j]
    ramp_s = params[P_RAMP_IN]  # the lift-off ramp (controller/kernels/cubic.py's ramp)
    if ramp_s <= 0.0:
        ramp_in = 1.0 if elapsed_s >= 0.0 else 0.0
    else:
        ramp_in = min(1.0, max(0.0, elapsed_s / ramp_s))
    phase = min(1.0, max(0.0, elapsed_s / duration))
    servo_torque(joints[J_DES], joints[J_RATE], q[first_joint:first_joint + N_JOINTS],
                 qd[first_joint:first_joint + N_JOINTS], gains[0], gains[1], params[P_SOFTEN_FROM],
                 params[P_LEG_SCALE], params[P_ANKLE_SCALE], ramp_in, phase, joints[J_PD])
    for j in range(N_JOINTS):
        tau[first_joint + j] += joints[J_PD, j]
    if drive_yaw:  # the hip yaw's PD, scaled as the hip's (servo_torque)
        yaw_joint[Y_RATE] = (hip_yaw - yaw_joint[Y_PREV]) * rate if has_prev else 0.0
        yaw_joint[Y_PREV] = hip_yaw
        soften_from = params[P_SOFTEN_FROM]
        w = (phase - soften_from) / (1.0 - soften_from) if phase > soften_from and soften_from < 1.0 else 0.0
        scale = ramp_in * (1.0 + w * (params[P_LEG_SCALE] - 1.0))
        j = first_joint - 1
        yaw_joint[Y_PD] = scale * (params[P_YAW_KP] * (hip_yaw - q[j]) + params[P_YAW_KD] * (yaw_joint[Y_RATE] - qd[j]))
        tau[j] += yaw_joint[Y_PD]
