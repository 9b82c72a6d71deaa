"""Walking to a goal (``[gait] goal``): footholds planned toward it (controller/params/footsteps.py)
and placed from the controller's own leg odometry, so the true CoM ends at the goal.

Tolerance: the requirement, the true CoM within 3 cm of the goal at the end, on level
ground and on both rocker boards (without odometry the board walks drift 1-4 cm).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from compliant_walk.analysis.metrics import summarize
from compliant_walk.cli import main
from compliant_walk.controller.params.config import GaitParams
from compliant_walk.controller.params.footsteps import LATERAL_STEP_M, goal_footholds, swings_to_goal
from compliant_walk.errors import ConfigError
from compliant_walk.scenarios import load_scenario
from compliant_walk.scenarios.loader import scenario_from_dict
from compliant_walk.sim.closed_loop import simulate

GOAL_TOL_M = 0.03
WIDTH_M = 0.30


@pytest.mark.parametrize("goal", [(2.0, 0.0), (-1.0, 0.0), (0.0, 0.3), (0.0, -0.2), (0.4, 0.1), (0.3, -0.15)])
def test_footholds_end_beside_each_other_at_the_goal_within_step_limits(goal):
    positions, sides = goal_footholds(goal, 0.2, WIDTH_M)
    assert len(sides) == swings_to_goal(goal, 0.2)
    assert all(a != b for a, b in zip(sides, sides[1:], strict=False)), "feet alternate"
    last_two = positions[-2:]
    np.testing.assert_allclose(last_two.mean(axis=0)[:2], goal, atol=1e-12)
    assert abs(abs(last_two[0, 1] - last_two[1, 1]) - WIDTH_M) < 1e-12 and abs(last_two[0, 0] - last_two[1, 0]) < 1e-12
    feet = {0: np.array([0.0, WIDTH_M / 2]), 1: np.array([0.0, -WIDTH_M / 2])}
    for side, p in zip(sides, positions, strict=True):
        other = feet[1 - int(side)]
        ahead = abs(p[0] - other[0])
        assert ahead <= 0.2 + 1e-12, f"a foothold {ahead:.3f} m ahead of the other foot (step_length 0.2 m)"
        assert abs(p[1] - feet[int(side)][1]) <= LATERAL_STEP_M + 1e-12, "a sideways move beyond 5 cm"
        width = (p[1] - other[1]) if int(side) == 0 else (other[1] - p[1])
        assert width >= WIDTH_M - 1e-12, f"stance {width:.3f} m narrower than the step width"
        feet[int(side)] = p[:2]


@pytest.mark.parametrize("name", ["walk-backward", "walk-sideways"])
def test_shipped_goal_walks_end_at_their_goal(name):
    scenario = load_scenario(name)
    result = simulate(scenario)
    summary = summarize(result)
    assert result.error is None and not result.fell and result.steps_completed == scenario.gait.steps
    assert summary["goal_error"] < GOAL_TOL_M, f"ended {summary['goal_error'] * 100:.1f} cm from the goal (limit 3 cm)"


@pytest.mark.parametrize("name", ["rocker-across", "rocker-along"])
def test_a_goal_2_m_ahead_over_a_rocker_board_is_reached_within_3_cm(name):
    base = load_scenario(name)
    goal = (2.0, 0.0, 0.0)
    gait = dataclasses.replace(base.gait, goal=goal, steps=swings_to_goal(goal[:2], base.gait.step_length_m))
    result = simulate(dataclasses.replace(base, gait=gait))
    summary = summarize(result)
    assert result.error is None and not result.fell
    assert summary["board_tip_count"] >= 1, "the walk must tip the board"
    assert summary["goal_error"] < GOAL_TOL_M, f"ended {summary['goal_error'] * 100:.1f} cm from the goal (limit 3 cm)"


def test_a_goal_with_a_turn_or_the_wrong_step_count_is_a_clear_error(tmp_path, capsys):
    with pytest.raises(ConfigError, match="lock_hip_yaw"):  # turning needs the hip yaw free (tests/test_turning.py)
        scenario_from_dict({"gait": {"goal": [1.0, 0.0, 90.0]}})
    with pytest.raises(ConfigError, match="takes 6 steps"):
        GaitParams(goal=(1.0, 0.0, 0.0), steps=10)
    path = tmp_path / "turn.toml"
    path.write_text('name = "turn"\n[gait]\ngoal = [0.0, 0.0, 45.0]\n')
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "gait.goal" in err and "turn.toml" in err and not out.exists()
    path.write_text('name = "far"\n[gait]\ngoal = [25.0, 0.0, 0.0]\n')
    assert main(["run", str(path), "--out", str(out)]) == 2
    assert "gait.goal" in capsys.readouterr().err
    path.write_text('name = "zero"\n[gait]\ngoal = [1.0, 0.0, 0.0]\nstep_length = 0.0\n')
    assert main(["run", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "gait.step_length" in err and "not 0" in err and "turn.toml" in err and not out.exists()


def test_walking_backward_the_single_support_com_target_leads_backward():
    """The stance CoM target sits 4 cm toward the walking direction: behind the sole when
    walking backward. With it in front, 4 steps back with the trunk's CoM 1.35 cm forward of
    the model fall at the fourth step (15.6 s); with it behind they walk."""
    from compliant_walk.controller.controller import CompliantWalkController
    from compliant_walk.controller.interface.enums import Foot

    back = CompliantWalkController(GaitParams(steps=4, step_length_m=-0.2), warm_up=False)
    ahead = CompliantWalkController(GaitParams(steps=4), warm_up=False)
    assert back.strategy.stance_goal(Foot.LEFT)[0] == pytest.approx(-0.04)
    assert ahead.strategy.stance_goal(Foot.LEFT)[0] == 0.04
    base = load_scenario("level")
    plant = dataclasses.replace(base.plant, com_offset=(0.0135, 0.0, 0.0))
    scenario = dataclasses.replace(base, gait=GaitParams(steps=4, step_length_m=-0.2), plant=plant)
    result = simulate(scenario)
    assert result.error is None and not result.fell and result.steps_completed == 4
