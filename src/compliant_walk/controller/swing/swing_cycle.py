"""One cycle of the swing leg's (2a)-(2c) as a single kernel.

The same arithmetic as calling, in turn, the trajectory (``swing_reference``), the anchor's
low-pass (``low_pass``), the IK (``sole_ik_in_g``), the desired joint rates by difference
and the servo (``servo_torque``) with its lift-off ramp, in one compiled call instead of a
dozen numpy and dispatch calls (3-4 us a swing cycle against 9 us, measured in the dynamic
gait, whose median cycle is a swing cycle). Its inputs are three named records and the
joint readings, since numba's dispatch costs about 0.1 us per argument.
"""

from __future__ import annotations

from compliant_walk.controller.estimation.estimation import KINEMATIC_STATE
from compliant_walk.controller.kernels.cubic import cubic_blend
from compliant_walk.controller.kernels.filters import low_pass
from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.kernels.records import record_dtype
from compliant_walk.controller.swing.joint_servo import N_JOINTS, SERVO, servo_torque
from compliant_walk.controller.swing.retarget import SHIFT, add_shift
from compliant_walk.controller.swing.swing_ik import sole_ik_in_g, sole_ik_in_g_yaw
from compliant_walk.controller.swing.swing_momentum import LEG_CHAIN, MAX_BODIES, momentum_rate
from compliant_walk.controller.swing.swing_trajectory import SOLE_REFERENCE, swing_reference

CORNERS_PER_FOOT = 4
LEG_SIZE = 6  # joints per leg in the (12,) torques (names.LEG)
# SwingLeg's buffer (kernels/records.py): what swing_cycle reads and keeps from cycle to cycle
SWING = record_dtype(
    # this swing, set at lift-off
    ("duration", "f8"),               # [s]
    ("lift", "f8"),                   # the sole's lift [m]
    ("horizontal", "f8"),             # the fraction of the swing that moves horizontally
    ("climb", "f8"),                  # a climb's clearance [m] (swing_trajectory.py; 0: no climbs)
    ("start", "f8", 3),               # the sole's start from the stance sole [m]
    ("goal", "f8", 3),                # its goal from the stance sole [m] (a retarget's shift: retarget.SHIFT)
    ("roll_pitch", "f8", 2),          # its roll and pitch at lift-off [rad]
    ("yaw_start", "f8"),              # the sole's yaw in G at lift-off [rad] (with drive_yaw)
    ("yaw_goal", "f8"),               # ... and at the foothold [rad]
    ("thigh", "f8"), ("shank", "f8"), ("reach", "f8"),  # the swing leg's, for the closed-form IK [m]
    ("hip", "f8", 3),                 # the swing leg's hip in the trunk frame [m]
    ("sole", "f8", 3),                # its sole centre in the foot frame [m]
    ("stance", "i8"),                 # the stance foot (0 left, 1 right)
    ("first_joint", "i8"),            # the swing leg's first servoed joint (its hip roll) in the (12,) torques
    # fixed at construction
    ("alpha", "f8"),                  # the anchor's low-pass gain per cycle
    ("period", "f8"),                 # the control period [s]
    ("ramp_in", "f8"),                # the PD's ramp-in time after lift-off [s]
    ("predict", "i8"),                # 1: the anchor's filter predicts with the stance sole's velocity (dynamic gait)
    ("drive_yaw", "i8"),              # 1: the hip yaw is driven (turning)
    ("yaw_kp", "f8"), ("yaw_kd", "f8"),  # the hip-yaw servo's [N m/rad], [N m s/rad]
    # kept from cycle to cycle
    ("has_prev", "i8"),               # 1: q_prev, yaw_prev hold last cycle's targets (else the rates are 0)
    ("anchor", "f8", 3),              # the stance sole centre in G, low-passed [m]
    ("q_prev", "f8", N_JOINTS),       # last cycle's joint targets [rad]
    ("q_des", "f8", N_JOINTS),        # this cycle's [rad]
    ("qd_des", "f8", N_JOINTS),       # their rates [rad/s]
    ("pd", "f8", N_JOINTS),           # the servo's PD [N m]
    ("yaw_prev", "f8"),               # the hip yaw's last target [rad]
    ("yaw_rate", "f8"),               # its rate [rad/s]
    ("yaw_pd", "f8"),                 # its PD [N m]
    # a slow actuator's feedforward (joint_servo.SwingServo.feeds_forward; planned_joints)
    ("q_plan", "f8", (3, N_JOINTS)),  # the planned joints a period ahead, now and a period behind [rad]
    ("qdd_plan", "f8", N_JOINTS),     # their acceleration [rad/s^2]
    ("feedforward", "f8", N_JOINTS),  # M_held qdd_plan + D_ref qd_des [N m], in ``pd``
    # the swing leg's centroidal angular momentum rate (swing_momentum.py), from the planned joints
    ("momentum", "f8"),               # its scale (0: not computed, the rate stays 0)
    ("momentum_alpha", "f8"),         # the rate's low-pass gain per cycle (1: none)
    ("leg_q", "f8", (3, LEG_SIZE)),   # the leg's planned joints a period ahead, now and behind, its hip yaw first [rad]
    ("momentum_coms", "f8", (3, MAX_BODIES, 3)),     # swing_momentum.momentum_rate's scratch
    ("momentum_rots", "f8", (3, MAX_BODIES, 3, 3)),
    ("momentum_frames", "f8", (MAX_BODIES, 3)),
    ("trunk_com", "f8", 3),           # the CoM in the trunk frame [m] (scratch)
    ("rate", "f8", 3),                # k_dot in the trunk frame [N m] (scratch)
)
# lift_off's ``scalars``, in order
LIFT_OFF = ("yaw_start", "yaw_goal", "climb", "duration", "lift", "horizontal", "stance", "first_joint")


@kernel("void(f8, swing, sole, servo, f8[:], f8[:, :], f8)", writes=("swing", "scratch"),
        records={"swing": SWING, "sole": SOLE_REFERENCE, "servo": SERVO})
def planned_joints(elapsed_s, swing, scratch, servo, anchor, trunk_rot, trunk_yaw):
    """The swing's feedforward (``feedforward`` of ``swing``, :data:`SWING`) ``elapsed_s`` [s] after
    lift-off: the planned joints a period either side and at ``elapsed_s`` (the reference without
    a retarget's shift, whose late, short blends are the correction's, and with this cycle's
    ``anchor`` and trunk orientation ``trunk_rot``, so that neither's noise enters), their second
    difference ``qdd_plan``, and ``M_held qdd_plan + D_ref qd_des`` (joint_servo.SERVO's
    ``inertia`` of this swing leg and ``ref_damping``); ``scratch`` a SOLE_REFERENCE record."""
    b, g, ref = swing[0], servo[0], scratch[0]
    h, duration, side = b.period, b.duration, 1 - b.stance
    for row in range(3):
        t = elapsed_s + h if row == 0 else (elapsed_s if row == 1 else elapsed_s - h)
        swing_reference(t, duration, b.start, b.goal, b.lift, b.horizontal, b.roll_pitch, b.climb, scratch)
        for i in range(3):
            ref.pos[i] += anchor[i]
        if b.drive_yaw != 0:
            w, _, _ = cubic_blend(t, b.horizontal * duration)
            ref.rpy[2] = b.yaw_start + w * (b.yaw_goal - b.yaw_start)
            sole_ik_in_g_yaw(ref.pos, ref.rpy, trunk_rot, b.hip, b.sole, b.thigh, b.shank, b.reach, b.q_plan[row])
        else:
            ref.rpy[2] = trunk_yaw
            sole_ik_in_g(ref.pos, ref.rpy, trunk_rot, b.hip, b.sole, b.thigh, b.shank, b.reach, b.q_plan[row])
    q, qdd, ff, inertia = b.q_plan, b.qdd_plan, b.feedforward, g.inertia[side]
    for j in range(N_JOINTS):
        qdd[j] = (q[0, j] - 2.0 * q[1, j] + q[2, j]) / (h * h)
    for j in range(N_JOINTS):
        acc = 0.0
        for i in range(N_JOINTS):
            acc += inertia[j, i] * qdd[i]
        ff[j] = acc + g.ref_damping[j] * b.qd_des[j]


@kernel("void(swing, chain, state, f8, f8[:])", writes=("swing", "out"),
        records={"swing": SWING, "chain": LEG_CHAIN, "state": KINEMATIC_STATE})
def swing_momentum(swing, chain, state, ramp_in, out):
    """The swing leg's centroidal angular momentum rate (swing_momentum.momentum_rate) from the
    planned joints of :func:`planned_joints` (``q_plan``, called first) and the measured hip yaw,
    into ``out`` (3,) [N m], in G, times ``momentum`` of ``swing`` (:data:`SWING`) and the PD's
    lift-off ramp ``ramp_in`` (the leg follows its plan only as the PD comes in), low-passed by
    ``momentum_alpha`` (the servo follows the plan's acceleration with a lag, not at once)."""
    b, k = swing[0], state[0]
    side = 1 - b.stance
    rot, q = k.trunk_rot, b.leg_q
    for row in range(3):
        q[row, 0] = k.joint_pos[b.first_joint - 1]
        for j in range(N_JOINTS):
            q[row, 1 + j] = b.q_plan[row, j]
    com, rate = b.trunk_com, b.rate
    for i in range(3):  # the CoM in the trunk frame
        com[i] = rot[0, i] * k.com[0] + rot[1, i] * k.com[1] + rot[2, i] * k.com[2]
    momentum_rate(chain, side, q, com, b.period, b.momentum_coms, b.momentum_rots, b.momentum_frames, rate)
    for i in range(3):
        new = ramp_in * b.momentum * (rot[i, 0] * rate[0] + rot[i, 1] * rate[1] + rot[i, 2] * rate[2])
        out[i] += b.momentum_alpha * (new - out[i])


@kernel("void(f8, swing, shift, state, sole)", writes=("swing", "sole"),
        records={"swing": SWING, "shift": SHIFT, "sole": SOLE_REFERENCE, "state": KINEMATIC_STATE})
def sole_target(elapsed_s, swing, shift, state, sole):
    """(2a), for either IK (:func:`swing_cycle`; differential_ik.differential_cycle): the sole
    reference ``elapsed_s`` [s] after lift-off toward the ``goal`` of ``swing`` (:data:`SWING`; as
    a reach down has lowered it), with a retarget's ``shift``, moved into G by the ``anchor``
    low-passed toward the ``stance`` sole of ``state`` (with ``predict`` set, moved first with the
    stance foot's mean corner velocity: :func:`swing_cycle`); its yaw the trunk's or, with
    ``drive_yaw``, ``yaw_start`` to ``yaw_goal`` with the horizontal motion; into ``sole``."""
    b, k, ref = swing[0], state[0], sole[0]
    stance, anchor = b.stance, b.anchor
    swing_reference(elapsed_s, b.duration, b.start, b.goal, b.lift, b.horizontal, b.roll_pitch, b.climb, sole)
    add_shift(elapsed_s, shift, sole)
    if b.predict != 0:
        dt, corner_vel = b.period, k.corner_vel
        for i in range(3):
            v = 0.0
            for c in range(CORNERS_PER_FOOT * stance, CORNERS_PER_FOOT * (stance + 1)):
                v += corner_vel[c, i]
            anchor[i] += dt * v / CORNERS_PER_FOOT
    low_pass(anchor, k.sole_centres[stance], b.alpha)
    for i in range(3):
        ref.pos[i] += anchor[i]
    if b.drive_yaw != 0:
        h, _, _ = cubic_blend(elapsed_s, b.horizontal * b.duration)
        ref.rpy[2] = b.yaw_start + h * (b.yaw_goal - b.yaw_start)
    else:
        ref.rpy[2] = k.trunk_rpy[2]


@kernel("UniTuple(f8, 2)(f8, swing, servo, state)", writes=("swing",),
        records={"swing": SWING, "servo": SERVO, "state": KINEMATIC_STATE})
def servo_pd(elapsed_s, swing, servo, state):
    """(2c), for either IK (:func:`swing_cycle`, :func:`servo_cycle`), after an IK into ``q_des``
    of ``swing`` (:data:`SWING`): the targets' rates ``qd_des`` by difference (0 while
    ``has_prev`` is clear; ``q_prev`` kept), the lift-off ramp, the servo's PD ``pd`` [N m] on the
    measured joints of ``state`` from ``first_joint``; added to no torque. Returns the ramp and the
    swing phase."""
    b, k = swing[0], state[0]
    first_joint, has_prev, rate = b.first_joint, b.has_prev != 0, 1.0 / b.period
    q_prev, q_des, qd_des = b.q_prev, b.q_des, b.qd_des
    for j in range(N_JOINTS):
        qd_des[j] = (q_des[j] - q_prev[j]) * rate if has_prev else 0.0
        q_prev[j] = q_des[j]
    ramp_s = b.ramp_in  # the lift-off ramp (controller/kernels/cubic.py's ramp)
    if ramp_s <= 0.0:
        ramp_in = 1.0 if elapsed_s >= 0.0 else 0.0
    else:
        ramp_in = min(1.0, max(0.0, elapsed_s / ramp_s))
    phase = min(1.0, max(0.0, elapsed_s / b.duration))
    servo_torque(servo, ramp_in, phase, q_des, qd_des, k.joint_pos[first_joint:first_joint + N_JOINTS],
                 k.joint_vel[first_joint:first_joint + N_JOINTS], b.pd)
    return ramp_in, phase


@kernel("void(f8, swing, servo, state, f8[:])", writes=("swing", "tau"),
        records={"swing": SWING, "servo": SERVO, "state": KINEMATIC_STATE})
def servo_cycle(elapsed_s, swing, servo, state, tau):
    """(2c) after :func:`sole_target` and an IK into ``q_des`` of ``swing`` (:data:`SWING`):
    :func:`servo_pd`, added to ``tau`` (12,) at ``first_joint`` (no feedforward, no hip-yaw PD)."""
    servo_pd(elapsed_s, swing, servo, state)
    b = swing[0]
    first_joint, pd = b.first_joint, b.pd
    for j in range(N_JOINTS):
        tau[first_joint + j] += pd[j]
    b.has_prev = 1


@kernel("void(f8, swing, shift, sole, servo, state, f8[:], sole, chain, f8[:])",
        writes=("swing", "sole", "tau", "scratch", "moment"),
        records={"swing": SWING, "shift": SHIFT, "sole": SOLE_REFERENCE, "servo": SERVO, "state": KINEMATIC_STATE,
                 "chain": LEG_CHAIN})
def swing_cycle(elapsed_s, swing, shift, sole, servo, state, tau, scratch, chain, moment):
    """The swing PD (``pd``) [N m], added to ``tau`` (12,) at ``first_joint``, ``elapsed_s`` [s]
    after lift-off. ``swing``: SwingLeg's record (:data:`SWING`), ``shift``: its retarget's
    (retarget.SHIFT), ``servo``: the servo's gains
    (joint_servo.SERVO), ``state``: the estimator's (estimation.KINEMATIC_STATE), with the measured
    joints. ``sole`` (swing_trajectory.SOLE_REFERENCE) receives the sole reference in G,
    ``anchor`` the low-passed stance sole [m]. With ``predict`` set, the anchor's filter is
    complementary: it moves with the ``stance`` foot's corner velocity (in G [m/s], from the joint
    rates) and is pulled to the measured sole by the low-pass,
    so it has the low-pass's noise rejection without its lag (v tau: 2.5 cm at 0.5 m/s
    and 0.05 s). With ``drive_yaw`` set the sole's yaw goes from ``yaw_start`` to
    ``yaw_goal`` with the horizontal motion, the hip yaw (joint ``first_joint`` - 1) comes
    from the IK and gets its own PD (``yaw_*``), ramped in and softened as
    the hip's; without it the sole's yaw follows the trunk's and the hip yaw is left
    to the hold of joint_torques.py. With the servo's ``feedforward`` set (a slow actuator,
    params/loop_design.py) the planned motion's torque (:func:`planned_joints`, into the record
    ``scratch``) joins the PD, and the stance hip gets the swing hip's torque back through the
    servo's ``reaction`` map. With ``momentum`` set, the swing leg's centroidal angular momentum
    rate of the planned motion goes into ``moment`` (3,) [N m] (:func:`swing_momentum`; ``chain`` both
    legs' swing_momentum.LEG_CHAIN)."""
    b, k, g = swing[0], state[0], servo[0]
    stance, first_joint, has_prev = b.stance, b.first_joint, b.has_prev != 0
    anchor, ref = b.anchor, sole[0]
    trunk_rot, q, qd = k.trunk_rot, k.joint_pos, k.joint_vel
    sole_target(elapsed_s, swing, shift, state, sole)
    drive_yaw = b.drive_yaw != 0
    hip_yaw = 0.0
    if drive_yaw:
        hip_yaw = sole_ik_in_g_yaw(ref.pos, ref.rpy, trunk_rot, b.hip, b.sole, b.thigh, b.shank, b.reach,
                                   b.q_des)
    else:
        sole_ik_in_g(ref.pos, ref.rpy, trunk_rot, b.hip, b.sole, b.thigh, b.shank, b.reach, b.q_des)
    ramp_in, phase = servo_pd(elapsed_s, swing, servo, state)
    pd = b.pd
    if g.feedforward != 0:  # a slow actuator: the planned motion fed forward, its hip's moment taken by the stance hip
        planned_joints(elapsed_s, swing, scratch, servo, anchor, trunk_rot, k.trunk_rpy[2])
        ff, react, stance_hip = b.feedforward, g.reaction[1 - stance], first_joint + LEG_SIZE * (2 * stance - 1)
        for j in range(N_JOINTS):
            pd[j] += ff[j]
        for i in range(2):
            tau[stance_hip + i] += react[i, 0] * pd[0] + react[i, 1] * pd[1]
    if b.momentum != 0.0:
        if g.feedforward == 0:
            planned_joints(elapsed_s, swing, scratch, servo, anchor, trunk_rot, k.trunk_rpy[2])
        swing_momentum(swing, chain, state, ramp_in, moment)
    for j in range(N_JOINTS):
        tau[first_joint + j] += pd[j]
    if drive_yaw:  # the hip yaw's PD, scaled as the hip's (servo_torque)
        rate = 1.0 / b.period
        b.yaw_rate = (hip_yaw - b.yaw_prev) * rate if has_prev else 0.0
        b.yaw_prev = hip_yaw
        soften_from = g.soften_from
        w = (phase - soften_from) / (1.0 - soften_from) if phase > soften_from and soften_from < 1.0 else 0.0
        scale = ramp_in * (1.0 + w * (g.soften_to[0] - 1.0))  # as the hip roll's
        j = first_joint - 1
        b.yaw_pd = scale * (b.yaw_kp * (hip_yaw - q[j]) + b.yaw_kd * (b.yaw_rate - qd[j]))
        tau[j] += b.yaw_pd
    b.has_prev = 1


@kernel("void(swing, f8[:], f8[:], f8[:], f8[:], f8[:])", writes=("swing",), records={"swing": SWING})
def lift_off(swing, scalars, start, goal, roll_pitch, leg):
    """A new swing's fields of ``swing`` (:data:`SWING`) in one call: ``scalars`` those named in
    :data:`LIFT_OFF`, in order (``stance`` and ``first_joint`` as whole numbers); ``start``,
    ``goal`` (3,) [m], ``roll_pitch`` (2,) [rad]; ``leg`` the closed-form IK's thigh, shank, reach
    [m], hip (3) and sole (3) [m] (empty for a leg the differential IK solves: left as they are);
    ``has_prev`` cleared."""
    b = swing[0]
    b.yaw_start, b.yaw_goal, b.climb = scalars[0], scalars[1], scalars[2]
    b.duration, b.lift, b.horizontal = scalars[3], scalars[4], scalars[5]
    b.stance, b.first_joint = int(scalars[6]), int(scalars[7])
    for i in range(3):
        b.start[i], b.goal[i] = start[i], goal[i]
    b.roll_pitch[0], b.roll_pitch[1] = roll_pitch[0], roll_pitch[1]
    if leg.shape[0] > 0:
        b.thigh, b.shank, b.reach = leg[0], leg[1], leg[2]
        for i in range(3):
            b.hip[i], b.sole[i] = leg[3 + i], leg[6 + i]
    b.has_prev = 0
