"""(2a) The swing's anchor where the stance foot meets the ground, for a stance foot that rolls.

The swing reference is built from the stance sole (its goal and start are offsets from it) and
moved into G by an anchor low-passed toward the stance sole centre (swing_cycle.sole_target). A
stance foot that rolls onto its toe line under a DCM running ahead (or onto its heel under a
backward push) lifts its centre with it: 12.5 cm times the sine of the roll on TaeMu's 25 cm sole,
10 cm at the 50 deg the board's heavy draws reached. The swing's goal rises with it, the swing lands
late in the air, and a late touchdown's wait (dcm_gait.wait_for_touchdown), also measured from the
stance sole, ends with the swing foot 10 cm up (docs/design.md, "A stance foot that rolls").

With ``swing_anchor_ground`` the anchor follows where the sole centre would be were the foot flat on
the ground under its lowest corner (lowest in G, the controller's kinematics and IMU): that corner
plus its offset to the centre at lift-off, turned by the sole's yaw since. A flat foot gives its
centre from any corner. Kinematics alone cannot tell a foot rolling on still ground from a flat foot
turning with a rocker board, so the anchor leaves the centre only once the centre has risen more
than ``ROLL_FROM_M`` above that flat place, and then by the excess alone.
"""

from __future__ import annotations

import math

from compliant_walk.controller.kernels.jit import kernel

CORNERS_PER_FOOT = 4  # front left, front right, back right, back left (robot/names.CORNER_KINDS)
# a stance foot counts as rolling once its sole centre stands this far above where it would be, flat
# under its lowest corner (9 deg of pitch on TaeMu's 25 cm sole, more than a rocker board's tilt changes
# under a foot in one stance move it: at 0 the board walk fell at 6 of 41 positions; 1, 2 and 3 cm gave
# the same 100 randomised walks) [m]
ROLL_FROM_M = 0.02


@kernel("f8(f8[:, :], i8)")
def sole_yaw(corners, foot):
    """The yaw in G [rad] of foot ``foot``'s sole: its back-to-front direction from its corners (8, 3)."""
    c = CORNERS_PER_FOOT * foot
    dx = corners[c, 0] + corners[c + 1, 0] - corners[c + 2, 0] - corners[c + 3, 0]
    dy = corners[c, 1] + corners[c + 1, 1] - corners[c + 2, 1] - corners[c + 3, 1]
    return math.atan2(dy, dx)


@kernel("f8(f8[:, :], f8[:, :], f8[:, :], i8)", writes=("offsets",))
def ground_lift_off(offsets, corners, sole_centres, stance):
    """At lift-off: into ``offsets`` (4, 3) the stance sole centre from each of its corners, in G [m]
    (``corners`` (8, 3), ``sole_centres`` (2, 3) [m]: the foot flat on the ground it landed on);
    returns the sole's yaw in G [rad]."""
    for c in range(CORNERS_PER_FOOT):
        for i in range(3):
            offsets[c, i] = sole_centres[stance, i] - corners[CORNERS_PER_FOOT * stance + c, i]
    return sole_yaw(corners, stance)


@kernel("void(f8[:], f8[:, :], f8, i8, i8, f8, f8, f8[:, :], f8[:, :], f8[:, :])", writes=("anchor",))
def ground_anchor(anchor, offsets, yaw0, stance, predict, period, alpha, corners, corner_vel, sole_centres):
    """``anchor`` (3,) [m, G] low-passed (gain ``alpha`` per cycle of ``period`` [s]) toward the stance
    sole centre, less the part of its rise above where it would be flat under its lowest corner that
    exceeds ``ROLL_FROM_M`` (``offsets`` and ``yaw0`` from :func:`ground_lift_off`); with ``predict``,
    first moved by the feet's corner velocities in the same shares (the mean of the stance foot's
    corners, that corner's)."""
    base = CORNERS_PER_FOOT * stance
    low = 0
    for c in range(1, CORNERS_PER_FOOT):
        if corners[base + c, 2] < corners[base + low, 2]:
            low = c
    turn = sole_yaw(corners, stance) - yaw0
    cos_t, sin_t = math.cos(turn), math.sin(turn)
    off, corner, centre = offsets[low], corners[base + low], sole_centres[stance]
    flat_x = corner[0] + cos_t * off[0] - sin_t * off[1]
    flat_y = corner[1] + sin_t * off[0] + cos_t * off[1]
    flat_z = corner[2] + off[2]
    risen = centre[2] - flat_z
    share = 0.0 if risen <= ROLL_FROM_M else (risen - ROLL_FROM_M) / risen
    if predict != 0:
        for i in range(3):
            v = 0.0
            for c in range(CORNERS_PER_FOOT):
                v += corner_vel[base + c, i]
            anchor[i] += period * ((1.0 - share) * v / CORNERS_PER_FOOT + share * corner_vel[base + low, i])
    anchor[0] += alpha * ((1.0 - share) * centre[0] + share * flat_x - anchor[0])
    anchor[1] += alpha * ((1.0 - share) * centre[1] + share * flat_y - anchor[1])
    anchor[2] += alpha * ((1.0 - share) * centre[2] + share * flat_z - anchor[2])
