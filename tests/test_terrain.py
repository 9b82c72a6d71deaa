"""Terrain lives in the plant only: the rocker board's physics, the controller's blindness
to it, and blind walks across and along the board (steps: tests/test_steps.py)."""

from __future__ import annotations

import dataclasses
import inspect
import math

import mujoco
import numpy as np
import pytest

from compliant_walk.analysis.metrics import summarize
from compliant_walk.cli import main
from compliant_walk.controller.controller import CompliantWalkController
from compliant_walk.controller.interface.types import SensorReading
from compliant_walk.plant.plant import MujocoPlant
from compliant_walk.plant.terrain import BOARD_HINGE, add_rocker, board_geometry
from compliant_walk.robot import load_robot_model
from compliant_walk.scenarios import load_scenario
from compliant_walk.scenarios.terrain import RockerSpec
from compliant_walk.sim.closed_loop import RunResult, plant_options, simulate, terrain_of
from compliant_walk.sim.standing_pose import standing_pose


def _board_world(with_weight_at_x: float | None) -> tuple[mujoco.MjModel, mujoco.MjData, int]:
    """A board alone on the floor, optionally with a 30 kg block dropped on it."""
    spec = mujoco.MjSpec()
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5, 5, 0.1], conaffinity=1)
    add_rocker(spec, board_geometry(RockerSpec(position=(0.0, 0.0))))
    if with_weight_at_x is not None:
        block = spec.worldbody.add_body(pos=[with_weight_at_x, 0.0, 0.2])
        block.add_freejoint()
        block.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.05, 0.05, 0.05], mass=30.0, contype=1, conaffinity=0)
    model = spec.compile()
    data = mujoco.MjData(model)
    return model, data, model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, BOARD_HINGE)]


def test_unloaded_board_rests_at_its_limit():
    model, data, adr = _board_world(None)
    data.qpos[adr] = math.radians(0.5)  # nearly level, tipped a little toward +x
    for _ in range(3000):
        mujoco.mj_step(model, data)
    # the board's centre of mass sits above the hinge: it falls to its limit and stays (0.8 deg soft limit)
    assert math.degrees(data.qpos[adr]) == pytest.approx(5.0, abs=0.8)
    assert abs(data.qvel[adr]) < 1e-3


def test_board_tips_under_a_weight_beyond_its_axis():
    model, data, adr = _board_world(with_weight_at_x=-0.4)  # the raised side, behind the axis
    data.qpos[adr] = math.radians(5.0)  # resting on its +x limit: -x side up
    for _ in range(3000):
        mujoco.mj_step(model, data)
    assert math.degrees(data.qpos[adr]) == pytest.approx(-5.0, abs=0.8)


def test_terrain_never_reaches_the_controller():
    # nothing in the controller's construction or cycle can carry terrain
    params = list(inspect.signature(CompliantWalkController.__init__).parameters)
    # warm_up, steerable: bools; limits: SafetyLimits, numbers only; robot: RobotNames, names only
    assert params == ["self", "gait", "config", "model", "control_period_s", "warm_up", "limits", "robot",
                      "steerable"]
    assert list(inspect.signature(CompliantWalkController.step).parameters) == ["self", "reading"]
    assert {f.name for f in dataclasses.fields(SensorReading)} == {
        "time_s", "joint_pos_rad", "joint_vel_rad_s", "joint_torque_nm", "imu_quat_wxyz", "imu_gyro_rad_s"}
    # the controller's model is the robot alone, never the plant's model with the board
    robot = load_robot_model()
    scenario = load_scenario("rocker-across")
    plant = MujocoPlant(plant_options(scenario), terrain=terrain_of(scenario)[0])
    assert plant.model.nbody == robot.nbody + 1  # the board
    seen = []
    original = CompliantWalkController.__init__

    def spy(self, gait, config=None, model=None, control_period_s=0.002, warm_up=True, **named):
        seen.append(model)
        original(self, gait, config, model, control_period_s, warm_up, **named)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(CompliantWalkController, "__init__", spy)
        simulate(dataclasses.replace(scenario, sim=dataclasses.replace(scenario.sim, duration=0.01)))
    assert seen and seen[0].nbody == robot.nbody and seen[0] is not plant.model


def test_same_start_on_flat_ground_and_before_the_board_gives_the_same_torques():
    flat, rocker = load_scenario("level"), load_scenario("rocker-across")
    torques = []
    for scenario in (flat, rocker):
        plant = MujocoPlant(plant_options(scenario), terrain=terrain_of(scenario)[0])
        plant.reset(*standing_pose(plant.model, scenario.gait.step_width_m, scenario.controller.com_plan.height_m))
        controller = CompliantWalkController(scenario.gait, scenario.controller, model=load_robot_model())
        torques.append(controller.step(plant.read_sensors()))
    np.testing.assert_allclose(torques[0], torques[1], atol=1e-9)  # N m: the board is 0.4 m away, unseen


def _with_board_at(scenario, x: float, steps: int | None = None):
    rocker = dataclasses.replace(scenario.terrain.rocker, position=(x, 0.0))
    scenario = dataclasses.replace(scenario, terrain=dataclasses.replace(scenario.terrain, rocker=rocker))
    return scenario.with_steps(steps) if steps else scenario


END_TOL_M = 0.02  # m: where the true CoM ends, against the value measured on a 2-core x86-64 machine


def _ends(result: RunResult) -> tuple[np.ndarray, np.ndarray]:
    """The true CoM's travel from its start (x, y) [m] and the 8 true sole corners at the end (8, 3) [m]."""
    com = np.asarray(result.log["com_true_world"])
    return com[-1, :2] - com[0, :2], np.asarray(result.log["corner_pos_world"])[-1]


def _on_the_board(corners: np.ndarray, board: RockerSpec) -> bool:
    """Every corner above the floor (>= 1 cm) and both sole centres inside the board's extent
    along x (a sole may overhang its end)."""
    centres_x = np.array([corners[:4, 0].mean(), corners[4:, 0].mean()])
    return bool(corners[:, 2].min() >= 0.01 and np.all(np.abs(centres_x - board.position[0]) <= 0.5 * board.length))


def test_short_rocker_across_walk_tips_the_board_and_ends_standing_on_it():
    """6 steps with the board centre at 0.8 m: the board tips limit to limit, and the true CoM
    ends 1.12 m forward (measured 1.123 m; 2 cm), at most 1 cm sideways, both soles on the board."""
    scenario = _with_board_at(load_scenario("rocker-across"), 0.8, steps=6)
    result = simulate(scenario)
    summary = summarize(result)
    assert result.error is None and not result.fell, f"fell at {result.fall_time} s"
    assert result.steps_completed == 6
    assert summary["board_tip_count"] >= 1  # limit to limit (within 0.5 deg of each limit)
    assert summary["board_angle_min_deg"] < -4.5 and summary["board_angle_max_deg"] > 4.5
    travel, corners = _ends(result)
    assert travel[0] == pytest.approx(1.12, abs=END_TOL_M) and abs(travel[1]) <= 0.01, travel
    assert _on_the_board(corners, scenario.terrain.rocker), corners


def test_short_rocker_along_walk_climbs_and_rocks_the_board_and_ends_standing_on_it():
    """6 quasi-dynamic steps along the board centred at 0.8 m: it rocks limit to limit, the
    robot climbs above 4 cm, and the true CoM ends 1.20 m forward (measured 1.204 m; 2 cm),
    at most 2 cm sideways (measured 0.8 cm), both soles on the board."""
    scenario = _with_board_at(load_scenario("rocker-along"), 0.8, steps=6)
    result = simulate(scenario)
    summary = summarize(result)
    assert result.error is None and not result.fell, f"fell at {result.fall_time} s"
    assert result.steps_completed == 6
    assert summary["board_tip_count"] >= 1
    assert summary["max_terrain_height_reached"] > 0.04  # m: stood on the board, not beside it
    travel, corners = _ends(result)
    assert travel[0] == pytest.approx(1.20, abs=END_TOL_M) and abs(travel[1]) <= 0.02, travel
    assert _on_the_board(corners, scenario.terrain.rocker), corners


BOARD_CENTRES_M = (0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.15, 1.2)
TORQUE_JUMP_LIMIT = 0.05
"""The smooth-allocation requirement: no desired torque changes by more than 5 % of the
largest desired torque in one 2 ms cycle (the README's and the bench's budget)."""
_board_runs: dict[float, tuple[RunResult, dict]] = {}


def board_run(centre_x: float) -> tuple[RunResult, dict]:
    """The full rocker-across walk with the board centre at ``centre_x`` [m], simulated once
    per test session and shared by the two tests below (of the log only the first and last
    rows of the true CoM and the last of the sole corners are kept, and the summary)."""
    if centre_x not in _board_runs:
        result = simulate(_with_board_at(load_scenario("rocker-across"), centre_x))
        kept = {"com_true_world": np.asarray(result.log["com_true_world"])[[0, -1]],
                "corner_pos_world": np.asarray(result.log["corner_pos_world"])[-1:]}
        _board_runs[centre_x] = (dataclasses.replace(result, log=kept), summarize(result))
    return _board_runs[centre_x]


@pytest.mark.parametrize("centre_x", BOARD_CENTRES_M)
def test_blind_walk_crosses_the_board_wherever_it_lies(centre_x):
    """Footholds land on the axis, on the edges and between them as the board moves: no fall,
    all 10 steps, the board tips limit to limit, and the true CoM ends 1.90 m forward (3 cm;
    measured 1.88-1.92 m), at most 1.5 cm sideways (measured <= 1.0 cm), with the leading
    sole flat on the floor beyond the board (3 mm)."""
    result, summary = board_run(centre_x)
    assert result.error is None and not result.fell, f"fell at {result.fall_time} s"
    assert result.steps_completed == 10
    assert summary["board_tip_count"] >= 1
    travel, corners = _ends(result)
    assert travel[0] == pytest.approx(1.90, abs=0.03), f"the CoM went {travel[0]:.3f} m forward"
    assert abs(travel[1]) <= 0.015, f"the CoM drifted {travel[1]:.3f} m sideways"
    lead = corners[:4] if corners[:4, 0].mean() > corners[4:, 0].mean() else corners[4:]
    assert np.abs(lead[:, 2]).max() <= 0.003 and lead[:, 0].min() > centre_x + 0.6, lead  # the board is 1.2 m long


# measured on a 2-core x86-64 machine: the largest one-cycle change / the largest desired
# torque, and where in the walk it arises (docs/design.md, "Smoothing the corner forces")
_SLAM = ("in double support while the board slams into its stop ({rate}), which changes the support's "
         "velocity within a few cycles; [controller] support_filter_s = 0.04 meets 5 % there but lowers the "
         "push limits, so it is off")
_EDGE = ("at {t}, where the sole rests on the board's edge: the true corner forces ({true}) are far from the "
         "desired ({desired}), and the ankle-roll torque chatters cycle to cycle")
_JUMP_MISSES = {
    0.85: "6.6 % (5.4 of 81.9 N m), left hip roll at t = 15.49 s, " + _SLAM.format(rate="45 deg/s"),
    0.9: "5.8 % (4.7 of 80.5 N m), right ankle roll " + _EDGE.format(t="t = 25.94 s", true="right foot 0 N",
                                                                     desired="513 N"),
    1.05: "8.2 % (6.8 of 82.3 N m), right hip roll at t = 18.95 s, " + _SLAM.format(rate="66 deg/s"),
    1.1: "6.6 % (5.3 of 80.6 N m), left ankle roll " + _EDGE.format(t="t = 29.47 s", true="left foot 90 N",
                                                                    desired="516 N"),
}


def _jump_case(x: float):
    if x not in _JUMP_MISSES:
        return x
    return pytest.param(x, marks=pytest.mark.xfail(strict=True, reason=f"misses the 5 % requirement: {_JUMP_MISSES[x]}"))


@pytest.mark.parametrize("centre_x", [_jump_case(x) for x in BOARD_CENTRES_M])
def test_torque_jumps_stay_within_5_percent_wherever_the_board_lies(centre_x):
    """The largest one-cycle change of a desired torque is <= 5 % of the largest desired
    torque. Measured 4.1-4.5 % at 0.8, 0.95, 1.0, 1.15 and 1.2 m; the positions that miss are
    marked xfail(strict): the test fails if one starts to meet 5 % (then remove its mark) or
    if a position without a mark misses."""
    result, summary = board_run(centre_x)
    assert result.error is None and not result.fell, f"fell at {result.fall_time} s"
    jump, largest = summary["torque_jump_max"], summary["torque_max"]
    assert jump <= TORQUE_JUMP_LIMIT * largest, (
        f"a torque jumped {jump:.2f} N m in one cycle, {jump / largest:.1%} of {largest:.1f} N m (limit 5 %)")


@pytest.mark.parametrize("line, key", [
    ("length = -1.0", "terrain.length"),
    ("max_slope_deg = 45.0", "terrain.max_slope_deg"),
    ('axis = "diagonal"', "terrain.axis"),
    ("max_slope_deg = 10.0", "terrain.max_slope_deg"),  # the edge would hit the floor before 10 deg
])
def test_bad_rocker_values_exit_2_naming_the_key(tmp_path, capsys, line, key):
    path = tmp_path / "bad.toml"
    path.write_text(f'name = "bad"\n[terrain]\ntype = "rocker"\n{line}\n')
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert key in err and "bad.toml" in err
    assert not out.exists()
