"""The dynamic gait on terrain, blind: ``step-up-dynamic`` (5 cm), ``step-down-dynamic`` (5 cm), ``rocker-across-dynamic``.

What is asserted is what was measured to work (README, docs/design.md "Dynamic gait on
terrain"): the step-up walk ends standing on the platform, judged by true heights (every
sole corner at the platform's 5 cm within 3 mm, 5 cm beyond the edge, loaded; the true CoM
risen by 5 cm within 1 cm); the rocker-board walk (the gait's own 0.4 m steps, with its
scenario's lift, timing and controller values) does not fall, tips the board limit to limit
and ends on the floor beyond it, its true CoM 5.31 m forward (2 cm), also where the board
was measured to fall before those values, and with a lighter robot and joint noise. With the
mode's own lift, timing and controller values the 0.4 m board walk falls at every position
measured; that run is asserted to end with a result, the fall and its feet on the board. The swing's
climb is checked on the trajectory itself, the early-touchdown re-plan on the DCM plan's
rows and the late-touchdown wait on the sequencer's clock.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from compliant_walk.analysis.metrics import summarize
from compliant_walk.controller.swing.swing_trajectory import SwingTrajectory
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate
from found_before import AS_FOUND

HEIGHT_TOL_M = 0.003
BEYOND_EDGE_M = 0.05
CORNER_LOAD_MIN_N = 20.0
COM_RISE_TOL_M = 0.01


def test_the_dynamic_walk_up_a_blind_5_cm_step_with_its_own_0_4_m_steps_ends_standing_on_the_platform():
    scenario = load_scenario("step-up-dynamic")
    assert scenario.gait.mode == "dynamic" and scenario.terrain.step.height == 0.05
    assert scenario.gait.step_length_m == 0.4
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


@pytest.mark.slow
def test_a_10_percent_heavier_robot_walks_up_the_5_cm_step_with_the_0_7_s_single_support():
    """Mass x 1.1 with 0.003 rad of joint noise: with the mode's 0.6 s single support it fell at every
    edge between the footholds (README, docs/design.md "A fast dynamic gait")."""
    scenario = load_scenario("step-up-dynamic")
    scenario = dataclasses.replace(scenario, plant=dataclasses.replace(scenario.plant, mass_scale=1.1, joint_noise=0.003),
                                   sim=dataclasses.replace(scenario.sim, seed=4))
    result = simulate(scenario)
    assert result.error is None and not result.fell and result.steps_completed == scenario.gait.steps, result.fall_time


def test_the_dynamic_walk_down_a_blind_5_cm_step_with_its_own_0_4_m_steps_ends_standing_on_the_lower_floor():
    """``step-down-dynamic``: every sole corner at the lower floor's -5 cm within 3 mm, 5 cm
    beyond the edge, loaded (>= 20 N); the true CoM down by 5 cm within 1 cm."""
    scenario = load_scenario("step-down-dynamic")
    step = scenario.terrain.step
    assert scenario.gait.mode == "dynamic" and step.height == -0.05 and scenario.gait.step_length_m == 0.4
    result = simulate(scenario)
    assert result.error is None and not result.fell, result.fall_time
    assert result.steps_completed == scenario.gait.steps
    log = result.log
    corners = np.asarray(log["corner_pos_world"])[-1]
    assert np.abs(corners[:, 2] - step.height).max() <= HEIGHT_TOL_M, corners[:, 2]
    assert corners[:, 0].min() >= step.position + BEYOND_EDGE_M
    assert np.asarray(log["corner_force_true"])[-1].min() >= CORNER_LOAD_MIN_N
    com = np.asarray(log["com_true_world"])
    assert abs(com[-1, 2] - com[0, 2] - step.height) <= COM_RISE_TOL_M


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
    com = np.asarray(result.log["com_true_world"])
    travel = com[-1, :2] - com[0, :2]  # measured 5.311 m forward, 0.2 cm sideways
    assert scenario.gait.step_length_m == 0.4
    assert travel[0] == pytest.approx(5.31, abs=0.02) and abs(travel[1]) <= 0.03, travel


def test_the_rocker_board_at_the_gaits_own_step_length_falls_with_the_modes_own_values():
    """The 0.4 m board walk with the mode's own lift, timing and controller values (the
    `dynamic` scenario's, on the same board) falls on the board (README): the run ends with a
    result, not a traceback, and the fall is the robot's on the board: a foot reached it
    (measured: the right foot's centre at 2.09 m, the board 1.4-2.6 m; the feet then slide back
    off its near end as it falls)."""
    scenario = load_scenario("rocker-across-dynamic")
    mode = load_scenario("dynamic")
    gait = dataclasses.replace(mode.gait, step_length_m=0.4, steps=6)
    result = simulate(dataclasses.replace(scenario, gait=gait, controller=mode.controller))
    assert result.error is None and len(result.log["time"]) > 0
    assert result.fell, "the mode's own values walked across the board: the README says they fall"
    board = scenario.terrain.rocker
    feet_x = np.asarray(result.log["corner_pos_world"]).reshape(-1, 2, 4, 3)[:, :, :, 0].mean(axis=2)
    farthest = feet_x.max()
    assert abs(farthest - board.position[0]) < 0.5 * board.length, farthest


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


def _dcm_gait():
    from compliant_walk.controller.dcm.dcm_gait import DcmGait
    from compliant_walk.controller.planning.gait_sequencer import GaitSequencer

    scenario = load_scenario("dynamic")
    sequencer = GaitSequencer(dataclasses.replace(scenario.gait, steps=4))
    return sequencer, DcmGait(sequencer, scenario.controller, 62.25, 9.81, 0.002)


@pytest.mark.parametrize(("double_support_s", "ramp_s", "expected_s"),
                         [(0.15, 0.9, 0.072), (0.1, 0.9, 0.047), (0.2, 0.9, 0.097), (0.15, 0.05, 0.05)])
def test_the_hold_after_an_early_touchdown_waits_before_the_leaving_ramp(double_support_s, ramp_s, expected_s):
    """Each ramp lasts min(contact_ramp_s, half the double support) [s]: where the landing and the
    leaving ramps meet (the dynamic gait's 0.9 s ramp setting) the clock waits 1.5 periods (3 ms)
    before the leaving ramp; with 0.05 s ramps in a 0.15 s double support the landing ramp ends
    50 ms before the leaving one begins, and it waits there (1e-12 s)."""
    from compliant_walk.controller.dcm.dcm_gait import DcmGait
    from compliant_walk.controller.planning.gait_sequencer import GaitSequencer

    scenario = load_scenario("dynamic")
    gait = dataclasses.replace(scenario.gait, steps=4, double_support_s=double_support_s)
    sequencer = GaitSequencer(gait)
    config = scenario.controller.with_flat(contact_ramp_s=ramp_s)
    dcm = DcmGait(sequencer, config, 62.25, 9.81, 0.002)
    sequencer.start_phase(2, 1.5)  # the walk's second double support
    assert sequencer.phase.duration_s == pytest.approx(double_support_s)
    assert dcm.hold_point_s() == pytest.approx(expected_s, abs=1e-12)
    off = DcmGait(sequencer, config.with_flat(dcm_hold_before_leaving=False), 62.25, 9.81, 0.002)
    assert off.hold_point_s() == pytest.approx(min(ramp_s, 0.5 * double_support_s), abs=1e-12)


def test_after_an_early_touchdown_the_dcm_reference_goes_on_from_where_it_stood_in_the_plans_time():
    """A single support cut 0.12 s short: the double support's piece starts at the single
    support's reference at the touchdown (no jump), lasts 0.12 s longer and ends where the
    planned one did; the sequencer's double support is held that long with both feet loaded,
    before the leaving foot's ramp begins (``dcm_hold_before_leaving``)."""
    from compliant_walk.controller.dcm import dcm_plan as dp

    sequencer, gait = _dcm_gait()
    table, omega = gait.table, gait.omega_per_s
    planned_ds = table[2:3].copy()
    t_ss, t_ds, early = table[1].duration, table[2].duration, 0.12
    sequencer.start_phase(1, 0.8)
    gait._phase_changed(1, 0.8)
    sequencer.start_phase(2, 0.8 + t_ss - early)  # the touchdown, early
    gait._phase_changed(2, 0.8 + t_ss - early)
    at_touchdown, ds_start, ds_end, planned_end = (dp.new_dcm_reference() for _ in range(4))
    dp.plan_reference(table, 1, t_ss - early, omega, at_touchdown)
    dp.plan_reference(table, 2, 0.0, omega, ds_start)
    dp.plan_reference(table, 2, t_ds + early, omega, ds_end)
    dp.plan_reference(planned_ds, 0, t_ds, omega, planned_end)
    for key in ("xi", "xi_dot", "com", "com_vel"):  # no jump
        assert np.allclose(getattr(ds_start[0], key)[:2], getattr(at_touchdown[0], key)[:2], atol=1e-12), key
    assert np.allclose(ds_end[0].xi[:2], planned_end[0].xi[:2], atol=1e-12)
    assert abs(table[2].duration - (t_ds + early)) < 1e-12 and gait.early_touchdowns == 1
    start = sequencer.phase_start_s
    hold_at = gait.hold_point_s()  # 1.5 periods before the leaving foot's ramp: 0.075 - 0.003 s
    assert hold_at == pytest.approx(min(gait._ramp_s, t_ds - gait._ramp_s) - 0.003, abs=1e-12)
    for k in range(1, 200):  # the sequencer's clock stops there for 0.12 s, then runs on
        t = start + 0.002 * k
        sequencer.hold_back(gait._hold(t, t - start))
        assert abs(sequencer.elapsed_s(t) - max(min(t - start, hold_at), t - start - early)) < 1e-9


@pytest.mark.parametrize(("swing_up_m", "waits"), [(0.05, True), (0.005, False)])
def test_a_single_support_waits_for_a_swing_sole_still_above_the_stance_sole_for_at_most_0_15_s(swing_up_m, waits):
    from compliant_walk.controller.dcm.dcm_gait import LATE_TOUCHDOWN_MAX_S

    sequencer, gait = _dcm_gait()
    phase = sequencer.start_phase(1, 0.8)
    soles = np.zeros((2, 3))
    soles[int(phase.other), 2] = swing_up_m
    ended_s = None
    for k in range(1, 500):
        t = 0.8 + 0.002 * k
        hold = gait.wait_for_touchdown(t, 0.002, soles)
        if hold is not None:
            sequencer.hold_back(hold)
        if sequencer.update(t):
            ended_s = t - 0.8
            break
    expected = phase.duration_s + (LATE_TOUCHDOWN_MAX_S if waits else 0.0)
    assert ended_s == pytest.approx(expected, abs=0.005)


@pytest.mark.parametrize(("centre_x", "mass_scale", "joint_noise_rad"),
                         [(1.6, 1.0, 0.0), (1.8, 1.0, 0.0), (2.2, 1.0, 0.0), (2.4, 1.0, 0.0), (2.2, 0.9, 0.003)])
def test_the_dynamic_board_walk_tips_the_board_wherever_it_lies(centre_x, mass_scale, joint_noise_rad):
    """The shipped walk (0.4 m steps) with the board centre at 1.6 and 2.4 m, the ends of the
    positions measured (1.6-2.4 m every 2 cm, 41 of 41 walk; 2.0 m is the test above), at 1.8
    and 2.2 m, where it fell before its follow-ground swing and its heel-to-toe VRP (the board
    tipping with the stance sole 0.31 m past its axis), and at 2.2 m
    with a 10 % lighter robot and 0.003 rad of joint noise: every step walked, the board tipped
    at least once."""
    scenario = load_scenario("rocker-across-dynamic")
    board = dataclasses.replace(scenario.terrain.rocker, position=[centre_x, 0.0])
    plant = dataclasses.replace(scenario.plant, mass_scale=mass_scale, joint_noise=joint_noise_rad)
    scenario = dataclasses.replace(scenario, terrain=dataclasses.replace(scenario.terrain, rocker=board), plant=plant)
    result = simulate(scenario)
    assert result.error is None and not result.fell, result.fall_time
    assert result.steps_completed == scenario.gait.steps
    assert summarize(result)["board_tip_count"] >= 1


def test_a_heavy_half_set_draw_walks_the_board_with_the_momentum_at_1_2_and_a_6_cm_trigger(tmp_path):
    """The half set's draw 90 (seed 0; mass x 1.063, the trunk's CoM 1.2 cm back, a 270 Hz servo)
    walks the shipped board walk's 14 steps; with either value back at its former one (the swing
    momentum at 1.0 of the model's, the mode's 8 cm trigger) it falls after the board has tipped
    (measured: at 7.6 s either way, a stance foot turning 100 and 21 deg; docs/design.md, "The rocker
    board at the gait's own step length"). With the settings it was found with (tests/found_before.py):
    with today's the draw walks with the former values too."""
    from compliant_walk.scenarios import scenario_from_dict
    from suite_draws import half_draw

    data = half_draw(tmp_path, scenario="rocker-across-dynamic", index=90)
    assert data["plant"]["mass_scale"] == pytest.approx(1.0629, abs=1e-4)
    assert data["controller"]["dcm_swing_momentum"] == 1.2 and data["controller"]["recovery_trigger_m"] == 0.06
    outcomes = {}
    for name, change in (("shipped", {}), ("momentum 1.0", {"dcm_swing_momentum": 1.0}),
                         ("trigger 0.08", {"recovery_trigger_m": 0.08})):
        run = {**data, "controller": {**data["controller"], **AS_FOUND, **change}}
        result = simulate(scenario_from_dict(run))
        assert result.error is None
        outcomes[name] = result.fell
    assert outcomes == {"shipped": False, "momentum 1.0": True, "trigger 0.08": True}
