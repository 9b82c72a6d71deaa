"""Faults never become NaN torques: bad readings are ridden through, then safe mode.

Readings of a real 1-step closed-loop walk are recorded once; each fault is injected
into a fresh controller replaying them, once in double and once in single support.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from compliant_walk.controller.controller import CompliantWalkController
from compliant_walk.controller.forces.force_distribution import distribute_forces
from compliant_walk.controller.interface.types import SensorReading
from compliant_walk.controller.params import config as config_module
from compliant_walk.controller.safety.safe_mode import ControllerMode, SafeReason
from compliant_walk.controller.safety.sensor_check import Fault, SafetyLimits, SensorCheck
from compliant_walk.errors import ConfigError
from compliant_walk.plant.plant import MujocoPlant
from compliant_walk.robot import load_robot_model
from compliant_walk.scenarios import load_scenario
from compliant_walk.scenarios.schema import PushSpec
from compliant_walk.sim.closed_loop import plant_options, simulate
from compliant_walk.sim.standing_pose import standing_pose


def _nan_angle(r):
    q = r.joint_pos_rad.copy()
    q[3] = np.nan
    return dataclasses.replace(r, joint_pos_rad=q)


def _inf_gyro(r):
    return dataclasses.replace(r, imu_gyro_rad_s=np.array([0.0, np.inf, 0.0]))


def _nan_time(r):
    return dataclasses.replace(r, time_s=float("nan"))


def _stale_time(r):
    return dataclasses.replace(r, time_s=r.time_s - 0.004)  # before the last accepted reading


def _time_jump(r):
    return dataclasses.replace(r, time_s=r.time_s + 1.0)  # 500 control periods ahead


def _fast_joint(r):
    qd = r.joint_vel_rad_s.copy()
    qd[9] = 1e6
    return dataclasses.replace(r, joint_vel_rad_s=qd)


def _bad_quat(r):
    return dataclasses.replace(r, imu_quat_wxyz=r.imu_quat_wxyz * 1.5)


FAULTS = {"nan_angle": (_nan_angle, Fault.JOINT_ANGLE), "inf_gyro": (_inf_gyro, Fault.GYRO),
          "nan_time": (_nan_time, Fault.TIME), "stale_time": (_stale_time, Fault.TIME),
          "time_jump": (_time_jump, Fault.TIME_JUMP), "fast_joint": (_fast_joint, Fault.JOINT_VELOCITY),
          "bad_quat": (_bad_quat, Fault.QUATERNION)}


@pytest.fixture(scope="module")
def recorded():
    """(scenario, readings, support per reading) of a 1-step level walk."""
    scenario = load_scenario("level").with_steps(1)
    readings = []

    def record(controller):
        controller.add_observer(lambda reading, torques: readings.append(reading))

    result = simulate(scenario, on_controller=record)
    assert result.error is None and not result.fell and result.sensor_faults == 0
    return scenario, readings, np.asarray(result.log["support"])


def _replayed(scenario, readings, upto):
    controller = CompliantWalkController(scenario.gait, scenario.controller, control_period_s=scenario.sim.control_period)
    for r in readings[:upto]:
        controller.step(r)
    return controller


def _within_limits(controller, tau):
    assert tau.shape == (12,) and np.all(np.isfinite(tau))
    assert np.all(np.abs(tau) <= controller.torque_limit + 1e-12)


def _cycle_in(support, phase):
    """A cycle in the middle of the first double support (after 1 s) or of the swing."""
    cycles = np.flatnonzero(support == 0 if phase == "double" else support != 0)
    cycles = cycles[cycles > 500] if phase == "double" else cycles
    return int(cycles[len(cycles) // 2])


@pytest.mark.parametrize("phase", ["double", "single"])
@pytest.mark.parametrize("fault", sorted(FAULTS))
def test_one_bad_reading_is_ridden_through_and_three_enter_safe_mode(recorded, fault, phase):
    scenario, readings, support = recorded
    inject, bit = FAULTS[fault]
    k = _cycle_in(support, phase)
    controller = _replayed(scenario, readings, k)
    tau = controller.step(inject(readings[k]))
    _within_limits(controller, tau)
    assert controller.mode is ControllerMode.NORMAL and controller.sensor_faults == 1
    assert controller.sensor_check.last_fault & bit and controller.reading_fault
    # one bad cycle: its torques stay close to the good neighbours' (held on the last good reading)
    good = _replayed(scenario, readings, k)
    assert np.abs(tau - good.step(readings[k])).max() < 5.0
    for r in readings[k + 1:k + 20]:  # back to good readings: normal, no further faults
        _within_limits(controller, controller.step(r))
    assert controller.mode is ControllerMode.NORMAL and controller.sensor_faults == 1
    # faults_to_safe (3) bad readings in a row: safe mode, damping only
    n = controller.limits.faults_to_safe
    start = k + 20
    for i, r in enumerate(readings[start:start + n]):
        tau = controller.step(inject(r))
        _within_limits(controller, tau)
        assert (controller.mode is ControllerMode.SAFE) == (i == n - 1)
    assert controller.safe_reason is SafeReason.SENSOR_FAULTS and controller.sensor_faults == 1 + n
    assert controller.safe_since_s == pytest.approx(readings[start + n - 1].time_s, abs=0.01)
    last_good_qd = readings[start - 1].joint_vel_rad_s
    np.testing.assert_allclose(tau, np.clip(-controller.limits.safe_damping_nms_rad * last_good_qd,
                                            -controller.torque_limit, controller.torque_limit))
    for r in readings[start + n:start + n + 5]:  # safe mode stays, whatever comes
        _within_limits(controller, controller.step(r))
        _within_limits(controller, controller.step(inject(r)))
    assert controller.mode is ControllerMode.SAFE


def test_a_reading_a_few_periods_late_is_good_and_one_further_ahead_is_a_time_jump():
    check = SensorCheck(SafetyLimits(time_jump_periods=5.0), np.tile([-1.0, 1.0], (12, 1)), 0.002)
    q, quat = np.zeros(12), np.array([1.0, 0.0, 0.0, 0.0])

    def reading(t):
        return SensorReading(t, q, q, q, quat, np.zeros(3))
    assert check.admit(reading(100.0)) is not None and check.faults == 0  # no time base yet: any time
    check.admit(reading(100.0 + 5 * 0.002 - 1e-9))
    assert check.faults == 0
    used = check.admit(reading(100.0 + 5 * 0.002 + 1.0))
    assert check.faults == 1 and check.last_fault is Fault.TIME_JUMP
    assert used.time_s == pytest.approx(100.0 + 6 * 0.002 - 1e-9, abs=1e-12)  # one period past the last accepted
    check.restart()  # a new plan: any time again
    assert check.admit(reading(0.0)).time_s == 0.0 and check.faults == 1


def test_the_last_good_reading_is_a_copy_that_a_reused_buffer_cannot_poison(recorded):
    """Readings whose arrays are views of one buffer (as of MjData.sensordata), the buffer
    refilled each cycle: a NaN landing in it is ridden through on the values before it."""
    scenario, readings, support = recorded
    k = _cycle_in(support, "single")
    controller = _replayed(scenario, readings, k)
    buffer = np.zeros(43)
    views = (buffer[:12], buffer[12:24], buffer[24:36], buffer[36:40], buffer[40:])

    def through_buffer(r):
        buffer[:] = np.concatenate([r.joint_pos_rad, r.joint_vel_rad_s, r.joint_torque_nm, r.imu_quat_wxyz,
                                    r.imu_gyro_rad_s])
        return SensorReading(r.time_s, *views)
    controller.step(through_buffer(readings[k]))
    good_q = readings[k].joint_pos_rad.copy()
    reading = through_buffer(readings[k + 1])
    buffer[3] = np.nan
    tau = controller.step(reading)
    _within_limits(controller, tau)
    assert controller.reading_fault and controller.mode is ControllerMode.NORMAL and controller.failure is None
    np.testing.assert_array_equal(controller.sensor_check.last_good.joint_pos_rad, good_q)
    for r in readings[k + 2:k + 50]:
        _within_limits(controller, controller.step(through_buffer(r)))
    assert controller.mode is ControllerMode.NORMAL and controller.sensor_faults == 1


def test_a_fall_seen_by_the_imu_enters_safe_mode(recorded):
    scenario, readings, support = recorded
    k = _cycle_in(support, "single")
    controller = _replayed(scenario, readings, k)
    tilt = np.radians(35.0)  # beyond fall_tilt_deg = 30
    tilted = dataclasses.replace(readings[k], imu_quat_wxyz=np.array([np.cos(tilt / 2), np.sin(tilt / 2), 0.0, 0.0]))
    tau = controller.step(tilted)
    _within_limits(controller, tau)
    assert controller.mode is ControllerMode.SAFE and controller.safe_reason is SafeReason.FALL
    assert controller.sensor_faults == 0


def test_the_first_reading_bad_gives_zero_torque(recorded):
    scenario, readings, _ = recorded
    controller = _replayed(scenario, readings, 0)
    tau = controller.step(_nan_angle(readings[0]))
    np.testing.assert_array_equal(tau, np.zeros(12))
    _within_limits(controller, controller.step(readings[1]))
    assert controller.mode is ControllerMode.NORMAL and controller.sensor_faults == 1


def test_a_closed_loop_walk_with_single_bad_readings_still_walks():
    """One bad reading of each kind, in double and in single support, spread over a 2-step walk."""
    scenario = load_scenario("level").with_steps(2)
    kinds = sorted(FAULTS)
    times = {}  # reading time [s] -> fault

    def inject(controller):
        step, count = controller.step, [0]

        def faulty(reading):
            count[0] += 1
            if count[0] % 300 == 0 and len(times) < 2 * len(kinds):
                times[reading.time_s] = kinds[len(times) % len(kinds)]
                reading = FAULTS[times[reading.time_s]][0](reading)
            return step(reading)
        controller.step = faulty

    result = simulate(scenario, on_controller=inject)
    assert result.error is None and not result.fell and result.steps_completed == 2
    assert result.sensor_faults == len(times) == 2 * len(kinds) and result.safe_mode_time is None
    log = result.log
    support_at = {t: int(log["support"][np.argmin(np.abs(log["time"] - t))]) for t in times}
    assert {0} < set(support_at.values()), "faults must fall in double and in single support"
    assert int(log["sensor_fault"].sum()) == len(times) and not np.any(log["controller_mode"])


def test_the_closed_loop_ends_when_the_controller_sees_a_fall():
    """A 150 N s sideways push (about 5 x the capture-point bound) topples the standing
    robot: the controller sees the fall in its own estimate, enters safe mode, and the run
    ends there, a fall, with finite torques within limits throughout."""
    scenario = load_scenario("level").with_steps(1)
    scenario = dataclasses.replace(scenario, pushes=(PushSpec(start=1.0, duration=0.25, force=(0.0, 600.0, 0.0)),))
    result = simulate(scenario)
    assert result.error is None and result.fell and result.safe_mode_reason == "fall"
    assert result.fall_time == result.safe_mode_time and 1.0 < result.fall_time < 3.0
    assert result.log["controller_mode"][-1] == ControllerMode.SAFE
    tau = result.log["tau_desired"]
    assert np.all(np.isfinite(tau)) and np.all(np.abs(tau) <= 300.0 + 1e-3)


def test_an_infeasible_vertical_force_is_clipped_to_the_nearest_feasible_one():
    """A measured case: f_zP = 651.4 N with corner bounds summing to [8.9, 551.7] N."""
    corners = np.array([[0.1, 0.2, -0.76], [0.1, 0.1, -0.76], [-0.1, 0.1, -0.76], [-0.1, 0.2, -0.76],
                        [0.1, -0.1, -0.76], [0.1, -0.2, -0.76], [-0.1, -0.2, -0.76], [-0.1, -0.1, -0.76]])
    lower = np.r_[np.full(4, 2.225), np.zeros(4)]
    upper = np.r_[np.full(4, 137.925), np.zeros(4)]
    sol = distribute_forces(corners, np.array([5.0, 0.0, 651.4]), np.array([0.0, 0.15, -0.76]), lower, upper)
    fz = sol.forces[:, 2]
    assert np.all(fz >= lower - 1e-6) and np.all(fz <= upper + 1e-6)
    assert fz.sum() == pytest.approx(upper.sum(), abs=1e-6) and sol.desired_total[2] == pytest.approx(551.7)


def test_short_phases_with_an_infeasible_vertical_force_run_on_in_closed_loop(monkeypatch):
    """double_support 0.3 s with single_support 0.4 s and a 0.9 s force ramp (longer than
    the phase) asks for a vertical force of 651.4 N outside the corner bounds [8.9, 551.7] N.
    The gait region rejects such a gait, and the controller cuts a ramp to the double
    support; built past both, it shows the fallback: the vertical force is clipped to the
    nearest feasible one, and the closed loop runs on (a fall is a result, not a crash)."""
    scenario = load_scenario("level").with_steps(2)
    with pytest.raises(ConfigError, match="double_support"):
        dataclasses.replace(scenario.gait, double_support_s=0.3, single_support_s=0.4)
    monkeypatch.setattr(config_module, "check_fields", lambda *args: None)
    monkeypatch.setattr(config_module, "check_gait_region", lambda gait: None)
    gait = dataclasses.replace(scenario.gait, double_support_s=0.3, single_support_s=0.4)
    monkeypatch.undo()
    plant = MujocoPlant(plant_options(scenario))
    plant.reset(*standing_pose(plant.model, gait.step_width_m, scenario.controller.com_plan.height_m))
    controller = CompliantWalkController(gait, scenario.controller, model=load_robot_model())
    controller.strategy.ramp_s = scenario.controller.forces.contact_ramp_s  # 0.9 s, past the cut to the 0.3 s double support
    clipped = []

    def recorded(corners, f_p, cop, lower, upper, *args):
        sol = distribute_forces(corners, f_p, cop, lower, upper, *args)
        clipped.append(sol.desired_total[2] != f_p[2])
        return sol
    controller.use_force_distribution(recorded)
    for _ in range(1000):  # 2 s: both steps, or a fall
        tau = controller.step(plant.read_sensors())
        _within_limits(controller, tau)
        plant.apply_torques(tau)
        plant.step(2)
    assert sum(clipped) > 0, "the case must make the vertical force infeasible"
    assert controller.safe_reason is not SafeReason.FAILURE, controller.failure


def test_a_contact_ramp_longer_than_the_double_support_is_shortened_to_fit_it():
    scenario = load_scenario("level")
    config = scenario.controller.with_flat(contact_ramp_s=1.5)
    gait = dataclasses.replace(scenario.gait, double_support_s=1.0, single_support_s=1.5)
    dataclasses.replace(scenario, gait=gait, controller=config)  # accepted: no ConfigError
    assert CompliantWalkController(gait, config, warm_up=False).strategy.ramp_s == 1.0
    qd = dataclasses.replace(gait, mode="quasi-dynamic", step_width_m=0.25)
    assert CompliantWalkController(qd, config, warm_up=False).strategy.ramp_s == 0.75


def test_safety_limits_are_validated():
    with pytest.raises(ConfigError, match="faults_to_safe"):
        SafetyLimits(faults_to_safe=0)
    with pytest.raises(ConfigError, match="time_jump_periods"):
        SafetyLimits(time_jump_periods=0.5)
    check = SensorCheck(SafetyLimits(), np.tile([-1.0, 1.0], (12, 1)), 0.002)
    assert check.bounds.shape == (29,)
