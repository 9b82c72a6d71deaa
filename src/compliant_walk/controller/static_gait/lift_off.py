"""Static gait: is the CoM where single support needs it? The capture-point error a lift-off
is judged by (static_gait.py, ``StaticGait.hold``).

The capture point of the linear inverted pendulum, xi = r + v / omega with
omega = sqrt(g / z_C), is where the CoM comes to rest over a point foot; the error is that
of the estimated CoM (velocity relative to the foot that stays) against the reference's:

    e = |(r_d - r) + (v_d - v) / omega|   (horizontal, [m])

A 20 N s push on the 62 kg robot (0.32 m/s) moves it by 9 cm at omega = 3.6 1/s, while the
nominal walk stays within a few millimetres.
"""

from __future__ import annotations

import math

from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.static_gait.com_trajectory import COM_REFERENCE


@kernel("f8(reference, f8[:], f8[:], f8[:, :], i8, f8)", records={"reference": COM_REFERENCE})
def capture_error(reference, com, com_vel, corner_vel, foot, omega):
    """The horizontal capture-point error [m]: ``reference`` of (1a) (com_trajectory.COM_REFERENCE:
    its ``vel`` the desired velocity [m/s], its ``pos`` the desired CoM in G [m]), ``com``, ``com_vel`` (3,) the
    estimate in G [m, m/s], ``corner_vel`` (8, 3) [m/s], ``foot`` the foot that stays (0
    left, 1 right; its four corners' mean velocity is the support's), ``omega`` [1/s]."""
    r = reference[0]
    e = [0.0, 0.0]
    for i in range(2):
        support = 0.25 * (corner_vel[4 * foot, i] + corner_vel[4 * foot + 1, i] + corner_vel[4 * foot + 2, i]
                          + corner_vel[4 * foot + 3, i])
        e[i] = r.pos[i] - com[i] + (r.vel[i] - (com_vel[i] - support)) / omega
    return math.hypot(e[0], e[1])
