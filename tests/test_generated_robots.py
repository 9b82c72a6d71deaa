"""Generated bipeds (robot/generate.py): URDF and MJCF, 0.5-2 x TaeMu's size and mass, axis
signs, frames, mesh formats and the root varied. The package finds what was drawn, and the
robots pass ``robot check`` and walk."""

from __future__ import annotations

from pathlib import Path

import pytest

from compliant_walk.controller.params.robot_size import robot_size
from compliant_walk.robot.adapter import imported_robot
from compliant_walk.robot.description import load_robot
from compliant_walk.robot.generate import FOOT_FORMATS, KINDS, draw, write_biped
from compliant_walk.scenarios import load_scenario_file
from compliant_walk.sim.closed_loop import simulate
from compliant_walk.sim.robot_check import check_robot_walks

pytest.importorskip("trimesh", reason="the PLY feet need trimesh (extra 'mesh')")
CHECKED = range(20)  # the seeds every CI run checks
FORWARD = {0: "+x", 90: "-y", 180: "-x", 270: "+y"}  # the file frames are the conventional turned by yaw_deg
SOLE_TOL = 0.02  # relative: the sole measured on the foot's box against the drawn size


def _robot(seed: int, tmp_path: Path):
    return load_robot(str(write_biped(seed, tmp_path / str(seed))))


def test_the_checked_seeds_draw_every_variation() -> None:
    drawn = [draw(seed) for seed in CHECKED]
    assert {b.fmt for b in drawn} == {"urdf", "mjcf"} and {b.yaw_deg for b in drawn} == set(FORWARD)
    assert {b.foot_mesh for b in drawn} == set(FOOT_FORMATS) and {b.foot_down for b in drawn} == {True, False}
    assert {b.base_root for b in drawn} == {True, False} and {b.sole_rect for b in drawn} == {True, False}
    assert min(b.size for b in drawn) < 0.7 and max(b.size for b in drawn) > 1.5
    assert min(b.mass for b in drawn) < 0.7 and max(b.mass for b in drawn) > 1.5


@pytest.mark.parametrize("seed", CHECKED)
def test_a_generated_robot_passes_robot_check_with_its_frames_and_signs_found(seed: int, tmp_path: Path) -> None:
    desc, drawn = _robot(seed, tmp_path), draw(seed)
    conv = imported_robot(desc).conventions
    assert conv.forward_in_file == FORWARD[drawn.yaw_deg]
    negative = {f"{side}_{KINDS[k]}" for s, side in enumerate("lr") for k in range(6) if drawn.signs[6 * s + k] < 0}
    assert set(conv.flipped) == negative
    assert bool(conv.feet_turned) == (drawn.foot_down or drawn.yaw_deg != 0)  # turned with the trunk, or flipped
    size = robot_size(desc)
    assert size.leg_m == pytest.approx(0.81 * drawn.size, rel=1e-3)
    assert size.foot_length_m == pytest.approx(0.25 * drawn.size, rel=SOLE_TOL)
    assert size.foot_width_m == pytest.approx(0.15 * drawn.size, rel=SOLE_TOL)
    check = check_robot_walks(desc)
    assert check.can_walk, check.reason
    if drawn.base_root:
        assert any("made the root" in f for f in check.fixes)
    assert any(f.startswith("inertias repaired") and "head" in f for f in check.fixes)  # the massless head


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 2])  # an MJCF (x0.53, facing -y, z-down feet) and a URDF (x1.55, facing -y)
def test_a_generated_robot_walks_six_static_steps_on_level(seed: int, tmp_path: Path) -> None:
    desc = _robot(seed, tmp_path)
    scenario = Path(desc.source).parent / "walk.toml"
    scenario.write_text('[robot]\nmodel = "robot.toml"\n[gait]\nsteps = 6\n')
    loaded = load_scenario_file(scenario)
    result = simulate(loaded)
    assert not result.fell and result.error is None and result.steps_completed == 6
    forward = result.log["com_true_world"][-1, 0] - result.log["com_true_world"][0, 0]
    assert forward > 4.5 * loaded.gait.step_length_m  # forward, about its six steps
