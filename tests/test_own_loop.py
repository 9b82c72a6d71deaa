"""The controller in a loop of your own (README, "Your own loop"): ``read_sensors`` and
``standing_pose`` on a plain MjModel and MjData give the torques of ``simulate()``, bit for bit."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from compliant_walk import (
    CompliantWalkController,
    ControllerMode,
    GaitParams,
    SensorReading,
    load_scenario,
    read_sensors,
    robot_xml_path,
    simulate,
    standing_pose,
)
from compliant_walk.plant.plant import MujocoPlant
from compliant_walk.robot import load_robot_model
from compliant_walk.robot.adapter import robot_names
from compliant_walk.robot.description import load_robot
from compliant_walk.sim.closed_loop import plant_options
from test_robots import needs_robot_data, robot_toml


class CommandRecorder:
    """A LoopWatcher that keeps the torques the closed loop wrote to the plant's motors
    each cycle (float64, as the controller returned them: the plant here is ideal)."""

    def __init__(self):
        self.torques: list[np.ndarray] = []

    def attach(self, plant, controller) -> None:
        self.plant = plant

    def after_cycle(self, time_s: float) -> bool:
        self.torques.append(self.plant.data.ctrl[self.plant.motors].copy())
        return True


def simulated_torques(scenario) -> np.ndarray:
    recorder = CommandRecorder()
    result = simulate(scenario, watcher=recorder)
    assert result.error is None and not result.fell
    return np.array(recorder.torques)


def own_loop_torques(scenario, model: mujoco.MjModel, cycles: int) -> np.ndarray:
    """The loop of examples/own_loop.py, on ``scenario``'s gait and controller config."""
    desc = scenario.robot
    data = mujoco.MjData(model)
    controller = CompliantWalkController(scenario.gait, scenario.controller, model=load_robot_model(desc),
                                         robot=robot_names(desc))
    standing_pose(model, data, desc, gait=scenario.gait, config=scenario.controller)
    motors = [model.actuator(m).id for m in controller.names.motors]
    torques = []
    for _ in range(cycles):
        torque = controller.step(read_sensors(model, data, data.time, desc))
        data.ctrl[motors] = torque
        mujoco.mj_step(model, data, nstep=2)
        torques.append(torque.copy())
    return np.array(torques)


def shortened(name: str, steps: int):
    scenario = load_scenario(name)
    return dataclasses.replace(scenario, gait=dataclasses.replace(scenario.gait, steps=steps))


@pytest.mark.parametrize(("name", "steps"), [("level", 1), ("dynamic", 2)])
def test_a_loop_of_your_own_on_the_shipped_file_commands_the_torques_of_simulate_bit_for_bit(name, steps):
    scenario = shortened(name, steps)
    expected = simulated_torques(scenario)
    model = mujoco.MjModel.from_xml_path(str(robot_xml_path()))
    got = own_loop_torques(scenario, model, len(expected))
    assert len(expected) > 1000  # the walk, its steps and the settling stance
    np.testing.assert_array_equal(got, expected)  # exact: the same reading, pose and physics


def test_a_loop_of_your_own_on_a_described_robot_commands_the_torques_of_simulate_bit_for_bit(tmp_path):
    desc = load_robot(str(robot_toml(tmp_path)), scenario=None)
    scenario = dataclasses.replace(shortened("level", 1), robot=desc)
    expected = simulated_torques(scenario)
    got = own_loop_torques(scenario, load_robot_model(desc), len(expected))
    np.testing.assert_array_equal(got, expected)



@needs_robot_data
@pytest.mark.parametrize("name", ["talos-level", "g1-level"])
def test_a_loop_of_your_own_on_talos_and_the_g1_commands_the_torques_of_simulate_bit_for_bit(name):
    scenario = load_scenario(name)
    scenario = dataclasses.replace(scenario, sim=dataclasses.replace(scenario.sim, duration=0.5))  # 250 cycles
    expected = simulated_torques(scenario)
    got = own_loop_torques(scenario, load_robot_model(scenario.robot), len(expected))
    assert len(expected) == 250
    np.testing.assert_array_equal(got, expected)


def test_read_sensors_gives_the_plants_reading_in_arrays_of_its_own():
    plant = MujocoPlant(plant_options(load_scenario("level")))
    data = plant.data
    mujoco.mj_step(plant.model, data, nstep=5)  # off the initial state: velocities and torques nonzero
    reading = read_sensors(plant.model, data, data.time)
    expected = plant.read_sensors()
    assert reading.time_s == expected.time_s
    for field in ("joint_pos_rad", "joint_vel_rad_s", "joint_torque_nm", "imu_quat_wxyz", "imu_gyro_rad_s"):
        np.testing.assert_array_equal(getattr(reading, field), getattr(expected, field))
        assert not np.shares_memory(getattr(reading, field), data.sensordata)
    kept = reading.joint_pos_rad.copy()
    data.sensordata[:] = np.nan  # what a later mj_step (or a NaN in the buffer) does to MjData
    np.testing.assert_array_equal(reading.joint_pos_rad, kept)


def test_a_model_without_the_robots_sensors_is_a_model_error_naming_the_sensor():
    model = mujoco.MjModel.from_xml_string("<mujoco><worldbody><body><freejoint/><geom size='0.1'/></body>"
                                           "</worldbody></mujoco>")
    with pytest.raises(Exception, match="no sensor named 'left_hip_yaw_pos'"):
        read_sensors(model, mujoco.MjData(model), 0.0)


@pytest.mark.parametrize(("field", "value"), [("joint_pos_rad", np.zeros(10)), ("imu_quat_wxyz", np.zeros(3)),
                                              ("joint_vel_rad_s", np.zeros(12, dtype=np.float32)),
                                              ("imu_gyro_rad_s", [0.0, 0.0, 0.0])])
def test_a_sensor_reading_of_the_wrong_shape_or_type_is_refused_naming_the_field(field, value):
    good = dict(time_s=0.0, joint_pos_rad=np.zeros(12), joint_vel_rad_s=np.zeros(12), joint_torque_nm=np.zeros(12),
                imu_quat_wxyz=np.array([1.0, 0.0, 0.0, 0.0]), imu_gyro_rad_s=np.zeros(3))
    SensorReading(**good)
    with pytest.raises(ValueError, match=f"SensorReading.{field} must be a float64 numpy array"):
        SensorReading(**{**good, field: value})


def test_a_finished_walk_reset_with_its_clock_back_at_zero_walks_its_new_plan():
    """Reuse one controller: walk 1 step, reset with a 2-step plan, stamp the readings from 0 again."""
    model = mujoco.MjModel.from_xml_path(str(robot_xml_path()))
    data = mujoco.MjData(model)
    gait = GaitParams(steps=1)
    controller = CompliantWalkController(gait)
    standing_pose(model, data, gait=gait)
    motors = [model.actuator(m).id for m in controller.names.motors]

    def walk(t0_s: float) -> None:
        while not controller.finished and data.time - t0_s < 20.0:
            data.ctrl[motors] = controller.step(read_sensors(model, data, data.time - t0_s))
            mujoco.mj_step(model, data, nstep=2)

    walk(0.0)
    first_x = data.qpos[0]
    controller.reset(GaitParams(steps=2))
    walk(data.time)  # the new plan's clock starts at 0
    assert controller.finished and controller.mode is ControllerMode.NORMAL and controller.sensor_faults == 0
    # the trunk ends over the feet: 0.08 m ahead after the first plan (one 0.2 m step), 0.20 m
    # further after the second (two steps), measured; within 3 cm, standing at least 0.7 m high
    assert abs(first_x - 0.08) < 0.03 and abs(data.qpos[0] - first_x - 0.20) < 0.03 and data.qpos[2] > 0.7
