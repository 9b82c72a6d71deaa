"""The controller in a loop of one's own: when a walk is finished, a new plan on the same
controller (its clock restarting at 0), and the way back from safe mode.

Each test runs the shipped plant and controller in closed loop, 2 ms a cycle, the 1-step
level walk; a fall is the trunk below 0.45 m or tilted past 45 deg (simulate's check).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import compliant_walk
from compliant_walk.controller.controller import CompliantWalkController
from compliant_walk.controller.safety.safe_mode import ControllerMode, SafeReason
from compliant_walk.plant.plant import MujocoPlant
from compliant_walk.robot import load_robot_model
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import plant_options
from compliant_walk.sim.standing_pose import standing_pose

SUBSTEPS = 2  # physics steps per 2 ms control cycle (the shipped scenarios' 1 ms)


@pytest.fixture()
def loop():
    """(scenario, plant, controller) standing in simulate's start pose, the 1-step level walk."""
    scenario = load_scenario("level").with_steps(1)
    plant = MujocoPlant(plant_options(scenario))
    plant.reset(*standing_pose(plant.model, scenario.gait.step_width_m, scenario.controller.com_plan.height_m))
    controller = CompliantWalkController(scenario.gait, scenario.controller, model=load_robot_model())
    return scenario, plant, controller


def _upright(plant) -> bool:
    _, _, z, _, x, y, _ = plant.trunk_pose()
    return z >= 0.45 and 1.0 - 2.0 * (x * x + y * y) >= math.cos(math.radians(45.0))


def _run(plant, controller, seconds: float, clock_offset_s: float = 0.0, until_finished: bool = False,
         inject=None) -> int:
    """Cycles run (each reading stamped with the plant's time minus ``clock_offset_s``); stops
    at a fall (asserted against), after ``seconds`` or, with ``until_finished``, once finished."""
    for cycle in range(int(round(seconds / 0.002))):
        reading = plant.read_sensors()
        reading = dataclasses.replace(reading, time_s=reading.time_s - clock_offset_s)
        if inject is not None:
            reading = inject(cycle, reading)
        tau = controller.step(reading)
        assert np.all(np.isfinite(tau)) and np.all(np.abs(tau) <= controller.torque_limit + 1e-12)
        plant.apply_torques(tau)
        plant.step(SUBSTEPS)
        assert _upright(plant), f"fell at {plant.time_s:.3f} s"
        if until_finished and controller.finished:
            return cycle + 1
    return int(round(seconds / 0.002))


def test_a_walk_is_finished_once_it_has_stood_a_second_in_its_final_stance(loop):
    scenario, plant, controller = loop
    assert not controller.finished
    _run(plant, controller, 3.0)
    assert not controller.finished and controller.steps_completed == 0  # still walking
    _run(plant, controller, 20.0, until_finished=True)
    assert controller.finished and controller.mode is ControllerMode.NORMAL
    assert controller.steps_completed == 1
    assert controller.sequencer.finished_since_s(controller.sensor_check.last_time_s) == pytest.approx(1.0, abs=0.0021)


def test_a_controller_reset_with_its_clock_restarting_at_zero_walks_its_plan_again(loop):
    """Reused without a reset, a clock restarting at 0 reads as stale readings: safe mode in
    3 cycles. After ``reset()`` it walks the whole plan again, with no bad reading."""
    scenario, plant, controller = loop
    _run(plant, controller, 20.0, until_finished=True)
    restart = plant.time_s  # the second walk's readings are stamped from 0 s
    controller.reset()
    assert not controller.finished and controller.mode is ControllerMode.NORMAL
    _run(plant, controller, 20.0, clock_offset_s=restart, until_finished=True)
    assert controller.finished and controller.mode is ControllerMode.NORMAL
    assert controller.steps_completed == 1 and controller.sensor_faults == 0
    assert controller.sensor_check.last_time_s < 20.0  # it ran on the restarted clock


def test_a_reset_may_change_the_gait(loop):
    scenario, plant, controller = loop
    _run(plant, controller, 20.0, until_finished=True)
    controller.reset(dataclasses.replace(scenario.gait, steps=2))
    _run(plant, controller, 30.0, clock_offset_s=plant.time_s, until_finished=True)
    assert controller.finished and controller.steps_completed == 2 and controller.gait.steps == 2


@pytest.mark.parametrize("mode", ["static", "quasi-dynamic"])
def test_a_reset_on_the_running_clock_walks_the_static_gaits(loop, mode):
    """The clock goes on (no restart): the new plan's first cycle starts its phases, and no
    block reads the phase clock before it (a lift-off hold before the first CoM segment)."""
    scenario, plant, controller = loop
    _run(plant, controller, 20.0, until_finished=True)
    x_m = plant.trunk_pose()[0]
    controller.reset(compliant_walk.GaitParams(mode=mode, steps=2))
    _run(plant, controller, 30.0, until_finished=True)
    assert controller.finished and controller.mode is ControllerMode.NORMAL and controller.failure is None
    assert controller.steps_completed == 2
    # from the 1-step walk's staggered stance the trunk moves 0.20 m (measured, both modes)
    assert plant.trunk_pose()[0] - x_m == pytest.approx(0.20, abs=0.03), "two more steps forward"


def test_a_reset_into_the_dynamic_gait_from_another_is_refused(loop):
    scenario, plant, controller = loop
    _run(plant, controller, 0.1)
    with pytest.raises(compliant_walk.ConfigError, match="gait.mode.*dynamic gait"):
        controller.reset(compliant_walk.GaitParams(mode="dynamic", steps=2))
    assert controller.gait.mode == "static", "the plan is left as it was"


def test_without_a_reset_a_clock_restarting_at_zero_enters_safe_mode(loop):
    scenario, plant, controller = loop
    _run(plant, controller, 1.0)
    restart = plant.time_s
    _run(plant, controller, 0.006, clock_offset_s=restart)
    assert controller.mode is ControllerMode.SAFE and controller.safe_reason is SafeReason.SENSOR_FAULTS


def test_safe_mode_says_why_and_resume_stands_then_a_reset_walks(loop):
    """Three NaN readings in a row in the first double support: safe mode, SENSOR_FAULTS.
    ``resume()`` stands the robot up again (2 s upright, normal mode); ``reset()`` then walks
    the controller's plan from its start."""
    scenario, plant, controller = loop

    def nan_from_500(cycle, reading):
        if 500 <= cycle < 503:
            q = reading.joint_pos_rad.copy()
            q[2] = np.nan
            return dataclasses.replace(reading, joint_pos_rad=q)
        return reading
    _run(plant, controller, 1.008, inject=nan_from_500)
    assert controller.mode is ControllerMode.SAFE and controller.safe_reason is SafeReason.SENSOR_FAULTS
    controller.resume()
    assert controller.mode is ControllerMode.NORMAL and controller.safe_reason is SafeReason.NONE
    assert controller.safe_since_s is None and controller.gait.steps == 0
    _run(plant, controller, 2.0)
    assert controller.mode is ControllerMode.NORMAL and not controller.finished  # standing: never finished
    controller.reset()
    assert controller.gait is scenario.gait
    _run(plant, controller, 20.0, until_finished=True)
    assert controller.finished and controller.steps_completed == 1


def test_the_safety_names_are_exported_at_the_top_level():
    assert compliant_walk.ControllerMode is ControllerMode and compliant_walk.SafeReason is SafeReason
    assert compliant_walk.SafetyLimits().time_jump_periods == 5.0
