"""``dynamic-fast``: the dynamic gait at 0.8 m/s and more (README, docs/design.md "A fast dynamic
gait"): 20 steps of 0.52 m per 0.55 + 0.1 s without a fall, the true CoM's speed over the middle
10 steps measured 0.834 m/s (asserted within 0.02 m/s, and at least the issue's 0.8 m/s), off
nominal too; a fast step without the controller values it walks with is a ConfigError."""

from __future__ import annotations

import dataclasses

import pytest

from compliant_walk.analysis.metrics import summarize
from compliant_walk.analysis.turning import trunk_yaw_deg
from compliant_walk.controller.controller import CompliantWalkController
from compliant_walk.controller.params.config import GaitParams
from compliant_walk.errors import ConfigError
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

SPEED_M_S = 0.834
SPEED_TOL_M_S = 0.02
LEAST_SPEED_M_S = 0.8  # the issue's
TURN_TOL_DEG = 5.0  # the trunk's heading at the end (measured 1.3 deg; the hip yaws are locked)


def _walks_fast(scenario) -> float:
    result = simulate(scenario)
    assert result.error is None and not result.fell, result.fall_time
    assert result.steps_completed == scenario.gait.steps
    assert abs(float(trunk_yaw_deg(result.log)[-1])) < TURN_TOL_DEG
    return summarize(result)["mean_speed_m_s"]


def test_dynamic_fast_walks_20_steps_at_more_than_0_8_m_s():
    scenario = load_scenario("dynamic-fast")
    gait = scenario.gait
    assert (gait.mode, gait.steps, gait.step_length_m) == ("dynamic", 20, 0.52)
    assert gait.single_support_s + gait.double_support_s == pytest.approx(0.65)
    speed = _walks_fast(scenario)
    assert speed == pytest.approx(SPEED_M_S, abs=SPEED_TOL_M_S)
    assert speed >= LEAST_SPEED_M_S


@pytest.mark.slow
def test_dynamic_fast_walks_a_heavier_robot_with_encoder_noise():
    """Mass x 1.1 with 0.003 rad of joint-angle noise (one of the 13 off-nominal draws measured, all walked)."""
    scenario = load_scenario("dynamic-fast")
    scenario = dataclasses.replace(scenario, plant=dataclasses.replace(scenario.plant, mass_scale=1.1, joint_noise=0.003),
                                   sim=dataclasses.replace(scenario.sim, seed=3))
    assert _walks_fast(scenario) >= LEAST_SPEED_M_S


@pytest.mark.parametrize("key,value", [("dcm_swing_momentum", 0.0), ("com_height_m", 0.64),
                                       ("swing_horizontal_fraction", 0.7)])
def test_a_fast_step_without_its_controller_values_is_a_config_error_naming_the_key(key, value):
    scenario = load_scenario("dynamic-fast")
    with pytest.raises(ConfigError, match=f"controller.{key}.*dynamic-fast"):
        CompliantWalkController(scenario.gait, scenario.controller.with_flat(**{key: value}), warm_up=False)


def test_the_fast_region_ends_where_the_walks_fell():
    """0.56 m steps fell with a lower lift, 0.58 m and a 0.5 s single support fell (docs/design.md, "A fast
    dynamic gait")."""
    assert GaitParams(mode="dynamic", step_length_m=0.52, single_support_s=0.55).step_length_m == 0.52
    with pytest.raises(ConfigError, match="step_length"):
        GaitParams(mode="dynamic", step_length_m=0.53, single_support_s=0.55)
    with pytest.raises(ConfigError, match="single_support"):
        GaitParams(mode="dynamic", step_length_m=0.4, single_support_s=0.5)
    with pytest.raises(ConfigError, match="step_length"):
        GaitParams(mode="dynamic", step_length_m=0.52, step_width_m=0.3)
