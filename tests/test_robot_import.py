"""Importing robots as other labs ship them: Romeo and iCub of example-robot-data 6.0.0
(Collada meshes, broken inertias, a trunk below the URDF's root, iCub's -x root, z-down foot
frames and -y pitch axes), each fix reported in one line, and the failures that remain
one error naming the robot TOML and the key."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from compliant_walk.cli import main
from compliant_walk.controller.params.robot_size import fall_trunk_height_m, robot_size
from compliant_walk.controller.safety.robot_limits import safety_limits
from compliant_walk.errors import EXIT_BAD_INPUT, ConfigError
from compliant_walk.robot import import_fixes
from compliant_walk.robot.adapter import imported_robot
from compliant_walk.robot.description import TAEMU, load_robot
from compliant_walk.scenarios import load_scenario_file
from compliant_walk.sim.closed_loop import simulate
from test_robots import needs_robot_data

ROBOTS = Path(__file__).parent / "robots"
pytest.importorskip("trimesh", reason="needs trimesh (extra 'mesh')")
pytestmark = needs_robot_data


def _robot(name: str):
    return load_robot(str(ROBOTS / f"{name}.toml"))


def test_romeos_collada_meshes_are_converted_and_its_massless_fingers_repaired() -> None:
    fixes = imported_robot(_robot("romeo")).fixes
    assert any("converted to STL with trimesh" in f and ".dae" in f for f in fixes)
    repaired = next(f for f in fixes if f.startswith("inertias repaired"))
    assert "LFinger11Link" in repaired and "RThumb3Link" in repaired and "LHipPitchLink" not in repaired
    assert any(f.startswith("trunk 'body' made the root") and "base_link" in f for f in fixes)


def test_icubs_frames_and_axis_signs_are_found_and_made_conventional() -> None:
    imp = imported_robot(_robot("icub"))
    conv = imp.conventions
    assert conv.forward_in_file == "-x" and conv.trunk_turned
    # the axes a user had to negate by hand: hip pitch and knee, the right hip yaw, hip roll and ankle roll
    assert set(conv.flipped) == {"l_hip_pitch", "l_knee", "r_hip_yaw", "r_hip_roll", "r_hip_pitch", "r_knee",
                                 "r_ankle_roll"}
    assert len(conv.feet_turned) == 2  # z-down foot frames


def test_icubs_sole_is_measured_on_its_foot_collision_mesh_within_a_centimetre() -> None:
    size = robot_size(_robot("icub"))
    # the y-up Collada foot mesh, turned to z up: about 0.157 m long and 0.061 m wide
    assert size.foot_length_m == pytest.approx(0.157, abs=0.01) and size.foot_width_m == pytest.approx(0.061, abs=0.01)


def test_the_fall_checks_are_sized_by_the_leg_length() -> None:
    icub = _robot("icub")
    ratio = robot_size(icub).leg_m / robot_size(TAEMU).leg_m
    assert fall_trunk_height_m(icub) == pytest.approx(fall_trunk_height_m(TAEMU) * ratio, abs=1e-3)
    assert safety_limits(icub).fall_com_height_m == pytest.approx(safety_limits(TAEMU).fall_com_height_m * ratio,
                                                                  abs=1e-3)


def test_without_trimesh_the_collada_meshes_are_dropped_and_the_sole_needs_its_size(monkeypatch) -> None:
    monkeypatch.setattr(import_fixes, "_trimesh", lambda: None)
    imported_robot.cache_clear()
    try:
        with pytest.raises(ConfigError) as err:
            imported_robot(_robot("icub"))
        assert err.value.key == "sole.left" and "icub.toml" in str(err.value) and "compliant-walk[mesh]" in str(err.value)
    finally:
        imported_robot.cache_clear()


def test_an_unknown_mesh_package_is_one_error_naming_the_packages_key(tmp_path: Path) -> None:
    urdf = tmp_path / "r.urdf"
    text = (ROBOTS / "icub.toml").read_text()
    source = load_robot(str(ROBOTS / "icub.toml")).file
    urdf.write_text(Path(source).read_text().replace("package://example-robot-data/", "package://nowhere/"))
    toml = tmp_path / "r.toml"
    toml.write_text(text.replace('file = "{example-robot-data}/robots/icub_description/robots/icub_reduced.urdf"',
                                 'file = "r.urdf"'))
    with pytest.raises(ConfigError) as err:
        imported_robot(load_robot(str(toml)))
    assert err.value.key == "packages.nowhere" and "r.toml" in str(err.value)


def test_run_with_a_robot_that_cannot_be_imported_exits_2_and_writes_nothing(tmp_path: Path, capsys) -> None:
    toml = tmp_path / "r.toml"
    toml.write_text((ROBOTS / "icub.toml").read_text().replace('left = "l_sole"', 'left = "l_toe"'))
    scenario = tmp_path / "walk.toml"
    scenario.write_text('[robot]\nmodel = "r.toml"\n[gait]\nsteps = 2\n')
    out = tmp_path / "out"
    assert main(["run", str(scenario), "--out", str(out)]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert not out.exists() and "r.toml" in err and "sole.left" in err and "Traceback" not in err


@pytest.mark.slow
def test_icub_walks_three_static_steps_from_its_own_urdf(tmp_path: Path) -> None:
    scenario = tmp_path / "walk.toml"
    scenario.write_text(f'[robot]\nmodel = "{ROBOTS / "icub.toml"}"\n[gait]\nsteps = 3\n')
    result = simulate(load_scenario_file(scenario))
    assert not result.fell and result.error is None and result.steps_completed == 3
    forward = result.log["com_true_world"][-1, 0] - result.log["com_true_world"][0, 0]
    step = load_scenario_file(scenario).gait.step_length_m
    assert 2.0 * step < forward < 3.5 * step  # forward (not backward: its file faces -x), about 3 steps
    assert np.isfinite(result.log["tau_desired"]).all()
