"""Off the nominal point: the default controller walks on a plant whose mass, or whose
encoders, differ from what the controller's model assumes (the controller is not told).

Short runs (2-4 level steps, a few seconds of wall time each). What they guard: without
the weight estimate (controller/estimation/model_error.py) a plant 20 % lighter than the
model falls in the first step; without the touchdown observer's low-pass and its threshold
judged against its own free-swing spread, 0.005 rad of encoder noise ends a swing in
mid-air (the robot falls in the second step); the static gait lifts a foot only once the
CoM is over the stance foot, not on the plan's clock alone.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from compliant_walk.controller.estimation.model_error import ModelErrorEstimate
from compliant_walk.controller.interface.enums import Support
from compliant_walk.plant.build import PlantOptions, build_plant_model
from compliant_walk.robot import names
from compliant_walk.scenarios import load_scenario
from compliant_walk.scenarios.schema import PlantSpec, PushSpec
from compliant_walk.sim.closed_loop import simulate
from compliant_walk.sim.standing_pose import standing_pose

STEPS = 4
COM_ERROR_MAX_M = 0.03  # the paper's hardware: a 3 cm steady CoM error


def walk(**plant_changes):
    base = load_scenario("level").with_steps(STEPS)
    scenario = dataclasses.replace(base, plant=dataclasses.replace(base.plant, **plant_changes))
    result = simulate(scenario)
    assert result.error is None, f"the run crashed: {result.error}"
    return result


def horizontal_com_error(result) -> np.ndarray:
    err = result.log["com_desired"] - result.log["com_estimated"]
    return np.hypot(err[:, 0], err[:, 1])


@pytest.mark.parametrize("changes", [{"mass_scale": 0.8}, {"joint_noise": 0.005}], ids=["mass-0.8", "encoder-noise"])
def test_default_controller_walks_every_step_off_the_nominal_plant(changes):
    result = walk(**changes)
    assert not result.fell, f"fell at t = {result.fall_time} s"
    assert result.steps_completed == STEPS
    assert horizontal_com_error(result).max() < COM_ERROR_MAX_M
    # the true CoM travelled forward about STEPS x step length (0.2 m), minus the last half step
    true_com = result.log["com_true_world"]
    assert true_com[-1, 0] - true_com[0, 0] > 0.5


def test_weight_estimate_converges_to_the_weight_the_ground_carries_and_stays_bounded():
    """The vertical integral alone: a CoM held 1 cm low (the plant heavier than the model)
    raises the estimated weight, which the bound stops at (1 + fraction) x the model's."""
    g = 9.81
    est = ModelErrorEstimate(mass_kg=60.0, gravity_m_s2=g, ki_xy=10.0, ki_z=50.0, limit_xy_m_s2=0.6, weight_fraction=0.4,
                             leak_s=5.0, error_limit_m=0.05, period_s=0.002)
    f_p, cop = np.array([0.0, 0.0, 60.0 * g]), np.array([0.0, 0.0, -0.76])
    for _ in range(500):  # 1 s at 1 cm: a_z = 50 x 0.01 x 1 = 0.5 m/s^2
        out = est.corrected(np.array([0.0, 0.0, 0.76]), np.array([0.0, 0.0, 0.75]), f_p, cop)
    assert est.accel[2] == pytest.approx(0.5, rel=0.01)
    assert out[2] == pytest.approx(f_p[2] + 60.0 * est.accel[2])  # f_p itself is left as it was
    assert f_p[2] == 60.0 * g
    for _ in range(50_000):
        est.corrected(np.array([0.03, 0.0, 0.76]), np.array([0.0, 0.0, 0.75]), f_p, cop)
    assert est.weight_n == pytest.approx(1.4 * 60.0 * g)
    assert np.hypot(*est.accel[:2]) <= 0.6 + 1e-12  # the horizontal integral's bound


def test_a_lighter_plant_stands_in_the_same_pose_with_its_own_mass():
    """mass_scale changes the plant's derived constants too: the same standing pose, and
    the subtree mass that the true CoM (subtreecom sensor) is computed with."""
    nominal = build_plant_model(PlantOptions(), None)
    light = build_plant_model(PlantOptions(plant=PlantSpec(mass_scale=0.8)), None)
    pose_nominal, pose_light = standing_pose(nominal, 0.3, 0.76), standing_pose(light, 0.3, 0.76)
    for a, b in zip(pose_nominal, pose_light, strict=True):
        np.testing.assert_allclose(a, b, atol=1e-9)
    trunk = mujoco.mj_name2id(light, mujoco.mjtObj.mjOBJ_BODY, names.TRUNK_BODY)
    assert light.body_subtreemass[trunk] == pytest.approx(0.8 * nominal.body_subtreemass[trunk])


def first_time_of(result, support: Support) -> float:
    rows = np.nonzero(result.log["support"] == int(support))[0]
    return float(result.log["time"][rows[0]]) if len(rows) else float("inf")


def test_a_push_in_double_support_delays_the_next_lift_off_and_the_walk_goes_on():
    """15 N s sideways (toward the left foot) at t = 5.0 s, while the CoM moves onto the
    right foot; by the plan the left foot lifts at 5.5 s. The static gait waits until the
    capture point is back near its reference (measured: lift-off at 5.86 s), and the walk
    goes on; with the wait turned off it lifts on the plan's clock."""
    base = load_scenario("level").with_steps(2)
    pushed = dataclasses.replace(base, pushes=(PushSpec(start=5.0, duration=0.1, force=(0.0, 150.0, 0.0)),))
    result = simulate(pushed)
    assert result.error is None and not result.fell and result.steps_completed == 2
    planned = base.gait.double_support_s * 2 + base.gait.single_support_s  # 5.5 s
    assert first_time_of(result, Support.RIGHT) > planned + 0.1
    no_wait = simulate(dataclasses.replace(pushed, controller=pushed.controller.with_flat(lift_off_max_wait_s=0.0)))
    assert first_time_of(no_wait, Support.RIGHT) == pytest.approx(planned, abs=0.003)
