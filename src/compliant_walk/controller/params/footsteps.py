"""Footholds toward a goal: the plan of a walk to ``[gait] goal = [x, y, yaw]``.

The goal is where the midpoint of the two sole centres should end, in the plan frame (the
start frame O: the midpoint of the soles at the start, x forward). Forward and backward
travel is split into swings of at most ``|step_length_m|``, alternating feet as in the
paper's plan (each foot lands one step ahead of the other); sideways travel into pairs of
swings of at most ``LATERAL_STEP_M``: the foot on the side of the motion steps out and the
other closes in, so the stance is never narrower than ``step_width_m``. A last swing brings
the trailing foot beside the other, so the walk ends standing at the goal, feet
``step_width_m`` apart (docs/design.md, "Walking to a goal").

A mode may walk some legs only in shorter or simpler pieces (:func:`leg_pieces`): the
dynamic gait's backward swings are at most ``BACKWARD_STEP_M`` long whatever
``step_length_m`` is, and the quasi-dynamic gait walks a diagonal as a straight leg then a
sideways one, and a long backward leg in pieces of at most ``QD_BACKWARD_LEG_M``, each
ending with the feet side by side.
"""

from __future__ import annotations

import math

import numpy as np

from compliant_walk.controller.interface.enums import LEFT, RIGHT, Foot
from compliant_walk.controller.params.modes import GaitMode
from compliant_walk.errors import ConfigError

LATERAL_STEP_M = 0.05  # the most a swing moves a foot sideways [m]
EPS_M = 1e-9
# the longest backward swing, per mode [m] (dynamic: with 0.4 m a goal 3 m back fell at the
# second step, and 2 m back with the mass x 0.9 or x 1.1; with 0.2 m both walk)
BACKWARD_STEP_M = {GaitMode.DYNAMIC: 0.2}
# the quasi-dynamic gait's longest backward leg between two stops [m] (a goal 0.6 m back in
# one leg fell at its third step; 0.4 m walks)
QD_BACKWARD_LEG_M = 0.4


def leg_pieces(lx: float, ly: float, mode: GaitMode | None) -> list[tuple[float, float]]:
    """The translation (``lx``, ``ly``) [m] of one leg, in its heading, as the pieces ``mode``
    walks in turn (each ends with the feet side by side): the quasi-dynamic gait straight
    then sideways, and backward in pieces of at most :data:`QD_BACKWARD_LEG_M`; otherwise whole."""
    if mode != GaitMode.QUASI_DYNAMIC:
        return [(lx, ly)]
    pieces: list[tuple[float, float]] = []
    if abs(lx) > EPS_M:
        n = math.ceil(-lx / QD_BACKWARD_LEG_M - EPS_M) if lx < 0.0 else 1
        pieces += [(lx / n, 0.0)] * n
    if abs(ly) > EPS_M or not pieces:
        pieces.append((0.0, ly))
    return pieces


def step_for(dx: float, step_length_m: float, mode: GaitMode | None) -> float:
    """The longest swing [m] of a leg ``dx`` [m] forward (negative: backward) in ``mode``."""
    limit = BACKWARD_STEP_M.get(mode) if dx < 0.0 else None
    return step_length_m if limit is None else math.copysign(min(abs(step_length_m), limit), step_length_m)


def _counts(goal_xy: tuple[float, float], step_length_m: float) -> tuple[int, int, int]:
    """(forward swings, sideways pairs, swings in all, the closing one included)."""
    dx, dy = goal_xy
    if abs(dx) > EPS_M and abs(step_length_m) < EPS_M:
        raise ConfigError(f"0 m with a goal {dx!r} m ahead or behind: with a goal, |step_length| is the longest "
                          "forward or backward swing; valid: not 0", key="gait.step_length")
    n_x = math.ceil(abs(dx) / abs(step_length_m) - EPS_M) if abs(dx) > EPS_M else 0
    pairs = math.ceil(abs(dy) / LATERAL_STEP_M - EPS_M) if abs(dy) > EPS_M else 0
    advancing = max(n_x, 2 * pairs)
    if advancing == 0:
        return 0, 0, 0
    # the last advancing swing lands at the goal; so did the one before it unless it lagged
    before_done = n_x <= advancing - 1 and 2 * pairs - 1 <= advancing - 1
    return n_x, pairs, advancing + (0 if before_done else 1)


def swings_to_goal(goal_xy: tuple[float, float], step_length_m: float) -> int:
    """How many swings the walk to ``goal_xy`` [m] takes (0 when it is where the robot stands)."""
    return _counts(goal_xy, step_length_m)[2]


def goal_footholds(goal_xy: tuple[float, float], step_length_m: float,
                   step_width_m: float) -> tuple[np.ndarray, list[Foot]]:
    """The swings' footholds (K, 3) in the plan frame [m] (sole centres, flat ground) and the
    swinging foot of each, for a walk from feet at (0, +-w/2) to feet at goal +- (0, w/2)."""
    dx, dy = goal_xy
    n_x, pairs, n = _counts(goal_xy, step_length_m)
    half = 0.5 * step_width_m
    first = LEFT if dy > EPS_M else RIGHT  # the foot on the side of a sideways motion leads
    positions, sides = [], []
    for k in range(1, n + 1):
        side = first if k % 2 == 1 else first.other
        x = dx * min(k, n_x) / n_x if n_x else 0.0
        y = dy * min(math.ceil(k / 2), pairs) / pairs if pairs else 0.0
        positions.append((x, y + (half if side == LEFT else -half), 0.0))
        sides.append(side)
    return np.array(positions).reshape(-1, 3), sides


def rotate_xy(x: float, y: float, yaw_rad: float) -> tuple[float, float]:
    """(x, y) turned by ``yaw_rad`` [rad] about z: the project's one planar rotation."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    return c * x - s * y, s * x + c * y


def wrap_deg(angle_deg: float) -> float:
    """The angle in (-180, 180] [deg]: a turn takes the shorter way round."""
    wrapped = math.fmod(angle_deg + 180.0, 360.0)
    wrapped = wrapped + 360.0 if wrapped <= 0.0 else wrapped
    return wrapped - 180.0


def turn_swings(turn_deg: float, turn_step_deg: float) -> int:
    """Swings of a turn in place by ``turn_deg`` [deg] (shorter way round): each lands its foot
    ``turn_step_deg`` [deg] further round than the other, and a closing one brings the feet side by side."""
    turn = abs(wrap_deg(turn_deg))
    return 0 if turn < 1e-9 else math.ceil(turn / turn_step_deg - EPS_M) + 1


def waypoint_footholds(waypoints, step_length_m: float, step_width_m: float, turn_step_deg: float,
                       mode: GaitMode | None = None) -> tuple[np.ndarray, np.ndarray, list[Foot]]:
    """The swings' footholds (K, 3) [m], their yaws (K,) [rad] and the swinging foot of each,
    in the plan frame, for a walk through ``waypoints`` ((x [m], y [m], yaw [deg]), ...) in turn.

    Each waypoint is two segments, each ending with the feet side by side at its pose (the
    midpoint of the soles, the feet's common yaw): first the translation, planned as
    :func:`goal_footholds` does in the frame of the heading the robot has there (forward,
    sideways, diagonal), then a turn in place about the midpoint to the waypoint's yaw, the
    shorter way round: swing k lands its foot at the pose turned by k of the turn's
    equal parts (each at most ``turn_step_deg``), so the feet are never more than that apart
    in yaw, and a closing swing brings the other foot beside it. The feet alternate
    throughout; where a segment must lead with the foot that swung last (a sideways
    translation leads with the foot on the side of the motion), the other foot first steps
    in place (docs/design.md, "Turning"). ``mode`` walks some translations in shorter steps
    or in pieces (:func:`leg_pieces`, :func:`step_for`); None: as given."""
    half = 0.5 * step_width_m
    x = y = yaw = 0.0  # the midpoint pose [m, m, rad]
    positions: list[tuple[float, float, float]] = []
    yaws: list[float] = []
    sides: list[Foot] = []

    def place(side: Foot, mx: float, my: float, myaw: float) -> None:
        ox, oy = rotate_xy(0.0, half if side == LEFT else -half, myaw)
        positions.append((mx + ox, my + oy, 0.0))
        yaws.append(myaw)
        sides.append(side)

    for wx, wy, wyaw_deg in waypoints:
        lx, ly = rotate_xy(wx - x, wy - y, -yaw)  # the translation in the heading's frame
        for px_leg, py_leg in leg_pieces(lx, ly, mode):
            local, local_sides = goal_footholds((px_leg, py_leg), step_for(px_leg, step_length_m, mode), step_width_m)
            if local_sides and abs(py_leg) <= EPS_M and sides and local_sides[0] == sides[-1]:
                local_sides = [s.other for s in local_sides]  # straight ahead or behind: either foot may lead
                local[:, 1] = -local[:, 1]
            if local_sides and sides and local_sides[0] == sides[-1]:
                place(sides[-1].other, x, y, yaw)  # the other foot steps in place, so that the feet alternate
            for p, side in zip(local, local_sides, strict=True):
                px, py = rotate_xy(float(p[0]), float(p[1]), yaw)
                positions.append((x + px, y + py, 0.0))
                yaws.append(yaw)
                sides.append(side)
            if local_sides:
                dx, dy = rotate_xy(px_leg, py_leg, yaw)
                x, y = x + dx, y + dy
        x, y = wx, wy
        turn = math.radians(wrap_deg(wyaw_deg - math.degrees(yaw)))
        n = turn_swings(math.degrees(turn), turn_step_deg)
        first = (LEFT if turn > 0.0 else RIGHT) if not sides else sides[-1].other
        for k in range(1, n + 1):
            side = first if k % 2 == 1 else first.other
            place(side, x, y, yaw + turn * min(k, n - 1) / (n - 1))
        yaw += turn
    return np.array(positions).reshape(-1, 3), np.array(yaws), sides


def route_translations(waypoints) -> list[tuple[float, float]]:
    """Each waypoint's translation in the frame of the heading the robot has when it starts
    it (forward x, left y) [m]: what :func:`waypoint_footholds` walks before it turns."""
    x = y = yaw = 0.0
    out = []
    for wx, wy, wyaw_deg in waypoints:
        out.append(rotate_xy(wx - x, wy - y, -yaw))
        x, y = wx, wy
        yaw += math.radians(wrap_deg(wyaw_deg - math.degrees(yaw)))
    return out


def swings_to_waypoints(waypoints, step_length_m: float, step_width_m: float, turn_step_deg: float,
                        mode: GaitMode | None = None) -> int:
    """How many swings the walk through ``waypoints`` takes in ``mode`` (0: nowhere to go)."""
    return len(waypoint_footholds(waypoints, step_length_m, step_width_m, turn_step_deg, mode)[2])
