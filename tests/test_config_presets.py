"""The mode presets are Python: a gait or a scenario built in Python is the one a TOML file
with the same keys gives, and the robot's defaults come from one function.

Comparisons are exact (==): the values are the same Python floats, not recomputed ones.
"""

from __future__ import annotations

import dataclasses

import pytest

from compliant_walk.controller.params.config import ControllerConfig, GaitParams, default_config
from compliant_walk.controller.params.presets import GAIT_MODES, MODE_CONTROLLER, MODE_GAIT, STATIC_GAIT
from compliant_walk.controller.params.robot_defaults import robot_defaults
from compliant_walk.errors import ConfigError
from compliant_walk.robot.description import TAEMU
from compliant_walk.scenarios import Scenario, load_scenario, scenario_from_dict


@pytest.mark.parametrize("mode", GAIT_MODES)
def test_a_python_gait_of_a_mode_is_the_toml_gait_of_that_mode(mode):
    from_toml = scenario_from_dict({"gait": {"mode": mode}})
    assert GaitParams(mode=mode) == from_toml.gait
    assert Scenario(name="scenario", gait=GaitParams(mode=mode)) == dataclasses.replace(from_toml, source=None)


def test_the_dynamic_gait_from_python_takes_the_dynamic_step_values():
    gait = GaitParams(mode="dynamic", steps=4)
    assert (gait.step_length_m, gait.step_width_m, gait.lift_height_m) == (0.4, 0.25, 0.06)
    assert (gait.double_support_s, gait.single_support_s) == (0.15, 0.6)


def test_a_value_set_explicitly_wins_over_the_modes_default():
    gait = GaitParams(mode="quasi-dynamic", step_width_m=0.3)
    assert gait.step_width_m == 0.3 and gait.double_support_s == MODE_GAIT["quasi-dynamic"]["double_support_s"]
    assert gait == scenario_from_dict({"gait": {"mode": "quasi-dynamic", "step_width": 0.3}}).gait


def test_the_shipped_dynamic_scenario_uses_the_dynamic_gains_it_does_not_set():
    scenario = load_scenario("dynamic")
    for name, value in MODE_CONTROLLER["dynamic"].items():
        assert scenario.controller.flat()[name] == value, name
    assert default_config("dynamic") == ControllerConfig.from_flat(MODE_CONTROLLER["dynamic"])


def test_default_config_is_exported_at_the_top_level():
    import compliant_walk

    assert compliant_walk.default_config is default_config and "default_config" in compliant_walk.__all__


def test_an_unknown_mode_is_a_config_error_naming_the_choices():
    with pytest.raises(ConfigError, match=r'gait\.mode.*"static", "quasi-dynamic", "dynamic"'):
        GaitParams(mode="running")


def test_the_shipped_robots_defaults_are_the_presets_as_they_are():
    for mode in GAIT_MODES:
        defaults = robot_defaults(TAEMU, mode)
        assert defaults.gait == {**STATIC_GAIT, **MODE_GAIT[mode]}
        assert defaults.controller == MODE_CONTROLLER[mode]


def test_a_scaled_robots_mode_values_scale_as_its_static_ones():
    """TALOS: each quasi-dynamic step value is the preset times the robot's ratio of its
    scaled static value to TaeMu's, to 1 mm / 1 ms (the rounding of robot_defaults)."""
    scenario = load_scenario("talos-level")
    static = robot_defaults(scenario.robot, "static").gait
    quasi = robot_defaults(scenario.robot, "quasi-dynamic").gait
    assert static["step_width_m"] != STATIC_GAIT["step_width_m"]
    for name, value in MODE_GAIT["quasi-dynamic"].items():
        assert quasi[name] == pytest.approx(value * static[name] / STATIC_GAIT[name], abs=5e-4), name
    assert quasi["step_length_m"] == static["step_length_m"]
    assert scenario.gait == GaitParams(**{**static, "steps": scenario.gait.steps})


def test_a_controller_built_in_python_takes_its_modes_gains_as_a_scenario_file_does():
    from compliant_walk.controller.controller import CompliantWalkController
    gait = GaitParams(mode="dynamic", steps=2)
    controller = CompliantWalkController(gait, warm_up=False)
    from_toml = scenario_from_dict({"gait": {"mode": "dynamic", "steps": 2}})
    assert controller.config == from_toml.controller == default_config("dynamic")
    assert controller.config.com_plan.height_m == 0.64


def test_the_standing_pose_of_a_dynamic_gait_without_a_config_is_at_its_modes_com_height():
    """standing_pose and the controller take the same default gains: the dynamic CoM 0.64 m
    above the soles (to 1 mm: the pose is solved by IK)."""
    import mujoco

    from compliant_walk import standing_pose
    from compliant_walk.robot import load_robot_model
    model = load_robot_model()
    data = mujoco.MjData(model)
    standing_pose(model, data, gait=GaitParams(mode="dynamic", steps=2))
    assert data.subtree_com[1][2] == pytest.approx(0.64, abs=1e-3)
