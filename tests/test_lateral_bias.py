"""A trunk CoM off to one side with the IMU's roll bias the same way: the estimated CoM sits
2 cm inside the true one, so a single-support CoM target far inward of the stance sole puts
the true CoM over the sole's inner edge (the falls of the hardware set, README "Hydraulic-like
actuator"). The target 3 cm inward of the sole centre (the default) walks them; 4 cm fell in
the first single support, where the IMU's tilt was not levelled at the start. Levelled (the
default, controller/estimation/imu_levelling.py) the estimate loses the roll bias's 1.1 cm,
and the 4 cm target walks the same draw."""

from __future__ import annotations

import dataclasses

import pytest

from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

STEPS = 3


@pytest.mark.parametrize("side", [-1.0, 1.0], ids=["right", "left"])
def test_a_trunk_com_2_cm_aside_with_a_1_deg_imu_roll_bias_walks_three_static_steps(side):
    base = load_scenario("level").with_steps(STEPS)
    plant = dataclasses.replace(base.plant, com_offset=(0.0, 0.02 * side, 0.0), imu_tilt_bias_deg=(1.0 * side, 0.0))
    result = simulate(dataclasses.replace(base, plant=plant))
    assert result.error is None, result.error
    assert not result.fell and result.steps_completed == STEPS, (result.fall_time, result.steps_completed)


def run_4_cm_target(level: bool):
    """The old default, kept as a scenario key, on the right-hand draw above."""
    base = load_scenario("level").with_steps(STEPS)
    plant = dataclasses.replace(base.plant, com_offset=(0.0, -0.02, 0.0), imu_tilt_bias_deg=(-1.0, 0.0))
    controller = base.controller.with_flat(stance_com_inward_m=0.04, imu_level_start=level)
    return simulate(dataclasses.replace(base, plant=plant, controller=controller))


def test_the_4_cm_target_falls_on_the_same_draw_with_the_imu_not_levelled():
    """The first single support tips over the stance sole's inner edge."""
    result = run_4_cm_target(level=False)
    assert result.fell and result.steps_completed <= 1, (result.fall_time, result.steps_completed)


def test_the_4_cm_target_walks_the_same_draw_with_the_imu_levelled_at_the_start():
    result = run_4_cm_target(level=True)
    assert result.error is None, result.error
    assert not result.fell and result.steps_completed == STEPS, (result.fall_time, result.steps_completed)
