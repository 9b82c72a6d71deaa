"""The dynamic gait on terrain, blind: ``step-up-dynamic`` (3 cm) and ``rocker-across-dynamic`` (5 deg).

What is asserted is what was measured to work (README, docs/design.md "Dynamic gait on
terrain"): the step-up walk ends standing on the platform, judged by true heights (every
sole corner at the platform's 3 cm within 3 mm, 5 cm beyond the edge, loaded; the true CoM
risen by 3 cm within 1 cm); the rocker-board walk (0.25 m steps) does not fall, tips the
board limit to limit and ends on the floor beyond it. With the gait's own 0.4 m steps the
board walk falls at every position measured; that run is asserted only to end without a
crash. The swing's climb is checked on the trajectory itself.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from compliant_walk.analysis.metrics import summarize
from compliant_walk.controller.swing.swing_trajectory import SwingTrajectory
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

HEIGHT_TOL_M = 0.003
BEYOND_EDGE_M = 0.05
CORNER_LOAD_MIN_N = 20.0
COM_RISE_TOL_M = 0.01


def test_the_dynamic_walk_up_a_blind_3_cm_step_ends_standing_on_the_platform():
    scenario = load_scenario("step-up-dynamic")
    assert scenario.gait.mode == "dynamic" and scenario.terrain.step.height == 0.03
    result = simulate(scenario)
    assert result.error is None and not result.fell, result.fall_time
    assert result.steps_completed == scenario.gait.steps
    log, edge, platform = result.log, scenario.terrain.step.position, scenario.terrain.step.height
    corners = np.asarray(log["corner_pos_world"])[-1]
    assert np.abs(corners[:, 2] - platform).max() <= HEIGHT_TOL_M, corners[:, 2]
    assert corners[:, 0].min() >= edge + BEYOND_EDGE_M
    assert np.asarray(log["corner_force_true"])[-1].min() >= CORNER_LOAD_MIN_N
    com = np.asarray(log["com_true_world"])
    assert abs(com[-1, 2] - com[0, 2] - platform) <= COM_RISE_TOL_M


def test_the_dynamic_walk_across_a_blind_rocker_board_tips_it_and_walks_off_its_far_end():
    scenario = load_scenario("rocker-across-dynamic")
    board = scenario.terrain.rocker
    assert scenario.gait.mode == "dynamic" and board.max_slope_deg == 5.0
    result = simulate(scenario)
    assert result.error is None and not result.fell, result.fall_time
    assert result.steps_completed == scenario.gait.steps
    summary = summarize(result)
    assert summary["board_tip_count"] >= 1
    assert summary["board_angle_min_deg"] < -4.5 and summary["board_angle_max_deg"] > 4.5
    corners = np.asarray(result.log["corner_pos_world"])[-1]
    assert corners[:, 0].min() > board.position[0] + 0.5 * board.length and np.abs(corners[:, 2]).max() < 0.003


def test_the_rocker_board_at_the_gaits_own_step_length_ends_without_a_crash():
    """0.4 m steps fall on the board (README); the run must still end with a result, not a traceback."""
    scenario = load_scenario("rocker-across-dynamic")
    gait = dataclasses.replace(scenario.gait, step_length_m=0.4, steps=6)
    result = simulate(dataclasses.replace(scenario, gait=gait))
    assert result.error is None and len(result.log["time"]) > 0


def _swing(goal_z: float, climb_m: float) -> SwingTrajectory:
    return SwingTrajectory(t0_s=0.0, duration_s=0.6, start=np.array([-0.4, 0.25, -0.03]),
                           goal=np.array([0.4, 0.25, goal_z]), lift_height_m=0.06, horizontal_fraction=0.7,
                           start_roll_pitch=np.zeros(2), climb_clearance_m=climb_m)


def test_a_climbing_swing_rises_to_the_goal_height_before_it_moves_forward():
    climb, flat = _swing(0.0, 0.001), _swing(0.0, 0.0)
    times = np.linspace(0.0, 0.6, 601)
    pos = np.array([climb.at(t)[0] for t in times])
    moved = np.abs(pos[:, 0] - climb.start[0]) > 1e-9
    first = np.flatnonzero(moved)[0]
    assert pos[first, 2] >= climb.goal[2] + 0.001 - 1e-6, "no forward motion before the goal's height"
    assert pos[first:, 2].min() >= climb.goal[2] - 1e-9, "nor below it afterwards"
    assert np.allclose(climb.at(0.6)[0], climb.goal) and np.allclose(climb.at(0.6)[1], 0.0)
    assert np.abs(np.array([flat.at(t)[0][0] for t in times[1:60]]) - flat.start[0]).max() > 1e-4  # without: at once
    level = _swing(-0.03, 0.001)  # goal level with the start: the climb changes nothing
    assert all(np.array_equal(level.at(t)[0], _swing(-0.03, 0.0).at(t)[0]) for t in times)
