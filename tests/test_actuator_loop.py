"""Walking on a hydraulic-like actuator: every torque through a 20 Hz first-order lag, 4 ms of
transport delay and 4 ms of sensor delay (the issue's corner of the hardware ranges).

The controller told the nominal actuator (``[controller] actuator_*``) keeps each light loop
within its phase margin and feeds the rest forward (controller/params/loop_design.py); both
gaits then walk, and fall in the first swing without it. What happens when the assumption is
wrong is measured: half the lag and half the delays assumed still walks, a 60 Hz / 1 + 1 ms
assumption falls (README, "Hydraulic-like actuator").
"""

from __future__ import annotations

import dataclasses

import pytest

from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

STEPS = 4
CORNER = {"torque_bandwidth_hz": 20.0, "sensor_delay_s": 0.004, "torque_delay_s": 0.004}


def walk(name: str, steps: int, bandwidth_hz: float, sensor_delay_s: float, torque_delay_s: float, **flat):
    """``name`` cut to ``steps`` on the corner plant, the controller assuming the actuator given
    (``flat``: more controller keys)."""
    base = load_scenario(name).with_steps(steps)
    controller = base.controller.with_flat(actuator_bandwidth_hz=bandwidth_hz, actuator_sensor_delay_s=sensor_delay_s,
                                           actuator_torque_delay_s=torque_delay_s, **flat)
    scenario = dataclasses.replace(base, plant=dataclasses.replace(base.plant, **CORNER), controller=controller)
    result = simulate(scenario)
    assert result.error is None, f"the run crashed: {result.error}"
    return result


@pytest.mark.slow
@pytest.mark.parametrize(("assumed", "walks"), [((20.0, 0.004, 0.004), True), ((40.0, 0.002, 0.002), True),
                                                ((0.0, 0.0, 0.0), False)],
                         ids=["assumed-as-it-is", "half-assumed", "ideal-assumed"])
def test_the_static_gait_walks_four_steps_on_the_hydraulic_corner_when_told_the_actuator(assumed, walks):
    result = walk("level", STEPS, *assumed)
    if walks:
        assert not result.fell and result.steps_completed == STEPS, (result.fall_time, result.steps_completed)
    else:  # the swing ankle oscillates at about 16 Hz and the robot falls in the first swing
        assert result.fell and result.steps_completed == 0, (result.fall_time, result.steps_completed)


def test_an_assumption_faster_than_the_actuator_falls_on_the_corner():
    """Assumed 60 Hz with 1 + 1 ms against the true 20 Hz with 4 + 4 ms: the swing gains stay too
    high and the static gait falls in the first swing, as with the ideal assumption."""
    result = walk("level", 2, 60.0, 0.001, 0.001)
    assert result.fell and result.steps_completed == 0, (result.fall_time, result.steps_completed)


@pytest.mark.slow
@pytest.mark.parametrize(("assumed", "walks"), [((20.0, 0.004, 0.004), True), ((0.0, 0.0, 0.0), False)],
                         ids=["assumed-as-it-is", "ideal-assumed"])
def test_the_dynamic_gait_walks_eight_steps_on_the_hydraulic_corner_when_told_the_actuator(assumed, walks):
    """Told as it is, with the 35 deg margin of a known actuator (as `dynamic-hydraulic`; the dynamic
    gait's own 45 deg, for an actuator known to within a range, is too soft on this 17 ms loop)."""
    result = walk("dynamic", 8, *assumed, actuator_phase_margin_deg=35.0)
    if walks:
        assert not result.fell and result.steps_completed == 8, (result.fall_time, result.steps_completed)
    else:  # the swing's hip and knee oscillate at 12-16 Hz and the robot falls in its first two steps
        assert result.fell and result.steps_completed <= 1, (result.fall_time, result.steps_completed)


@pytest.mark.slow
@pytest.mark.parametrize(("decoupled", "walks"), [(True, True), (False, False)], ids=["decoupled", "joint-by-joint"])
def test_the_dynamic_gait_told_half_the_corners_delay_walks_with_the_swing_servo_decoupled(decoupled, walks):
    """Told 40 Hz with 2 + 2 ms (a 9 ms loop assumed, against the corner's 17 ms): budgeted joint by
    joint, the swing's hip pitch and knee moving against each other cross over 1.4 x higher than
    either, and the walk falls in its 4th step; with the servo decoupled (params/loop_design.py, 7.)
    every mode crosses over where it was budgeted to and the walk goes on for 8 steps (both at a 35 deg
    margin: with the dynamic gait's 45 both walk). Since the backward rest (recovery_backward_rest) the
    joint-by-joint walk stops on both feet after its 3rd step instead of falling in its 4th."""
    result = walk("dynamic", 8, 40.0, 0.002, 0.002, actuator_decoupled_servo=decoupled, actuator_phase_margin_deg=35.0)
    if walks:
        assert not result.fell and result.steps_completed == 8, (result.fall_time, result.steps_completed)
    else:  # it does not walk on: it falls, or stops at rest
        assert result.steps_completed <= 4, (result.fall_time, result.steps_completed)


@pytest.mark.parametrize("name", ["level-hydraulic", "dynamic-hydraulic"])
def test_the_shipped_hydraulic_walks_tell_the_controller_their_plants_actuator(name):
    """The walks of the two tests above, as shipped: the plant at the corner, the controller told it."""
    scenario = load_scenario(name)
    plant, told = scenario.plant, scenario.controller.actuator
    assert (plant.torque_bandwidth_hz, plant.sensor_delay_s, plant.torque_delay_s) == (20.0, 0.004, 0.004)
    assert (told.bandwidth_hz, told.sensor_delay_s, told.torque_delay_s) == (20.0, 0.004, 0.004)
