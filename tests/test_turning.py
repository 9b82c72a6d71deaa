"""Turning (docs/design.md, "Turning"): the footstep plan of a goal's yaw and of waypoints,
the swing IK with the hip yaw, the errors, and the shipped turn-in-place, from the TRUE
trunk and feet yaw."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from compliant_walk.analysis.metrics import summarize
from compliant_walk.cli import main
from compliant_walk.controller.kernels.rotations import rpy_to_matrix
from compliant_walk.controller.params.config import TURN_STEP_MAX_DEG, GaitParams
from compliant_walk.controller.params.footsteps import goal_footholds, turn_swings, waypoint_footholds, wrap_deg
from compliant_walk.controller.swing.swing_ik import LegIK, sole_ik_in_g_yaw
from compliant_walk.errors import ConfigError
from compliant_walk.robot import load_robot_model
from compliant_walk.scenarios import load_scenario
from compliant_walk.scenarios.loader import scenario_from_dict
from compliant_walk.sim.closed_loop import simulate

WIDTH_M = 0.30
YAW_TOL_DEG = 5.0  # the requirement: 90 deg turned within 5 deg


def _feet_after(positions, yaws, sides):
    """Each foot's pose after every swing: (K, 2, 3) x, y [m], yaw [rad]."""
    feet = np.array([[0.0, WIDTH_M / 2, 0.0], [0.0, -WIDTH_M / 2, 0.0]])
    out = []
    for p, yaw, side in zip(positions, yaws, sides, strict=True):
        feet[int(side)] = (p[0], p[1], yaw)
        out.append(feet.copy())
    return np.array(out)


@pytest.mark.parametrize("turn_deg, step_deg", [(90.0, 15.0), (-90.0, 22.5), (180.0, 30.0), (10.0, 15.0)])
def test_a_turn_in_place_alternates_keeps_the_feet_within_a_turn_step_and_ends_side_by_side(turn_deg, step_deg):
    positions, yaws, sides = waypoint_footholds([(0.0, 0.0, turn_deg)], 0.2, WIDTH_M, step_deg)
    assert len(sides) == turn_swings(turn_deg, step_deg) == math.ceil(abs(turn_deg) / step_deg - 1e-9) + 1
    assert all(a != b for a, b in zip(sides, sides[1:], strict=False)), "feet alternate"
    assert int(sides[0]) == (0 if turn_deg > 0 else 1), "the foot on the side of the turn leads"
    feet = _feet_after(positions, yaws, sides)
    assert np.all(np.degrees(np.abs(feet[:, 0, 2] - feet[:, 1, 2])) <= step_deg + 1e-9)
    for pose in feet:  # every foot on the circle of radius w/2 about the start's midpoint
        np.testing.assert_allclose(np.hypot(pose[:, 0], pose[:, 1]), WIDTH_M / 2, atol=1e-12)
    end = feet[-1]
    np.testing.assert_allclose(np.degrees(end[:, 2]), turn_deg, atol=1e-9)
    np.testing.assert_allclose(end[:, :2].mean(axis=0), 0.0, atol=1e-12)
    left_of = np.array([-math.sin(end[0, 2]), math.cos(end[0, 2])])  # the left foot to the left of the heading
    assert (end[0, :2] - end[1, :2]) @ left_of == pytest.approx(WIDTH_M)


def test_waypoints_walk_each_side_of_a_square_in_its_own_heading_and_turn_at_the_corners():
    square = [(1.0, 0.0, 90.0), (1.0, 1.0, 180.0), (0.0, 1.0, -90.0), (0.0, 0.0, -90.0)]
    positions, yaws, sides = waypoint_footholds(square, 0.2, WIDTH_M, 15.0)
    assert all(a != b for a, b in zip(sides, sides[1:], strict=False)), "feet alternate"
    feet = _feet_after(positions, yaws, sides)
    assert np.all(np.degrees(np.abs(np.diff(feet[:, :, 2], axis=1))) <= 15.0 + 1e-9)
    step = np.linalg.norm(np.diff(positions[:, :2], axis=0), axis=1)
    assert step.max() <= math.hypot(0.2, WIDTH_M) + 1e-9
    np.testing.assert_allclose(feet[-1, :, :2].mean(axis=0), (0.0, 0.0), atol=1e-12)
    assert wrap_deg(math.degrees(feet[-1, 0, 2])) == pytest.approx(-90.0)
    # a first waypoint without a turn is the plan of goal_footholds, unchanged
    straight, _, straight_sides = waypoint_footholds([(0.4, 0.1, 0.0)], 0.2, WIDTH_M, 15.0)
    old, old_sides = goal_footholds((0.4, 0.1), 0.2, WIDTH_M)
    np.testing.assert_allclose(straight, old)
    assert straight_sides == old_sides


def test_the_swing_ik_with_the_hip_yaw_puts_the_sole_where_asked():
    model = load_robot_model()
    data = mujoco.MjData(model)
    ik = LegIK(model, "left")
    assert ik.yaw_through_hip
    trunk_rot = rpy_to_matrix(0.02, -0.03, 0.4)
    goal, rpy = np.array([0.05, 0.12, -0.68]), np.array([0.01, 0.02, 0.65])
    q = np.empty(5)
    hip_yaw = sole_ik_in_g_yaw(goal, rpy, trunk_rot, ik.hip_in_trunk_m, ik.sole_in_foot_m, ik.thigh_m, ik.shank_m,
                               ik.max_reach_m, q)
    assert hip_yaw == pytest.approx(0.25, abs=0.03)
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, trunk_rot.ravel())
    data.qpos[:] = 0.0
    data.qpos[3:7] = quat
    joints = [model.joint(f"left_{n}").qposadr[0] for n in ("hip_yaw", "hip_roll", "hip_pitch", "knee",
                                                            "ankle_pitch", "ankle_roll")]
    data.qpos[joints] = (hip_yaw, *q)
    mujoco.mj_kinematics(model, data)
    # five joints below the hip yaw set the ankle point and two angles of the sole: with the trunk tilted,
    # the sole's third angle is off by what the hip yaw (taken as the sole's yaw in the trunk) leaves over
    np.testing.assert_allclose(data.site("left_sole_centre").xpos, goal, atol=2e-4)
    np.testing.assert_allclose(data.body("left_foot").xmat.reshape(3, 3), rpy_to_matrix(*rpy), atol=5e-3)


def test_a_goal_yaw_with_the_hip_yaw_locked_is_an_error_naming_both_keys_and_the_file(tmp_path, capsys):
    path = tmp_path / "locked.toml"
    path.write_text('name = "locked"\n[gait]\ngoal = [0.0, 0.0, 90.0]\n')
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "gait.goal" in err and "plant.lock_hip_yaw" in err and "locked.toml" in err and not out.exists()
    path.write_text('name = "locked"\n[gait]\ngoal = [[1.0, 0.0, 0.0], [1.0, 0.0, 45.0]]\n')
    assert main(["run", str(path), "--out", str(out)]) == 2
    assert "plant.lock_hip_yaw" in capsys.readouterr().err and not out.exists()


@pytest.mark.parametrize("text, key, words", [
    ("[gait]\nturn_step = 50.0", "gait.turn_step", f"[1.0, {TURN_STEP_MAX_DEG}] deg"),
    ("[gait]\ngoal = []", "gait.goal", "empty"),
    ("[controller]\ndrive_hip_yaw = true", "controller.drive_hip_yaw", "plant.lock_hip_yaw"),
    ("[gait]\ngoal = [[1.0, 0.0, 0.0], [1.0, 0.0]]", "gait.goal[1]", "3 numbers"),
])
def test_bad_turning_keys_are_clear_errors(tmp_path, text, key, words):
    path = tmp_path / "bad.toml"
    path.write_text(text + "\n")
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    assert info.value.key == key and words in str(info.value) and "bad.toml" in str(info.value)


def test_a_turning_plan_needs_the_hip_yaw_driven_and_the_scenario_drives_it_where_free():
    from compliant_walk.controller.controller import CompliantWalkController

    gait = GaitParams(goal=(0.0, 0.0, 45.0), steps=turn_swings(45.0, 15.0))
    with pytest.raises(ValueError, match="drive_hip_yaw"):
        CompliantWalkController(gait, warm_up=False)
    free = scenario_from_dict({"gait": {"goal": [0.0, 0.0, 45.0]}, "plant": {"lock_hip_yaw": False}})
    assert free.controller.torques.drive_hip_yaw and free.gait.steps == 4
    assert not scenario_from_dict({"gait": {"steps": 2}}).controller.torques.drive_hip_yaw


def test_turn_in_place_turns_90_deg_within_5_deg_measured_on_the_true_trunk_and_feet():
    scenario = load_scenario("turn-in-place")
    result = simulate(scenario)
    summary = summarize(result)
    assert result.error is None and not result.fell and result.steps_completed == scenario.gait.steps
    assert summary["yaw_error_deg"] <= YAW_TOL_DEG, f"trunk {summary['yaw_error_deg']:.1f} deg off 90"
    assert summary["feet_yaw_error_deg"] <= YAW_TOL_DEG, f"a foot {summary['feet_yaw_error_deg']:.1f} deg off 90"
    assert summary["goal_error"] < 0.03, "turned in place, about the start's midpoint"


def test_walk_square_walks_a_1_m_square_by_waypoints_and_ends_within_5_cm_of_the_start():
    scenario = load_scenario("walk-square")
    assert len(scenario.gait.route) == 4 and scenario.gait.goal[:2] == (0.0, 0.0)
    result = simulate(scenario)
    summary = summarize(result)
    assert result.error is None and not result.fell and result.steps_completed == scenario.gait.steps
    assert summary["goal_error"] < 0.05, f"ended {summary['goal_error'] * 100:.1f} cm from the start (limit 5 cm)"
    assert summary["yaw_error_deg"] <= YAW_TOL_DEG and summary["feet_yaw_error_deg"] <= YAW_TOL_DEG
    com = result.log["com_true_world"]
    origin = result.log["corner_pos_world"][0].mean(axis=0)
    assert com[:, 0].max() - origin[0] > 0.9 and com[:, 1].max() - origin[1] > 0.9, "it went round the square"


def test_with_the_hip_yaw_driven_the_stance_hips_share_the_trunk_yaw_moment_and_damp_in_the_heading_frame():
    """The shipped (1d) kernel, cycle_torques, with the trunk's yaw reference of TrunkYawReference
    halfway through a swing's turn (eq. (6) on its own is test_regulator_and_torques.py's)."""
    from compliant_walk.controller.estimation.estimation import KinematicState
    from compliant_walk.controller.torques.joint_torques import cycle_torques, eq6_into, torque_gains, torque_record
    from compliant_walk.controller.torques.turning import TrunkYawReference

    rng = np.random.default_rng(7)
    nv, active, dof_adr = 18, np.arange(12), np.arange(6, 18)
    jac, forces, com_jac = rng.normal(0, 0.3, (8, 3, nv)), rng.normal(0, 80.0, (8, 3)), rng.normal(0, 0.3, (3, nv))
    q, qd = rng.normal(0, 0.3, 12), rng.normal(0, 1.0, 12)
    rpy, rate = np.array([0.01, -0.02, 1.2]), np.array([0.3, -0.2, 0.1])
    forces[:, 2] = fz = rng.uniform(10, 200, 8)
    state = KinematicState(nv)
    state.trunk_rpy[:], state.trunk_rate[:], state.joint_pos[:], state.joint_vel[:] = rpy, rate, q, qd
    state.jacobians[:8], state.jacobians[8] = jac, com_jac
    layout = torque_record(active, dof_adr, nv, 5.0, True, 300.0, 30.0)
    trunk_yaw = TrunkYawReference()
    trunk_yaw.swing(1.0, 2.0, 1.6, 1.6)  # from 0 at t = 1 s to 1.6 rad at 3 s
    yaw_ref = trunk_yaw.at(2.0)
    assert yaw_ref == pytest.approx(0.8, abs=1e-12), "halfway through the cubic: halfway to the end"
    eq6 = np.zeros(12)
    eq6_into(eq6, jac, forces, active, dof_adr, qd, 5.0)
    for swing in (-1, 0):
        supporting = np.ones(8, bool) if swing < 0 else np.repeat([False, True], 4)
        tau = np.full(12, np.nan)
        cycle_torques(tau, layout, torque_gains(300.0, 30.0, 200.0, 5.0), state.record, state.jacobians, forces,
                      supporting, swing, 0.0, yaw_ref)
        c, s = math.cos(rpy[2]), math.sin(rpy[2])
        heading_rate = np.array([c * rate[0] + s * rate[1], -s * rate[0] + c * rate[1]])
        moment = -300.0 * rpy[:2] - 30.0 * heading_rate
        moment_z = -300.0 * (rpy[2] - 0.8) - 30.0 * rate[2]
        loads = np.array([fz[:4] @ supporting[:4], fz[4:] @ supporting[4:]])
        expected = eq6.copy()
        for side in (0, 1):
            share = loads[side] / loads.sum()
            expected[6 * side + 1:6 * side + 3] -= share * moment
            if side != swing:
                expected[6 * side] -= share * moment_z
        np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-9)


@pytest.mark.parametrize("mode", ["dynamic", "quasi-dynamic"])
def test_the_dynamic_and_quasi_dynamic_gaits_turn_90_deg_in_place_within_5_deg(mode):
    scenario = scenario_from_dict({"name": f"turn-{mode}", "gait": {"mode": mode, "goal": [0.0, 0.0, -90.0],
                                                                    "turn_step": 45.0},
                                   "plant": {"lock_hip_yaw": False}})
    result = simulate(scenario)
    summary = summarize(result)
    assert result.error is None and not result.fell and result.steps_completed == scenario.gait.steps == 3
    assert summary["yaw_error_deg"] <= YAW_TOL_DEG and summary["feet_yaw_error_deg"] <= YAW_TOL_DEG
    assert summary["goal_error"] < 0.03


@pytest.mark.parametrize("turn_step, yaw", [(1.0, 3.0), (45.0, 180.0)])
def test_the_bounds_of_turn_step_walk_in_the_static_gait(turn_step, yaw):
    """Every accepted turn_step turns: its two ends (a 60 deg step left a sole 22.5 deg off at 180 deg)."""
    scenario = scenario_from_dict({"name": "turn-bound", "gait": {"goal": [0.0, 0.0, yaw], "turn_step": turn_step},
                                   "plant": {"lock_hip_yaw": False}})
    result = simulate(scenario)
    summary = summarize(result)
    assert result.error is None and not result.fell and result.steps_completed == scenario.gait.steps
    assert summary["yaw_error_deg"] <= YAW_TOL_DEG and summary["feet_yaw_error_deg"] <= YAW_TOL_DEG
