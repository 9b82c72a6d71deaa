"""The support's velocity for the measured DCM: the loaded corners that stand still.

The DCM law measures the CoM's velocity relative to the ground as the CoM's velocity in G less
the support's: the velocity of the loaded corners, weighted by last cycle's commanded loads
(static_gait/com_regulator.support_motion). That is right while every loaded corner stands on
the ground. G's axes do not turn (they are the IMU's reference frame) and its origin moves with
the trunk, so every point that stands still in the world has one and the same velocity in G, -v
of the trunk. A loaded corner that moves in the world breaks the premise, and the commanded loads
do not say so:
- at a touchdown, the landed foot takes its load while it still slides and turns flat;
- a stance foot rolled onto its toes swings its airborne heel, on which the distribution may
  put load.

So each supporting corner counts with its load times 1 / (1 + (d_k / tol)^4), d_k the distance of
its horizontal velocity from the support's of the cycle before and tol ``tolerance_m_s``: a corner
moving with the support, or within half the tolerance of it, keeps nearly all its weight (0.94), one
at the tolerance half, one at twice it a seventeenth. Horizontal only: a contact slips along the
ground, while a rocker board moves its corners mostly up and down. The weights are relative, so
where every corner disagrees alike the loads weigh, as before; in the first cycle, and where no
load agrees at all, the loads alone weigh (docs/design.md, "The support's velocity").
"""

from __future__ import annotations

import numpy as np

from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.static_gait.com_regulator import supporting_loads, weighted_motion

N_CORNERS = 8
MIN_AGREEING_SHARE = 1e-9  # with at most this share of the load agreeing (none), the loads alone weigh


@kernel("f8(f8[:, :], f8[:, :], f8[:], b1[:], f8[:], f8, f8[:])", writes=("previous", "support_vel"))
def standing_support_motion(corners, corner_vel, last_fz, supporting, previous, tolerance_m_s, support_vel):
    """The support's velocity (into ``support_vel`` (3,) [m/s], G) and height [m] (returned): the
    supporting corners' velocities and heights weighted by last cycle's loads ``last_fz`` (8,) [N],
    each load times the agreement of its corner's horizontal velocity with ``previous`` (3,), last
    cycle's support velocity [m/s] (nan: none yet; updated in place), at ``tolerance_m_s`` [m/s] (0:
    the loads alone)."""
    weights = np.zeros(N_CORNERS)
    total = supporting_loads(last_fz, supporting, weights)
    if tolerance_m_s > 0.0 and np.isfinite(previous[0]):
        agreeing = 0.0
        for k in range(N_CORNERS):
            if weights[k] > 0.0:
                d2 = 0.0
                for i in range(2):  # horizontal: a contact slips along the ground, a board moves it up and down
                    d2 += (corner_vel[k, i] - previous[i]) ** 2
                r2 = d2 / tolerance_m_s ** 2
                weights[k] /= 1.0 + r2 * r2
                agreeing += weights[k]
        if agreeing > MIN_AGREEING_SHARE * total:
            total = agreeing
        else:  # no load agrees: the loads alone
            supporting_loads(last_fz, supporting, weights)
    height = weighted_motion(corners, corner_vel, weights, total, support_vel)
    for i in range(3):
        previous[i] = support_vel[i]
    return height
