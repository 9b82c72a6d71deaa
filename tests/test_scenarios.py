"""The scenario format: shipped files load, defaults apply, and every bad value is named.

Float comparisons use a tolerance of 1e-12 (values come straight from TOML literals).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from compliant_walk.controller.params.config import ControllerConfig, GaitParams
from compliant_walk.errors import ConfigError, UnknownScenarioError
from compliant_walk.scenarios import (
    GAIT_KEYS,
    PlantSpec,
    RockerSpec,
    Scenario,
    SimSpec,
    StepSpec,
    TerrainSpec,
    load_scenario,
    scenario_from_dict,
    scenario_key_docs,
    shipped_names,
    shipped_scenarios,
)

TOL = 1e-12


def write(tmp_path: Path, text: str, name: str = "my.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def config_error(tmp_path: Path, text: str) -> str:
    """The message of the ConfigError that loading ``text`` from my.toml raises."""
    with pytest.raises(ConfigError) as info:
        load_scenario(write(tmp_path, text))
    return str(info.value)


def test_every_shipped_scenario_loads_and_level_and_stand_are_shipped() -> None:
    scenarios = shipped_scenarios()
    names = [s.name for s in scenarios]
    assert {"level", "stand"} <= set(names)
    assert names == sorted(names)
    assert names == shipped_names()
    for s in scenarios:
        assert isinstance(s, Scenario) and s.description and s.source and Path(s.source).is_file()


def test_level_has_the_papers_static_gait_on_flat_ground() -> None:
    s = load_scenario("level")
    g = s.gait
    assert (s.name, g.mode, g.steps) == ("level", "static", 10)
    assert s.description == "Blind static walk on level ground (paper III-A)"
    assert g.step_length_m == pytest.approx(0.20, abs=TOL)
    assert g.step_width_m == pytest.approx(0.30, abs=TOL)
    assert g.lift_height_m == pytest.approx(0.20, abs=TOL)
    assert g.double_support_s == pytest.approx(2.0, abs=TOL)
    assert g.single_support_s == pytest.approx(1.5, abs=TOL)
    assert s.terrain.type == "flat" and s.terrain.rocker is None and s.terrain.step is None
    assert s.plant == PlantSpec() and s.pushes == () and s.sim == SimSpec()


def test_stand_is_sixty_seconds_without_steps() -> None:
    s = load_scenario("stand")
    assert s.gait.steps == 0
    assert s.sim.duration == pytest.approx(60.0, abs=TOL)


def test_an_empty_file_gets_every_default_and_its_stem_as_name(tmp_path: Path) -> None:
    s = load_scenario(write(tmp_path, "", "my walk.toml"))
    assert s.name == "my-walk" and s.description == ""
    assert s.gait == GaitParams() and s.terrain == TerrainSpec() and s.plant == PlantSpec()
    assert s.sim == SimSpec() and s.controller == ControllerConfig() and s.pushes == ()
    assert s.sim.substeps == 2
    assert s.source == str(tmp_path / "my walk.toml")


def test_plant_pushes_sim_and_controller_tables_are_read(tmp_path: Path) -> None:
    s = load_scenario(write(tmp_path, """
        [plant]
        mass_scale = 1.1
        com_offset = [0.01, 0, -0.02]
        [[push]]
        start = 4
        force = [0.0, 40.0, 0.0]
        [[push]]
        start = 6.0
        duration = 0.2
        force = [-10, 0, 0]
        [sim]
        seed = 7
        duration = 12.5
        [controller]
        com_kp_xy = 30.0
        swing_kp = [1, 2, 3, 4, 5]
    """))
    assert s.plant.mass_scale == pytest.approx(1.1, abs=TOL) and s.plant.com_offset == (0.01, 0.0, -0.02)
    assert [(p.start, p.duration, p.force) for p in s.pushes] == [
        (4.0, 0.1, (0.0, 40.0, 0.0)), (6.0, 0.2, (-10.0, 0.0, 0.0))]
    assert (s.sim.seed, s.sim.duration) == (7, 12.5)
    assert s.controller.com_regulator.kp_xy == 30.0 and s.controller.swing.kp == (1.0, 2.0, 3.0, 4.0, 5.0)


def test_quasi_dynamic_mode_brings_the_papers_III_C_defaults(tmp_path: Path) -> None:
    g = load_scenario(write(tmp_path, '[gait]\nmode = "quasi-dynamic"\n')).gait
    assert g.mode == "quasi-dynamic"
    assert (g.step_width_m, g.double_support_s, g.single_support_s) == pytest.approx((0.25, 1.5, 1.2), abs=TOL)
    assert (g.step_length_m, g.lift_height_m) == pytest.approx((0.20, 0.20), abs=TOL)


def test_values_stated_in_a_quasi_dynamic_file_win_over_its_defaults(tmp_path: Path) -> None:
    g = load_scenario(write(tmp_path, '[gait]\nmode = "quasi-dynamic"\nstep_width = 0.2\n')).gait
    assert (g.step_width_m, g.double_support_s) == pytest.approx((0.20, 1.5), abs=TOL)


def test_rocker_and_step_terrain_fill_their_defaults(tmp_path: Path) -> None:
    rocker = load_scenario(write(tmp_path, '[terrain]\ntype = "rocker"\naxis = "along"\n')).terrain
    assert rocker.step is None and rocker.rocker == RockerSpec(axis="along")
    assert rocker.rocker.position == (1.0, 0.0) and rocker.rocker.max_slope_deg == 5.0
    step = load_scenario(write(tmp_path, '[terrain]\ntype = "step"\nheight = -0.03\nlength = 1\n')).terrain
    assert step.rocker is None and step.step == StepSpec(height=-0.03, length=1.0)
    assert step.step.position == pytest.approx(0.8, abs=TOL)


@pytest.mark.parametrize(("text", "key", "expected"), [
    ("colour = 1", "colour", "name, description, gait"),
    ("[gait]\nstride = 0.2", "gait.stride", "step_length"),
    ("[plant]\nmass = 60", "plant.mass", "mass_scale"),
    ("[controller]\nkp = 1", "controller.kp", "com_kp_xy"),
    ('[terrain]\ntype = "step"\nwidth = 1.0', "terrain.width", "Valid keys: height, length, position, type"),
    ('[terrain]\nlength = 1.0', "terrain.length", "unknown key for terrain type 'flat'"),
])
def test_an_unknown_key_is_named_with_the_valid_keys(tmp_path: Path, text: str, key: str, expected: str) -> None:
    message = config_error(tmp_path, text)
    assert "my.toml" in message and f"'{key}'" in message and "unknown key" in message and expected in message


@pytest.mark.parametrize(("text", "key", "expected"), [
    ('[gait]\nstep_length = "long"', "gait.step_length", "[-0.2, 0.52] m"),
    ("[gait]\nsteps = 2.5", "gait.steps", "[0, 10000]"),
    ('[gait]\nmode = "run"', "gait.mode", '"static", "quasi-dynamic"'),
    ("[plant]\nlock_hip_yaw = 1", "plant.lock_hip_yaw", "true or false"),
    ("[plant]\ncom_offset = [0.0, 0.0]", "plant.com_offset", "3 numbers, each in [-0.1, 0.1] m"),
    ("gait = 3", "gait", "table"),
    ("[push]\nstart = 1.0\nforce = [0, 1, 0]", "push", "[[push]]"),
    ("name = 5", "name", "string"),
])
def test_a_wrong_type_is_named_with_what_was_expected(tmp_path: Path, text: str, key: str, expected: str) -> None:
    message = config_error(tmp_path, text)
    assert "my.toml" in message and f"'{key}'" in message and expected in message


@pytest.mark.parametrize(("text", "key", "valid"), [
    ("[gait]\nstep_length = 0.9", "gait.step_length", "valid range [-0.2, 0.52] m"),
    ("[gait]\nsteps = -1", "gait.steps", "[0, 10000]"),
    ("[gait]\ndouble_support = 0.05", "gait.double_support", "[0.1, 5.0] s"),
    ("[plant]\nfriction = 0", "plant.friction", "(0.0, 3.0]"),
    ("[plant]\ncom_offset = [0, 0.2, 0]", "plant.com_offset", "[-0.1, 0.1] m"),
    ("[sim]\nphysics_dt = 0.005", "sim.physics_dt", "(0.0, 0.002] s"),
    ("[[push]]\nstart = 1.0\nduration = 6\nforce = [0, 1, 0]", "push[0].duration", "(0.0, 5.0] s"),
    ("[controller]\ncom_height_m = 1.0", "controller.com_height_m", "[0.55, 0.8] m"),
])
def test_an_out_of_range_value_is_named_with_its_valid_range(tmp_path: Path, text: str, key: str, valid: str) -> None:
    message = config_error(tmp_path, text)
    assert "my.toml" in message and f"'{key}'" in message and "out of range" in message and valid in message


def test_the_message_reads_file_key_value_and_range(tmp_path: Path) -> None:
    message = config_error(tmp_path, "[gait]\nstep_length = 0.9")
    assert message == f"{tmp_path / 'my.toml'}: key 'gait.step_length': 0.9 is out of range; valid range [-0.2, 0.52] m"


@pytest.mark.parametrize(("lines", "key", "valid"), [
    ("length = -1.0", "terrain.length", "(0.0, 10.0] m"),
    ("max_slope_deg = 45", "terrain.max_slope_deg", "(0.0, 45.0) deg"),
    ("max_slope_deg = 0.0", "terrain.max_slope_deg", "(0.0, 45.0) deg"),
    ('axis = "diagonal"', "terrain.axis", '"across", "along"'),
    ("axis_height = 0.0", "terrain.axis_height", "(0.0, 0.3] m"),
    ("position = 1.0", "terrain.position", "2 numbers"),
])
def test_a_bad_rocker_board_is_rejected_naming_the_key(tmp_path: Path, lines: str, key: str, valid: str) -> None:
    message = config_error(tmp_path, f'[terrain]\ntype = "rocker"\n{lines}\n')
    assert "my.toml" in message and f"'{key}'" in message and valid in message


def test_a_bad_step_and_an_unknown_terrain_type_are_rejected(tmp_path: Path) -> None:
    message = config_error(tmp_path, '[terrain]\ntype = "step"\nheight = 0.3\n')
    assert "my.toml" in message and "'terrain.height'" in message and "[-0.2, 0.2] m" in message
    message = config_error(tmp_path, '[terrain]\ntype = "step"\nposition = [1.0, 0.0]\n')
    assert "'terrain.position'" in message and "expected a number" in message
    message = config_error(tmp_path, '[terrain]\ntype = "hill"\n')
    assert "'terrain.type'" in message and '"flat", "rocker", "step", "ramp"' in message


@pytest.mark.parametrize("control_period", [0.0025, 0.0015])
def test_a_control_period_that_is_not_a_multiple_of_physics_dt_is_rejected(
        tmp_path: Path, control_period: float) -> None:
    message = config_error(tmp_path, f"[sim]\nphysics_dt = 0.001\ncontrol_period = {control_period}\n")
    assert "my.toml" in message and "'sim.control_period'" in message and "multiple" in message


def test_a_control_period_that_is_a_multiple_within_1e_9_is_accepted(tmp_path: Path) -> None:
    sim = load_scenario(write(tmp_path, "[sim]\nphysics_dt = 0.0005\ncontrol_period = 0.003\n")).sim
    assert sim.substeps == 6


def test_a_push_must_state_start_and_force(tmp_path: Path) -> None:
    message = config_error(tmp_path, "[[push]]\nstart = 1.0\n")
    assert "my.toml" in message and "'push[0].force'" in message and "required" in message


def test_a_toml_syntax_error_names_the_file(tmp_path: Path) -> None:
    message = config_error(tmp_path, "[gait\nsteps = 3\n")
    assert message.startswith(str(tmp_path / "my.toml")) and "TOML" in message


def test_an_unknown_scenario_name_lists_the_shipped_names() -> None:
    with pytest.raises(UnknownScenarioError) as info:
        load_scenario("no-such-scenario")
    assert "no-such-scenario" in str(info.value) and "level" in str(info.value) and "stand" in str(info.value)


def test_a_missing_scenario_file_is_an_unknown_scenario(tmp_path: Path) -> None:
    with pytest.raises(UnknownScenarioError, match="missing.toml"):
        load_scenario(str(tmp_path / "missing.toml"))


def test_with_steps_replaces_only_the_step_count_and_validates_it() -> None:
    level = load_scenario("level")
    two = level.with_steps(2)
    assert two.gait.steps == 2 and two.gait.step_length_m == level.gait.step_length_m and level.gait.steps == 10
    with pytest.raises(ConfigError, match=r"gait\.steps.*\[0, 10000\]"):
        level.with_steps(-1)


def test_scenario_from_dict_needs_no_file() -> None:
    s = scenario_from_dict({"name": "x", "gait": {"steps": 3}}, source=None)
    assert s.name == "x" and s.gait.steps == 3 and s.source is None
    with pytest.raises(ConfigError) as info:
        scenario_from_dict({"gait": {"step_length": 1.0}}, source=None)
    assert info.value.key == "gait.step_length" and info.value.source is None


def test_every_documented_key_is_accepted_with_its_default(tmp_path: Path) -> None:
    """The key reference (compliant-walk describe) and the loader agree on the names."""
    keys = {key for key, *_ in scenario_key_docs()}
    assert {"gait.step_length", "terrain.max_slope_deg", "plant.gyro_noise", "sim.control_period",
            "push.force", "controller.com_kp_xy"} <= keys
    gait_keys = {k.split(".", 1)[1] for k in keys if k.startswith("gait.")}
    assert gait_keys == set(GAIT_KEYS)
    defaults = GaitParams()
    lines = [f"{key} = {json.dumps(getattr(defaults, field))}" for key, field in GAIT_KEYS.items()
             if getattr(defaults, field) is not None]  # an optional key (goal) is absent by default: TOML has no null
    assert load_scenario(write(tmp_path, "[gait]\n" + "\n".join(lines) + "\n")).gait == defaults
