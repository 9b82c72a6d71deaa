"""The gait region and the dynamic gait's CoM height sized to the robot
(controller/params/gait_region.py GaitRegion, robot_defaults.gait_region and
dynamic_com_height_m, controller/params/robot_ranges.py)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from compliant_walk.analysis.gait_speed import mean_speed_m_s
from compliant_walk.analysis.metrics import distance_forward
from compliant_walk.cli import main
from compliant_walk.controller.params.config import GaitParams
from compliant_walk.controller.params.gait_region import (
    BACKWARD_WIDTH_M,
    FAR_QD_STEP_M,
    LONG_DYNAMIC_STEP_M,
    MIN_STEP_TIME_S,
    RANGES,
    SHORT,
    SHORT_STEP_WIDTH_M,
    TAEMU_REGION,
)
from compliant_walk.controller.params.robot_defaults import (
    dynamic_com_height_m,
    gait_region,
    robot_defaults,
    scaled_defaults,
    taemu_dynamic_joint_use,
)
from compliant_walk.controller.params.robot_ranges import most_used
from compliant_walk.errors import EXIT_BAD_INPUT, ConfigError
from compliant_walk.robot import load_robot_model
from compliant_walk.robot.adapter import robot_names
from compliant_walk.robot.description import TAEMU, load_robot
from compliant_walk.scenarios import load_scenario, load_scenario_file
from compliant_walk.sim.closed_loop import simulate
from test_robots import needs_robot_data, robot_toml


def _combination_values(region) -> tuple:
    return (region.long_dynamic_step_m, {m: region.min_step_time_s(m) for m in MIN_STEP_TIME_S},
            {m: region.short(m) for m in SHORT}, {m: region.width(w) for m, w in SHORT_STEP_WIDTH_M.items()},
            tuple(region.width(w) for w in BACKWARD_WIDTH_M), (region.length(FAR_QD_STEP_M[0]), region.width(FAR_QD_STEP_M[1])))


def test_taemus_own_region_is_the_measured_one_exactly() -> None:
    """TAEMU_REGION (s = 1, hips 0.2 m apart) gives every range and rule value of the module, bit for bit."""
    for mode, ranges in RANGES.items():
        assert TAEMU_REGION.ranges(mode) == ranges
    assert _combination_values(TAEMU_REGION) == (LONG_DYNAMIC_STEP_M, MIN_STEP_TIME_S, SHORT, SHORT_STEP_WIDTH_M,
                                                  BACKWARD_WIDTH_M, FAR_QD_STEP_M)


def test_the_region_derived_from_taemus_model_as_any_robots_is_the_measured_one(tmp_path: Path) -> None:
    """TaeMu's MJCF imported as a user's robot: its region, derived from the leg length and hip
    spacing measured on the model, equals the measured one (every range and rule value, exactly)."""
    desc = load_robot(str(robot_toml(tmp_path)), scenario=None)
    assert not desc.prepared
    region = gait_region(desc)
    assert region.length_scale == pytest.approx(1.0, abs=1e-12) and region.hip_spacing_m == pytest.approx(0.2, abs=1e-9)
    for mode, ranges in RANGES.items():
        assert region.ranges(mode) == ranges
    assert _combination_values(region) == _combination_values(TAEMU_REGION)


@needs_robot_data
def test_a_g1_gait_outside_its_own_range_is_rejected_naming_the_key_and_the_g1s_range() -> None:
    """A 0.38 m dynamic step is inside TaeMu's range [0, 0.4] m but outside the G1's (its legs
    0.851 x TaeMu's: [0, 0.34] m); a 0.36 m one 0.17 m wide is a long step (up to 0.45 m x 0.851,
    at most the hips' 0.129 m + 0.05 m x 0.851 wide) and is accepted. The static width's lower
    bound is GaitParams' 0.125 m (the G1's scaled 0.086 m is below what GaitParams accepts)."""
    g1 = load_robot("g1")
    defaults = robot_defaults(g1, "dynamic")
    region = defaults.region
    assert region.ranges("dynamic")["step_length"] == (0.0, 0.34)
    assert region.ranges("static")["step_width"][0] == 0.125
    with pytest.raises(ConfigError, match=r"outside what the dynamic gait walks with on the robot g1, \[0.0, 0.34\] m") as info:
        GaitParams(mode="dynamic", **{**defaults.gait, "step_length_m": 0.38}, region=region)
    assert info.value.key == "gait.step_length_m"
    GaitParams(mode="dynamic", step_length_m=0.38)  # on TaeMu: inside
    long = {**defaults.gait, "step_length_m": 0.36, "step_width_m": 0.17}
    assert GaitParams(mode="dynamic", **long, region=region).step_length_m == 0.36


@needs_robot_data
def test_talos_and_g1_default_gaits_are_inside_their_regions_and_g1s_dynamic_width_is_its_own() -> None:
    """Every derived gait of both robots passes its own region; the G1's dynamic width (0.25 m
    x its static width over TaeMu's: 0.178 m) is no longer raised to TaeMu's 0.2 m."""
    for name in ("talos", "g1"):
        desc = load_robot(name)
        for mode in RANGES:
            defaults = robot_defaults(desc, mode)
            GaitParams(mode=mode, steps=4, **defaults.gait, region=defaults.region)
    assert robot_defaults(load_robot("g1"), "dynamic").gait["step_width_m"] == 0.178


@needs_robot_data
def test_the_g1s_dynamic_com_is_raised_until_its_rear_ankle_asks_no_more_than_taemus() -> None:
    """The dynamic CoM height: the scaled 0.552 m asks the G1's rear ankle for more of its range
    in the touchdown pose than TaeMu's 0.64 m asks of TaeMu's (1.08), the derived height (0.591 m)
    no more, 2 mm lower more; TALOS's scaled 0.742 m asks less and is kept."""
    ref = taemu_dynamic_joint_use()
    assert 1.0 < ref < 1.15
    g1 = load_robot("g1")
    gait, cfg = robot_defaults(g1, "dynamic").gait, robot_defaults(g1, "dynamic").controller
    model, names = load_robot_model(g1), robot_names(g1)
    scaled = round(0.64 * scaled_defaults(g1)[1]["com_height_m"] / 0.76, 3)
    use = lambda h: most_used(model, names, gait["step_length_m"], gait["step_width_m"], h)  # noqa: E731
    assert use(scaled)[1] > ref and use(scaled)[0] == "left_ankle_pitch_joint"
    assert cfg["com_height_m"] == pytest.approx(0.591, abs=2e-3) and cfg["com_height_m"] > scaled
    assert use(cfg["com_height_m"])[1] <= ref < use(cfg["com_height_m"] - 0.002)[1]
    talos = load_robot("talos")
    talos_scaled = round(0.64 * scaled_defaults(talos)[1]["com_height_m"] / 0.76, 3)
    assert robot_defaults(talos, "dynamic").controller["com_height_m"] == talos_scaled
    assert dynamic_com_height_m(TAEMU, 0.4, 0.25, 0.64, 0.76) == 0.64  # already at TaeMu's use


@needs_robot_data
def test_g1_dynamic_sets_no_step_length_or_com_height_of_its_own() -> None:
    """The shipped g1-dynamic walks the derived gait: its values are robot_defaults' (TOML sets
    mode and steps only)."""
    scenario = load_scenario("g1-dynamic")
    defaults = robot_defaults(scenario.robot, "dynamic")
    assert scenario.gait.step_length_m == defaults.gait["step_length_m"] == 0.34
    assert scenario.controller.com_plan.height_m == defaults.controller["com_height_m"]


@needs_robot_data
@pytest.mark.slow
@pytest.mark.parametrize("robot", ["talos", "g1"])
def test_talos_and_g1_walk_ten_quasi_dynamic_steps_on_level_with_the_derived_gait(robot: str, tmp_path: Path) -> None:
    """A scenario that names the robot and the mode only: its derived quasi-dynamic gait (inside
    the robot's region) walks 10 steps on level ground, no fall, the CoM at least 0.85 x 10
    derived step lengths forward (TALOS 1.98 of 2.0 m, G1 1.56 of 1.7 m measured)."""
    path = tmp_path / "qd.toml"
    path.write_text(f'[robot]\nmodel = "{robot}"\n[gait]\nmode = "quasi-dynamic"\nsteps = 10\n')
    scenario = load_scenario_file(path)
    assert scenario.gait.region is not None and scenario.gait.region.robot == robot
    result = simulate(scenario)
    assert result.error is None and not result.fell, f"fell at {result.fall_time} s"
    assert result.steps_completed == 10
    assert distance_forward(result.log) >= 0.85 * 10 * scenario.gait.step_length_m


@needs_robot_data
@pytest.mark.slow
@pytest.mark.parametrize("plant", [{"mass_scale": 0.9}, {"mass_scale": 1.1}, {"joint_noise": 0.003}])
def test_g1_dynamic_walks_off_its_nominal_point_with_the_derived_gait(plant: dict) -> None:
    """The derived g1-dynamic (no value of its own), cut to 12 of its 20 steps, with the plant's
    mass x 0.9 or x 1.1 or 0.003 rad of encoder noise (seed 0): no fall, at least the issue's
    0.4 m/s over its middle steps (0.534-0.540 m/s measured over the middle 10 of 20)."""
    scenario = load_scenario("g1-dynamic")
    scenario = dataclasses.replace(scenario, gait=dataclasses.replace(scenario.gait, steps=12),
                                   plant=dataclasses.replace(scenario.plant, **plant))
    result = simulate(scenario)
    assert result.error is None and not result.fell, f"fell at {result.fall_time} s"
    assert result.steps_completed == 12
    assert mean_speed_m_s(result.log) >= 0.4


@needs_robot_data
def test_a_scenario_file_past_the_g1s_range_exits_2_naming_the_file_the_key_and_the_range(tmp_path: Path, capsys) -> None:
    """``run`` on a G1 scenario with a 0.38 m dynamic step (TaeMu's range holds it, the G1's
    does not): exit 2 before anything runs, one line naming the file, gait.step_length and
    [0.0, 0.34] m, no traceback, nothing written."""
    path = tmp_path / "far.toml"
    path.write_text('[robot]\nmodel = "g1"\n[gait]\nmode = "dynamic"\nsteps = 4\nstep_length = 0.38\n')
    out_dir = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out_dir)]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "far.toml" in err and "gait.step_length" in err and "[0.0, 0.34] m" in err and "on the robot g1" in err
    assert "Traceback" not in err and not out_dir.exists()
