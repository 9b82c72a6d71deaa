"""Safe mode: what the controller does once it can no longer walk.

It enters safe mode, and stays there, when ``SafetyLimits.faults_to_safe`` readings in a
row were bad (controller/safety/sensor_check.py), when its own estimate says the robot has
fallen (the IMU's trunk tilt beyond ``fall_tilt_deg``, or the estimated CoM less than
``fall_com_height_m`` above the lower sole), or when a cycle failed in a way it could not
recover from (an exception, or a non-finite torque). In safe mode every joint is damped,
tau = -D_safe qd, with the last good joint velocities, clamped to the torque limits: the
torques are always finite and within limits, and nothing raises (docs/design.md,
"Faults and safe mode").
"""

from __future__ import annotations

import enum
import math

from compliant_walk.controller.estimation.estimation import KINEMATIC_STATE
from compliant_walk.controller.kernels.jit import kernel


class ControllerMode(enum.IntEnum):
    """The controller's mode (logged per cycle as ``controller_mode``)."""

    NORMAL = 0
    SAFE = 1


SAFE = ControllerMode.SAFE  # the per-cycle check reads this alias (a member read through its class costs more)


class SafeReason(enum.IntEnum):
    """Why safe mode was entered."""

    NONE = 0
    SENSOR_FAULTS = 1  # too many bad readings in a row
    FALL = 2           # the estimate says the robot has fallen
    FAILURE = 3        # a cycle raised, or produced a non-finite torque


@kernel("b1(f8[:, :], f8[:], f8[:, :], f8, f8)")
def estimate_fallen(trunk_rot, com, sole_centres, cos_tilt_limit, height_limit_m):
    """Whether the estimate shows a fall: the trunk's z axis tilted beyond the limit
    (R[2, 2] = cos tilt in the gravity-aligned frame G), or the CoM lower than
    ``height_limit_m`` above the lower of the two sole centres [m]. NaN counts as a fall."""
    if not (trunk_rot[2, 2] >= cos_tilt_limit):
        return True
    height = com[2] - min(sole_centres[0, 2], sole_centres[1, 2])
    return not (height >= height_limit_m)


@kernel("void(f8[:], f8[:], f8, f8[:])", writes=("tau",))
def damping_torques(tau, joint_vel, damping_nms, limit):
    """Safe mode's torques: tau = -D qd, clamped to [-limit, limit] [N m]; a non-finite
    velocity gives 0."""
    for j in range(tau.shape[0]):
        v = -damping_nms * joint_vel[j]
        if not math.isfinite(v):
            v = 0.0
        tau[j] = min(max(v, -limit[j]), limit[j])


@kernel("b1(f8[:], f8[:])", writes=("tau",))
def clamp_finite(tau, limit):
    """Clamp ``tau`` to [-limit, limit] in place [N m]; False (and ``tau`` zeroed) when any
    entry is not finite."""
    ok = True
    for j in range(tau.shape[0]):
        if not math.isfinite(tau[j]):
            ok = False
        tau[j] = min(max(tau[j], -limit[j]), limit[j])
    if not ok:
        for j in range(tau.shape[0]):
            tau[j] = 0.0
    return ok


TORQUES_OK, TORQUE_NOT_FINITE, FALL_IN_ESTIMATE = 0, 1, 2  # what finish_torques found


@kernel("i8(f8[:], f8[:], state, f8, f8)", writes=("tau",), records={"state": KINEMATIC_STATE})
def finish_torques(tau, limit, state, cos_tilt_limit, height_limit_m):
    """The end of a cycle in one call: :func:`clamp_finite` on ``tau``, then
    :func:`estimate_fallen` on the estimate, read from the estimator's state buffer
    ``KinematicState.record`` (one argument for three arrays). TORQUE_NOT_FINITE (``tau``
    zeroed) or FALL_IN_ESTIMATE, else TORQUES_OK."""
    if not clamp_finite(tau, limit):
        return TORQUE_NOT_FINITE
    s = state[0]
    if estimate_fallen(s.trunk_rot, s.com, s.sole_centres, cos_tilt_limit, height_limit_m):
        return FALL_IN_ESTIMATE
    return TORQUES_OK
