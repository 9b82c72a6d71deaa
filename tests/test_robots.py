"""Robot descriptions: TaeMu through the names value, a user's robot TOML compiled by the
adapter, name errors, the differential swing IK, and (with the optional example-robot-data)
TALOS and G1 standing and walking."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import mujoco
import numpy as np
import pytest

from compliant_walk.analysis.gait_speed import mean_speed_m_s
from compliant_walk.cli import main
from compliant_walk.controller.params.robot_defaults import scaled_defaults
from compliant_walk.controller.params.robot_size import robot_size
from compliant_walk.controller.swing.differential_ik import DifferentialLegIK, leg_ik
from compliant_walk.controller.swing.swing_ik import LegIK
from compliant_walk.errors import EXIT_BAD_INPUT, ConfigError
from compliant_walk.plant.build import PlantOptions, build_plant_model
from compliant_walk.robot import load_robot_model, names, robot_xml_path
from compliant_walk.robot.adapter import robot_names
from compliant_walk.robot.description import TAEMU, load_robot
from compliant_walk.robot.robot_names import TAEMU_NAMES
from compliant_walk.scenarios import load_scenario, load_scenario_file
from compliant_walk.sim.closed_loop import simulate
from robot_data import has_robot_data

TAEMU_LEGS = '''[legs]
left = ["left_hip_yaw", "left_hip_roll", "left_hip_pitch", "left_knee", "left_ankle_pitch", "left_ankle_roll"]
right = ["right_hip_yaw", "right_hip_roll", "right_hip_pitch", "right_knee", "right_ankle_pitch", "right_ankle_roll"]
'''


# example-robot-data has no Python module to importorskip: it ships model files only
needs_robot_data = pytest.mark.skipif(not has_robot_data(), reason="needs example-robot-data (extra 'robots')")


def bare_taemu(folder: Path) -> Path:
    """TaeMu's MJCF without its motors, sensors, sites, contact geoms, locks and floor: a
    user's model that the adapter must complete."""
    spec = mujoco.MjSpec.from_file(str(robot_xml_path()))
    for elements in (spec.actuators, spec.sensors, spec.sites, spec.equalities, spec.keys):
        for element in list(elements):
            spec.delete(element)
    for geom in list(spec.geoms):
        if geom.name and ("contact" in geom.name or "sole" in geom.name or geom.name == "floor"):
            spec.delete(geom)
    spec.compile()
    path = folder / "bare.xml"
    path.write_text(spec.to_xml())
    return path


TAEMU_LIMITS = "[torque_limits]\n" + "".join(
    f"{side}_{joint} = {limit}\n" for side in ("left", "right")
    for joint, limit in zip(names.LEG_JOINT_KINDS, (300, 300, 300, 300, 200, 100), strict=True))


def robot_toml(folder: Path, legs: str = TAEMU_LEGS, top: str = 'trunk = "trunk"\nimu = "trunk"\n',
               tables: str = TAEMU_LIMITS) -> Path:
    bare = bare_taemu(folder)
    path = folder / "mine.toml"
    path.write_text(f'name = "mine"\nfile = "{bare.name}"\n{top}\n{legs}\n'
                    f"[sole]\nlength = 0.25\nwidth = 0.15\ncentre = [0.025, 0.0, -0.09]\n{tables}")
    return path


def scenario_toml(folder: Path, robot: Path, steps: int = 0, extra: str = "") -> Path:
    path = folder / "walk.toml"
    path.write_text(f'[robot]\nmodel = "{robot.name}"\n[gait]\nsteps = {steps}\n{extra}')
    return path


def test_taemu_names_are_the_shipped_constants() -> None:
    n = TAEMU_NAMES
    assert n.joints == names.JOINTS and n.active_joints == names.ACTIVE_JOINTS and n.motors == names.MOTORS
    assert n.joint_torque_sensors == names.JOINT_TORQUE_SENSORS and n.corner_sites == names.CORNER_SITES
    assert robot_names(TAEMU) == n and load_scenario("level").robot is TAEMU
    assert scaled_defaults(TAEMU) == ({}, {})


def test_the_closed_form_ik_reads_taemus_geometry_from_joint_anchors() -> None:
    ik = LegIK(load_robot_model(), "left")
    assert ik.hip_in_trunk_m.tolist() == [0.0, 0.1, 0.0] and ik.thigh_m == 0.36 and ik.shank_m == 0.36
    assert ik.sole_in_foot_m.tolist() == [0.025, 0.0, -0.09]


def test_the_differential_ik_agrees_with_the_closed_form() -> None:
    model = load_robot_model()
    for side in names.SIDES:
        exact, numeric = LegIK(model, side), DifferentialLegIK(model, side)
        y = 0.15 if side == "left" else -0.15
        for sole, pitch in (((0.0, y, -0.72), 0.0), ((0.12, y, -0.68), 0.1), ((-0.1, y + 0.03, -0.62), -0.05)):
            rot = np.array([[np.cos(pitch), 0, np.sin(pitch)], [0, 1, 0], [-np.sin(pitch), 0, np.cos(pitch)]])
            q = numeric.sole_angles(np.array(sole), rot)
            assert np.allclose(q, exact.sole_angles(np.array(sole), rot), atol=2e-3), (side, sole)
            d = numeric.data  # posed at the solution: the sole centre where asked, tilted as asked
            site = d.site_xpos[numeric.site]
            foot = d.site_xmat[numeric.site].reshape(3, 3)
            assert np.allclose(site, sole, atol=1e-5) and np.allclose(foot[2], rot[2], atol=1e-5)


def test_a_users_mjcf_is_completed_and_matches_taemu(tmp_path: Path) -> None:
    desc = load_robot(str(robot_toml(tmp_path)), scenario=None)
    model, shipped = load_robot_model(desc), load_robot_model()
    assert (model.nq, model.nv, model.nu) == (shipped.nq, shipped.nv, shipped.nu)
    assert robot_names(desc).foot_bodies == ("left_foot", "right_foot")
    assert np.allclose(model.actuator_ctrlrange, shipped.actuator_ctrlrange)
    size, ref = robot_size(desc), robot_size(TAEMU)
    assert size.mass_kg == pytest.approx(ref.mass_kg) and size.leg_m == pytest.approx(ref.leg_m)
    gait, cfg = scaled_defaults(desc)
    assert gait["step_width_m"] == pytest.approx(0.30) and cfg["com_kp_xy"] == pytest.approx(40.0, rel=0.01)


def test_a_users_robot_stands_and_walks_two_steps(tmp_path: Path) -> None:
    scenario = load_scenario_file(scenario_toml(tmp_path, robot_toml(tmp_path), steps=2))
    result = simulate(scenario)
    assert not result.fell and result.error is None and result.steps_completed == 2


@pytest.mark.parametrize("change, key, expected", [
    (("left_knee", "left_kne"), "legs.left[3]", "no joint named 'left_kne'"),
    (('trunk = "trunk"', 'trunk = "torso"'), "trunk", "no body named 'torso'"),
    (('imu = "trunk"', 'imu = "imu_box"'), "imu", "no site or body named 'imu_box'"),
    (("right_ankle_roll = 100", "right_ankle_rol = 100"), "torque_limits.right_ankle_rol", "not a leg joint"),
])
def test_a_misspelt_name_is_one_error_listing_the_files_names(tmp_path: Path, change, key, expected) -> None:
    path = robot_toml(tmp_path)
    path.write_text(path.read_text().replace(*change))
    with pytest.raises(ConfigError) as err:
        load_scenario_file(scenario_toml(tmp_path, path))
    message = str(err.value)
    assert err.value.key == key and "mine.toml" in message and expected in message
    if "no joint" in expected:
        assert "left_knee" in message and "right_ankle_roll" in message  # the names the file has
    if "no body" in expected:
        assert "left_shank" in message


def test_a_held_joint_that_is_not_there_is_named(tmp_path: Path) -> None:
    path = robot_toml(tmp_path, tables=TAEMU_LIMITS + "[hold]\nwaist = 0.1\n")
    with pytest.raises(ConfigError, match="no joint named 'waist'.*left_hip_yaw"):
        load_scenario_file(scenario_toml(tmp_path, path))


def test_run_with_a_bad_robot_exits_2_and_writes_nothing(tmp_path: Path, capsys) -> None:
    path = robot_toml(tmp_path)
    path.write_text(path.read_text().replace("left_knee", "left_kne"))
    out = tmp_path / "out"
    assert main(["run", str(scenario_toml(tmp_path, path)), "--out", str(out)]) == EXIT_BAD_INPUT
    assert not out.exists() and "left_kne" in capsys.readouterr().err


@pytest.mark.parametrize("model", ["atlas", "no/such/robot.toml"])
def test_an_unknown_robot_is_rejected(tmp_path: Path, model: str) -> None:
    path = tmp_path / "s.toml"
    path.write_text(f'[robot]\nmodel = "{model}"\n')
    with pytest.raises(ConfigError, match="taemu, talos, g1"):
        load_scenario_file(path)


def test_com_height_is_checked_against_the_robot(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text("[controller]\ncom_height_m = 0.9\n")
    with pytest.raises(ConfigError, match=r"\[0.55, 0.8\] m"):
        load_scenario_file(path)


@needs_robot_data
@pytest.mark.parametrize("robot, mass_kg, limits", [
    ("talos", 90.27, (100, 160, 160, 300, 160, 100)),
    ("g1", 33.34, (88, 139, 88, 139, 35, 35)),
])
def test_talos_and_g1_compile_with_the_urdfs_effort_limits(robot: str, mass_kg: float, limits) -> None:
    desc = load_robot(robot)
    model = load_robot_model(desc)
    n = robot_names(desc)
    assert (model.nv, model.nu) == (18, 12)  # free joint + 12 leg joints: the rest is held
    assert model.body_subtreemass[model.body(n.trunk_body).id] == pytest.approx(mass_kg, abs=0.01)
    assert model.actuator_ctrlrange[:6, 1].tolist() == pytest.approx(limits)
    assert np.array_equal(model.actuator_ctrlrange[:6], model.actuator_ctrlrange[6:])
    plant = build_plant_model(PlantOptions(), None, desc)  # the same robot, with the URDF's geoms for pictures
    assert plant.body_subtreemass[plant.body(n.trunk_body).id] == pytest.approx(mass_kg, abs=0.01) and plant.ngeom > model.ngeom
    # TALOS's leg fits the closed-form IK; G1's pitch-roll-yaw hip gets the differential one
    assert type(leg_ik(model, "left", n)) is (LegIK if robot == "talos" else DifferentialLegIK)


END_FORWARD_TOL_M = 0.02  # m: the true CoM's forward travel against the README's figure
END_SIDEWAYS_TOL_M = 0.01  # m: the true CoM's sideways drift
ON_GROUND_TOL_M = 0.003  # m: every sole corner at rest on the floor (a corner sits 0.5 mm in)


@needs_robot_data
@pytest.mark.parametrize("name, forward_m", [("talos-level", 1.96), ("g1-level", 1.56)])
def test_talos_and_g1_walk_their_ten_steps_and_end_where_the_readme_says(name: str, forward_m: float) -> None:
    """The shipped scenario, all 10 steps: the true CoM ends ``forward_m`` ahead (README,
    "Use it on your own robot"; 2 cm), at most 1 cm sideways, between the two feet, and
    both soles rest flat on the floor (3 mm)."""
    scenario = load_scenario(name)
    assert scenario.gait.steps == 10
    result = simulate(scenario)
    assert result.error is None and not result.fell, f"fell at {result.fall_time} s: {result.error}"
    assert result.steps_completed == 10
    com = np.asarray(result.log["com_true_world"])
    travel = com[-1, :2] - com[0, :2]
    assert travel[0] == pytest.approx(forward_m, abs=END_FORWARD_TOL_M), f"the CoM went {travel[0]:.3f} m forward"
    assert abs(travel[1]) <= END_SIDEWAYS_TOL_M, f"the CoM drifted {travel[1]:.3f} m sideways"
    corners = np.asarray(result.log["corner_pos_world"])[-1]  # (8, 3): left sole's 4, then the right's
    assert np.abs(corners[:, 2]).max() <= ON_GROUND_TOL_M, f"sole corners end at z = {np.round(corners[:, 2], 4)} m"
    feet_x = sorted((corners[:4, 0].mean(), corners[4:, 0].mean()))
    assert feet_x[0] < com[-1, 0] < feet_x[1], f"the CoM ends at x = {com[-1, 0]:.3f} m, not between the feet {feet_x}"


@needs_robot_data
def test_g1s_derived_quasi_dynamic_width_is_rejected_in_a_short_step_saying_it_was_derived(tmp_path: Path) -> None:
    """G1's derived quasi-dynamic gait is inside its region; with a 0.6 s single support set
    (a short step on the G1: under 0.75 s x sqrt(s)), its derived width (0.178 m) is over the
    short step's (0.25 m of TaeMu's sized to the G1's hips: 0.171 m), and the error names the
    key, the robot's range and that the width was derived."""
    path = tmp_path / "qd.toml"
    path.write_text('[robot]\nmodel = "g1"\n[gait]\nmode = "quasi-dynamic"\n')
    assert load_scenario_file(path).gait.mode == "quasi-dynamic"
    path.write_text('[robot]\nmodel = "g1"\n[gait]\nmode = "quasi-dynamic"\nsingle_support = 0.6\n')
    with pytest.raises(ConfigError, match=r"gait.step_width.*at most 0.171 m wide.*on the robot g1.*"
                                          r"derived defaults.*set the key in \[gait\]"):
        load_scenario_file(path)
    path.write_text('[robot]\nmodel = "g1"\n[gait]\nmode = "quasi-dynamic"\nsingle_support = 0.6\n'
                    'step_width = 0.17\n')
    assert load_scenario_file(path).gait.step_width_m == 0.17


DYNAMIC_TEST_STEPS = 8  # of the shipped 20 (README: the 20-step speeds over the middle 10)


@needs_robot_data
@pytest.mark.slow
@pytest.mark.parametrize("name, min_speed_m_s", [("talos-dynamic", 0.45), ("g1-dynamic", 0.4)])
def test_talos_and_g1_walk_the_dynamic_gait_at_their_speed(name: str, min_speed_m_s: float) -> None:
    """The shipped dynamic scenario, cut to 8 steps: no fall, and the true CoM's speed over
    steps 1-7 (gait_speed.mean_speed_m_s) at least the issue's speed for the robot's 20 steps."""
    scenario = load_scenario(name)
    assert scenario.gait.mode == "dynamic" and scenario.gait.steps == 20
    scenario = dataclasses.replace(scenario, gait=dataclasses.replace(scenario.gait, steps=DYNAMIC_TEST_STEPS))
    result = simulate(scenario)
    assert result.error is None and not result.fell, f"fell at {result.fall_time} s: {result.error}"
    assert result.steps_completed == DYNAMIC_TEST_STEPS
    speed = mean_speed_m_s(result.log)
    assert speed is not None and speed >= min_speed_m_s, f"{speed} m/s"


@needs_robot_data
def test_the_dynamic_modes_gains_are_scaled_to_the_robot_as_its_static_ones() -> None:
    """TALOS's dynamic CoM height, trunk stiffness and swing gains are the mode's TaeMu values
    times the robot's static scaling (scaled value over the shipped default; 1e-3 relative);
    the shipped TaeMu gets the mode's values as they are."""
    from compliant_walk.controller.params.config import ControllerConfig
    from compliant_walk.controller.params.presets import controller_defaults
    from compliant_walk.controller.params.robot_defaults import robot_defaults

    mode, shipped = controller_defaults("dynamic"), ControllerConfig().flat()
    assert robot_defaults(TAEMU, "dynamic").controller == mode
    static = scaled_defaults(load_robot("talos"))[1]
    dynamic = robot_defaults(load_robot("talos"), "dynamic").controller
    for key in ("com_height_m", "base_kp_nm_rad", "base_kd_nms_rad"):
        assert dynamic[key] == pytest.approx(mode[key] * static[key] / shipped[key], rel=1e-3), key
    for got, m, s, d in zip(dynamic["swing_kp"], mode["swing_kp"], static["swing_kp"], shipped["swing_kp"], strict=True):
        assert got == pytest.approx(m * s / d, rel=1e-3)


@needs_robot_data
def test_the_push_bound_takes_the_robots_own_mass() -> None:
    """push-limit on TALOS: its bound m omega d uses TALOS's 90.3 kg, not TaeMu's 62.25 kg."""
    from compliant_walk.experiments.push_bound import model_mass_kg
    from compliant_walk.scenarios import load_scenario

    assert model_mass_kg(load_scenario("talos-level").robot) == pytest.approx(90.3, abs=0.1)
