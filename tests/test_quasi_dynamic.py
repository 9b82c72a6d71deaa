"""The quasi-dynamic switch (paper III-C): once the estimated CoM leaves the loaded foot,
tested along gravity, the desired CoM jumps to the next foot; never before.

Two levels:
* ``com_outside_foot`` on flat and tilted soles: points 1 mm inside each edge of the
  sole's projection along gravity are inside, 1 mm outside are outside; a CoM that a test
  in the sole's own (tilted) frame would call outside, but that is above the sole along
  gravity, is inside;
* closed loop, quasi-dynamic walk along the rocker board: every jump of the desired CoM
  (> 2 cm in one 2 ms cycle; the transfer otherwise moves it < 0.3 mm per cycle) happens
  on the first cycle at which the controller's CoM estimate is outside the anchor foot's
  true corners projected along gravity, and at least one happens with that foot on the
  tilted board (sole tilt >= 3 deg). (The controller's model equals the plant, so its CoM
  estimate is the true CoM to 1e-12 m; the log's corners are the true ones, stored as
  float32, so "inside" on the cycle before is judged to 10 um.)
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from compliant_walk.controller.static_gait.com_trajectory import com_outside_foot
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

HALF_LENGTH_M, HALF_WIDTH_M = 0.125, 0.075
COM_HEIGHT_M = 0.76
JUMP_M = 0.02
LOG_PRECISION_M = 1e-5  # the log stores positions as float32: 10 um at 0.3 m


def sole(roll_deg: float, pitch_deg: float, centre=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(4, 3) corners of a sole in cyclic order, tilted by roll about x then pitch about y [m]."""
    cr, sr = math.cos(math.radians(roll_deg)), math.sin(math.radians(roll_deg))
    cp, sp = math.cos(math.radians(pitch_deg)), math.sin(math.radians(pitch_deg))
    rot = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]]) @ np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    local = [(1, 1), (1, -1), (-1, -1), (-1, 1)]
    return np.array([np.asarray(centre) + rot @ np.array([dx * HALF_LENGTH_M, dy * HALF_WIDTH_M, 0.0])
                     for dx, dy in local])


SOLES = {"flat": sole(0.0, 0.0), "pitched-5deg": sole(0.0, 5.0), "rolled-5deg": sole(5.0, 0.0),
         "rolled-and-pitched": sole(4.0, -3.0, centre=(0.3, -0.1, 0.05))}


def edge_probes(corners: np.ndarray, offset_m: float) -> list[np.ndarray]:
    """CoM points 0.76 m above the sole, ``offset_m`` outside (+) or inside (-) the middle of
    each edge of the sole's horizontal projection."""
    xy = corners[:, :2]
    centre = xy.mean(axis=0)
    probes = []
    for k in range(4):
        mid = 0.5 * (xy[k] + xy[(k + 1) % 4])
        edge = xy[(k + 1) % 4] - xy[k]
        normal = np.array([edge[1], -edge[0]]) / np.linalg.norm(edge)
        normal *= np.sign(normal @ (mid - centre))  # pointing out of the sole
        p = mid + offset_m * normal
        probes.append(np.array([p[0], p[1], corners[:, 2].mean() + COM_HEIGHT_M]))
    return probes


@pytest.mark.parametrize("name", list(SOLES))
def test_a_com_1_mm_inside_the_soles_projection_along_gravity_is_not_outside(name):
    for com in edge_probes(SOLES[name], -0.001):
        assert not com_outside_foot(com, SOLES[name]), f"{name}: {com} is 1 mm inside"


@pytest.mark.parametrize("name", list(SOLES))
def test_a_com_1_mm_outside_the_soles_projection_along_gravity_is_outside(name):
    for com in edge_probes(SOLES[name], 0.001):
        assert com_outside_foot(com, SOLES[name]), f"{name}: {com} is 1 mm outside"


def test_on_a_5_degree_sole_a_com_above_it_along_gravity_is_inside_though_the_soles_frame_says_outside():
    """A CoM 0.10 m ahead of the centre of a sole pitched 5 deg nose-down, 0.76 m up: above the
    sole along gravity (its projection reaches 0.1245 m); in the sole's frame it sits at
    0.10 cos 5 + 0.76 sin 5 = 0.166 m, beyond the 0.125 m half-length. The switch must not fire."""
    corners = sole(0.0, 5.0)
    com = np.array([0.10, 0.0, COM_HEIGHT_M])
    tilt = math.radians(5.0)
    along_sole = com[0] * math.cos(tilt) + com[2] * math.sin(tilt)
    assert along_sole > HALF_LENGTH_M, "the case must be outside in the sole's own frame"
    assert not com_outside_foot(com, corners)
    assert com_outside_foot(np.array([0.126, 0.0, COM_HEIGHT_M]), corners)


def outside_distance(point_xy: np.ndarray, polygon_xy: np.ndarray) -> float:
    """m: how far ``point_xy`` lies outside a convex polygon (negative inside), computed here."""
    centre = polygon_xy.mean(axis=0)
    worst = -np.inf
    for k in range(len(polygon_xy)):
        a, b = polygon_xy[k], polygon_xy[(k + 1) % len(polygon_xy)]
        edge = b - a
        normal = np.array([edge[1], -edge[0]]) / np.linalg.norm(edge)
        normal *= np.sign(normal @ (0.5 * (a + b) - centre))
        worst = max(worst, float(normal @ (point_xy - a)))
    return worst


def test_in_the_quasi_dynamic_walk_along_the_board_the_switch_fires_on_the_first_cycle_outside_the_foot():
    result = simulate(load_scenario("rocker-along").with_steps(5))
    assert result.error is None and not result.fell
    log = result.log
    desired = log["com_desired"] + log["support_origin_world"]       # the desired CoM in the world
    estimated = log["com_estimated"] + log["support_origin_world"]   # the controller's CoM, in the world
    jumps = np.flatnonzero(np.linalg.norm(np.diff(desired[:, :2], axis=0), axis=1) > JUMP_M) + 1
    assert len(jumps) >= 4, f"expected a switch in most of the 5 transfers, found {len(jumps)}"
    tilted = 0
    for i in jumps:
        corners = log["corner_pos_world"][i]
        feet = (corners[:4], corners[4:])
        target = int(np.argmin([np.linalg.norm(desired[i, :2] - f[:, :2].mean(axis=0)) for f in feet]))
        anchor = 1 - target
        polygon = feet[anchor][:, :2]
        t = log["time"][i]
        assert log["support"][i] == 0, f"t = {t:.3f} s: the switch fired outside double support"
        assert outside_distance(estimated[i, :2], polygon) > 0.0, f"t = {t:.3f} s: fired with the CoM still on the foot"
        before = outside_distance(estimated[i - 1, :2], log["corner_pos_world"][i - 1, 4 * anchor:4 * anchor + 4, :2])
        assert before <= LOG_PRECISION_M, f"t = {t:.3f} s: fired late, the CoM left the foot a cycle earlier"
        tilted += bool(np.abs(log["sole_rpy_deg"][i, anchor, :2]).max() >= 3.0)
    assert tilted >= 1, "no switch happened with the loaded foot on the tilted board"
