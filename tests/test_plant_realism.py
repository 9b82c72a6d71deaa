"""The ``[plant]`` realism keys: each changes the plant, as stated, and nothing else.

Each test builds the plant from a scenario (through ``sim.closed_loop.plant_options``) and
measures the effect on what the plant delivers or reports; the controller's model and
configuration stay the shipped ones. Short: tens of physics steps each.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from compliant_walk.controller.params.config import ControllerConfig
from compliant_walk.errors import ConfigError
from compliant_walk.plant.build import PlantOptions, whole_periods
from compliant_walk.plant.plant import MujocoPlant
from compliant_walk.plant.sensors import tilt_quaternion
from compliant_walk.robot import load_robot_model, names
from compliant_walk.scenarios import load_scenario
from compliant_walk.scenarios.key_docs import scenario_key_docs
from compliant_walk.scenarios.loader import scenario_from_dict
from compliant_walk.scenarios.schema import PlantSpec
from compliant_walk.sim.closed_loop import plant_options, simulate, terrain_of
from compliant_walk.sim.standing_pose import standing_pose

NEW_KEYS = ("torque_bandwidth_hz", "torque_delay_s", "torque_noise", "sensor_delay_s", "encoder_resolution",
            "gyro_bias", "imu_tilt_bias_deg", "joint_friction", "link_mass_noise", "ground_stiffness")
TORQUE = np.array([50.0, -40.0, 30.0, 60.0, -20.0, 10.0, -50.0, 40.0, -30.0, -60.0, 20.0, -10.0])  # [N m]


def plant_of(**plant) -> MujocoPlant:
    scenario = scenario_from_dict({"plant": plant})
    p = MujocoPlant(plant_options(scenario))
    p.reset(*standing_pose(p.model, scenario.gait.step_width_m, scenario.controller.com_plan.height_m))
    return p


def leg_dofs(model: mujoco.MjModel) -> list[int]:
    return [int(model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)]) for j in names.JOINTS]


def test_defaults_are_the_ideal_plant():
    """Unset, every key leaves the plant ideal: no actuator dynamics, no friction, the
    shipped masses and contact solref, sensors and commands passed straight through."""
    assert plant_options(load_scenario("level")) == PlantOptions()
    p, shipped = plant_of(), load_robot_model()
    assert np.all(p.model.actuator_dyntype == mujoco.mjtDyn.mjDYN_NONE) and p.model.na == 0
    assert not np.any(p.model.dof_frictionloss)
    robot = slice(1, shipped.nbody)  # the plant adds no bodies to the robot's (level: no terrain)
    assert np.array_equal(p.model.body_mass[robot], shipped.body_mass[robot])
    assert np.array_equal(p.model.geom_solref[: shipped.ngeom], shipped.geom_solref)
    assert p.sensors.ideal and p._direct


def test_every_key_is_documented_and_range_checked(tmp_path):
    docs = {key: (valid, doc) for key, _, valid, doc in scenario_key_docs()}
    for key in NEW_KEYS:
        valid, doc = docs[f"plant.{key}"]
        assert doc and any(c.isdigit() for c in valid), key
    bad = {"torque_bandwidth_hz": -1.0, "torque_delay_s": 0.5, "torque_noise": -1.0, "sensor_delay_s": 1.0,
           "encoder_resolution": 0.1, "gyro_bias": [0.0, 9.0, 0.0], "imu_tilt_bias_deg": [0.0, 12.0],
           "joint_friction": 100.0, "link_mass_noise": 0.5, "ground_stiffness": 0.001}
    for key, value in bad.items():
        path = tmp_path / f"{key}.toml"
        path.write_text(f"[plant]\n{key} = {value!r}\n".replace("'", '"'))
        with pytest.raises(ConfigError) as err:
            load_scenario(str(path))
        assert err.value.key == f"plant.{key}" and str(path) in str(err.value) and "range" in str(err.value), key
    path = tmp_path / "stiff.toml"  # in range, but below 2 physics steps of this file's sim.physics_dt
    path.write_text("[plant]\nground_stiffness = 0.003\n[sim]\nphysics_dt = 0.002\n")
    with pytest.raises(ConfigError, match="physics_dt") as err:
        load_scenario(str(path))
    assert err.value.key == "plant.ground_stiffness" and str(path) in str(err.value)


def test_torque_lag_is_first_order_with_the_stated_time_constant():
    """A 20 Hz servo: the delivered torque (actuator_force, and the load-cell reading) after k
    physics steps of a constant command from 0 is u (1 - exp(-k dt / tau)), tau = 1/(2 pi 20 Hz)."""
    p, tau = plant_of(torque_bandwidth_hz=20.0), 1.0 / (2.0 * math.pi * 20.0)
    p.apply_torques(TORQUE)
    for k in range(1, 41):
        p.step(1)
        want = TORQUE * (1.0 - math.exp(-k * 0.001 / tau))
        np.testing.assert_allclose(p.applied_torques(), want, rtol=1e-9, atol=1e-9)
        np.testing.assert_array_equal(p.read_sensors().joint_torque_nm, p.applied_torques())
    assert abs(p.applied_torques()[0] / TORQUE[0] - (1 - math.exp(-0.04 / tau))) < 1e-9  # 99.4 % at 5 tau


def test_torque_delay_is_whole_physics_steps():
    """0.0025 s at 1 ms physics steps is 3 steps (rounded up). With one command per 2-step
    cycle, command m acts from physics step 2m + 3, so the last step of cycle m delivers
    command m - 1 (nothing before the first)."""
    assert whole_periods(0.0025, 0.001) == 3 and whole_periods(0.003, 0.001) == 3
    p = plant_of(torque_delay_s=0.0025)
    assert p.options.torque_delay_steps == 3
    for m in range(8):
        p.apply_torques(TORQUE * (m + 1) / 8)
        p.step(2)
        np.testing.assert_array_equal(p.applied_torques(), TORQUE * m / 8)
        np.testing.assert_array_equal(p.read_sensors().joint_torque_nm, p.applied_torques())


def test_torque_noise_is_per_cycle_with_the_stated_std():
    """5 N m of noise on a zero command: held over a cycle's physics steps; std within 6 %
    over 2000 cycles x 12 joints; and what the load cells read is what was delivered."""
    p = plant_of(torque_noise=5.0)
    delivered = []
    for _ in range(2000):
        p.apply_torques(np.zeros(12))
        p.step(1)
        first = p.applied_torques()
        p.step(1)
        np.testing.assert_array_equal(p.applied_torques(), first)
        np.testing.assert_array_equal(p.read_sensors().joint_torque_nm, first)
        delivered.append(first)
    delivered = np.array(delivered)
    clipped = np.abs(delivered) >= 99.999  # the ankle-roll motors' limit is 100 N m: never reached
    assert not clipped.any()
    assert abs(delivered.std() / 5.0 - 1.0) < 0.06 and abs(delivered.mean()) < 0.1


def test_sensor_delay_is_whole_control_cycles():
    """0.003 s at 2 ms cycles is 2 cycles: under the same commands, reading k of the delayed
    plant holds the values of reading k - 2 of the ideal one (reading 0 before that), stamped
    with the current time."""
    ideal, late = plant_of(), plant_of(sensor_delay_s=0.003)
    assert late.options.sensor_delay_cycles == 2
    got, want = [], []
    for k in range(30):
        r, s = ideal.read_sensors(), late.read_sensors()
        assert s.time_s == r.time_s
        want.append(r)
        got.append(s)
        for p in (ideal, late):
            p.apply_torques(TORQUE * math.sin(k / 5.0))
            p.step(2)
    fields = ("joint_pos_rad", "joint_vel_rad_s", "joint_torque_nm", "imu_quat_wxyz", "imu_gyro_rad_s")
    for k, reading in enumerate(got):
        old = want[max(0, k - 2)]
        for f in fields:
            np.testing.assert_array_equal(getattr(reading, f), getattr(old, f), err_msg=f"{f} at {k}")
    assert not np.array_equal(want[10].joint_vel_rad_s, want[8].joint_vel_rad_s)  # the test can tell


def test_encoder_resolution_quantises_the_angles():
    ideal, coarse = plant_of(), plant_of(encoder_resolution=0.001)
    for _ in range(20):
        r, s = ideal.read_sensors(), coarse.read_sensors()
        steps = s.joint_pos_rad / 0.001
        np.testing.assert_allclose(steps, np.round(steps), atol=1e-9)
        assert np.all(np.abs(s.joint_pos_rad - r.joint_pos_rad) <= 0.0005 + 1e-12)
        np.testing.assert_array_equal(s.joint_vel_rad_s, r.joint_vel_rad_s)  # velocities untouched
        for p in (ideal, coarse):
            p.apply_torques(TORQUE)
            p.step(2)


def test_gyro_and_tilt_bias():
    """The gyro reads its bias on top of the truth (one TOML number: all three axes); the IMU
    orientation is the truth turned by Ry(pitch) Rx(roll) about world axes: its z axis is
    tilted from the true one by the stated angle."""
    assert scenario_from_dict({"plant": {"gyro_bias": 0.02}}).plant.gyro_bias == (0.02, 0.02, 0.02)
    ideal, biased = plant_of(), plant_of(gyro_bias=[0.01, -0.02, 0.03], imu_tilt_bias_deg=[2.0, -1.0])
    r, s = ideal.read_sensors(), biased.read_sensors()
    np.testing.assert_allclose(s.imu_gyro_rad_s - r.imu_gyro_rad_s, [0.01, -0.02, 0.03], atol=1e-15)
    z_true, z_read = np.zeros(3), np.zeros(3)
    mujoco.mju_rotVecQuat(z_true, np.array([0.0, 0.0, 1.0]), r.imu_quat_wxyz)
    mujoco.mju_rotVecQuat(z_read, np.array([0.0, 0.0, 1.0]), s.imu_quat_wxyz)
    assert math.degrees(math.acos(np.clip(z_true @ z_read, -1, 1))) == pytest.approx(math.hypot(2.0, 1.0), abs=0.01)
    want = np.zeros(4)
    mujoco.mju_mulQuat(want, np.array(tilt_quaternion(2.0, -1.0)), r.imu_quat_wxyz)
    np.testing.assert_allclose(s.imu_quat_wxyz, want, atol=1e-15)
    np.testing.assert_array_equal(s.joint_pos_rad, r.joint_pos_rad)


def test_friction_masses_and_contacts_change_the_plant_model_only():
    """joint_friction, link_mass_noise and ground_stiffness reach the plant's MjModel; the
    controller of a run of the same scenario keeps the shipped model and its configuration."""
    data = {"plant": {"joint_friction": 3.0, "link_mass_noise": 0.1, "ground_stiffness": 0.01,
                      "torque_bandwidth_hz": 20.0, "torque_delay_s": 0.002, "torque_noise": 1.0,
                      "sensor_delay_s": 0.002, "encoder_resolution": 1e-4, "gyro_bias": 0.01,
                      "imu_tilt_bias_deg": [0.5, 0.5]}, "sim": {"duration": 0.02, "seed": 3}}
    scenario = scenario_from_dict(data)
    plant, shipped = MujocoPlant(plant_options(scenario)), load_robot_model()
    dofs = leg_dofs(plant.model)
    assert np.all(plant.model.dof_frictionloss[dofs] == 3.0)
    assert np.count_nonzero(plant.model.dof_frictionloss) == 12
    factor = plant.model.body_mass[1:shipped.nbody] / shipped.body_mass[1:]
    assert np.all(np.abs(factor - 1) <= 0.3 + 1e-12) and np.std(factor) > 0.02
    again = MujocoPlant(plant_options(scenario)).model.body_mass  # seeded by sim.seed
    np.testing.assert_array_equal(again, plant.model.body_mass)
    other = MujocoPlant(plant_options(dataclasses.replace(scenario, sim=dataclasses.replace(scenario.sim, seed=4))))
    assert not np.array_equal(other.model.body_mass, plant.model.body_mass)
    touching = (plant.model.geom_contype != 0) | (plant.model.geom_conaffinity != 0)
    assert np.all(plant.model.geom_solref[touching, 0] == 0.01)
    seen = []
    result = simulate(scenario, on_controller=seen.append)
    assert result.error is None and len(result.log["time"]) == 10
    controller = seen[0]
    assert controller.config == ControllerConfig()
    for name in ("body_mass", "body_inertia", "dof_frictionloss", "geom_solref", "actuator_dyntype"):
        np.testing.assert_array_equal(getattr(controller.model, name), getattr(shipped, name), err_msg=name)


def test_plantspec_fields_match_the_key_list():
    new = [f.name for f in dataclasses.fields(PlantSpec)][-len(NEW_KEYS):]
    assert tuple(new) == NEW_KEYS


@pytest.mark.parametrize("coefficient", [0.4, 1.0, 2.5])
def test_friction_is_the_sliding_coefficient_of_every_contact(coefficient):
    """[plant] friction is a coefficient, not a factor: every geom's sliding friction is
    exactly it (MuJoCo takes a pair's larger, so every contact has it), torsional and rolling
    friction as shipped."""
    scenario = scenario_from_dict({"plant": {"friction": coefficient}, "terrain": {"type": "rocker"}})
    model, shipped = MujocoPlant(plant_options(scenario), terrain=terrain_of(scenario)[0]).model, load_robot_model()
    assert np.all(model.geom_friction[:, 0] == coefficient)
    np.testing.assert_array_equal(model.geom_friction[: shipped.ngeom, 1:], shipped.geom_friction[:, 1:])


def test_plant_options_are_the_scenarios_plant_and_sim_tables():
    """Nothing is re-declared: the plant reads the scenario's validated [plant] and [sim]."""
    scenario = scenario_from_dict({"plant": {"mass_scale": 0.9, "sensor_delay_s": 0.003}, "sim": {"seed": 7}})
    options = plant_options(scenario)
    assert options.plant is scenario.plant and options.sim is scenario.sim
    assert options.sensor_delay_cycles == 2 and options.torque_delay_steps == 0
    with pytest.raises(TypeError, match="PlantOptions.plant must be a PlantSpec"):
        PlantOptions(plant={"mass_scale": 0.9})
