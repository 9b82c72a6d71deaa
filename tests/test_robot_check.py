"""``compliant-walk robot check ROBOT``: what is derived, every fix and warning, the torque
margins, and exit 0 / 2; ``run`` performs the same check first."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from compliant_walk.cli import main
from compliant_walk.controller.params.robot_defaults import derating
from compliant_walk.controller.params.robot_torques import WALK_HEADROOM
from compliant_walk.errors import EXIT_BAD_INPUT, EXIT_OK
from compliant_walk.robot.description import load_robot
from test_robots import needs_robot_data

ROBOTS = Path(__file__).parent / "robots"
LEVEL_TORQUE_NM = {"taemu": 79.0}  # README, "Measured": the largest torque of `level`


def _check(capsys, robot: str) -> tuple[int, str]:
    code = main(["robot", "check", robot])
    out = capsys.readouterr()
    return code, out.out + out.err


def test_taemu_checks_with_its_shipped_numbers(capsys) -> None:
    code, out = _check(capsys, "taemu")
    assert code == EXIT_OK and "verdict: can walk" in out
    assert "mass: 62.2 kg" in out and "leg length 0.810 m" in out and "gait (static): step 0.200 m, width 0.300 m" in out
    assert "fall: trunk below 0.450 m" in out and "fix:" not in out


def test_the_static_torques_predict_taemus_largest_level_torque_within_the_headroom() -> None:
    check = derating(load_robot("taemu")).check
    largest = max(j.static_nm for j in check.joints)
    # the walk's largest torque lies between the static one and the static one x WALK_HEADROOM
    assert largest <= LEVEL_TORQUE_NM["taemu"] <= WALK_HEADROOM * largest


@needs_robot_data
def test_romeos_hip_roll_is_named_and_its_gait_derated(capsys) -> None:
    pytest.importorskip("trimesh")
    code, out = _check(capsys, str(ROBOTS / "romeo.toml"))
    assert code == EXIT_OK and "derated: step width 0.276 -> 0.192 m" in out
    assert "warning: joint 'LHipRoll' works at its limit" in out
    assert "fix: inertias repaired" in out and "converted to STL" in out


@needs_robot_data
def test_a_joint_too_weak_for_the_static_gait_fails_the_check_and_the_run(tmp_path: Path, capsys) -> None:
    pytest.importorskip("trimesh")
    toml = tmp_path / "weak.toml"
    text = (ROBOTS / "romeo.toml").read_text()
    toml.write_text(text + "\n[torque_limits]\nLKneePitch = 5.0\nRKneePitch = 5.0\n")
    code, out = _check(capsys, str(toml))
    assert code == EXIT_BAD_INPUT and re.search(r"verdict: cannot walk: joint '[LR]KneePitch' cannot carry the static", out)
    scenario = tmp_path / "walk.toml"
    scenario.write_text('[robot]\nmodel = "weak.toml"\n[gait]\nsteps = 2\n')
    out_dir = tmp_path / "out"
    assert main(["run", str(scenario), "--out", str(out_dir)]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert not out_dir.exists() and "weak.toml" in err and "KneePitch" in err


def test_a_robot_that_is_not_there_is_exit_2_naming_it(capsys) -> None:
    code, out = _check(capsys, "no/such/robot.toml")
    assert code == EXIT_BAD_INPUT and "no/such/robot.toml" in out and "Traceback" not in out


@needs_robot_data
@pytest.mark.parametrize("robot, mass", [("talos", "90.3 kg"), ("g1", "33.3 kg")])
def test_talos_and_g1_check_with_no_fix_and_no_derating(capsys, robot: str, mass: str) -> None:
    code, out = _check(capsys, robot)
    assert code == EXIT_OK and f"mass: {mass}" in out and "verdict: can walk" in out
    assert "fix:" not in out and "derated:" not in out and "negated" not in out


@needs_robot_data
def test_the_check_prints_every_gait_the_dynamic_coms_reason_and_the_robots_gait_region(capsys) -> None:
    """The G1: the three derived gaits, its dynamic CoM raised from the scaled 0.552 m with the
    joint that asked too much of its range, and its gait region (dynamic steps up to 0.851 x
    TaeMu's 0.4 m); TaeMu's region is the measured one and its dynamic CoM is the mode's."""
    code, out = _check(capsys, "g1")
    assert code == EXIT_OK
    assert "gait (quasi-dynamic): step 0.170 m, width 0.178 m" in out
    assert re.search(r"gait \(dynamic\): step 0.340 m, width 0.178 m, .*CoM 0.59\d m \(raised from the mode's "
                     r"scaled 0.552 m, at which left_ankle_pitch_joint would use 1.2\d of its range", out)
    assert "gait region (TaeMu's sized to the legs: lengths x 0.851" in out
    assert "  dynamic: step_length [0, 0.34] m, step_width [0.129, 0.214] m" in out
    code, out = _check(capsys, "taemu")
    assert code == EXIT_OK and "gait region (measured on TaeMu):" in out and "raised" not in out
    assert "  dynamic: step_length [0, 0.4] m, step_width [0.2, 0.3] m" in out
