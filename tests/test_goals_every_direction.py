"""Goals in every direction with each mode's default gait (controller/params/footsteps.py's
``leg_pieces`` and ``step_for``): the plan shortens its steps or splits a leg where the mode
needs it, instead of rejecting the goal.

Tolerance: the true CoM within 3 cm of the goal at the end (the goal walks' requirement).
"""

from __future__ import annotations

import numpy as np
import pytest

from compliant_walk.analysis.metrics import summarize
from compliant_walk.controller.params.config import GaitParams
from compliant_walk.controller.params.footsteps import (
    BACKWARD_STEP_M,
    QD_BACKWARD_LEG_M,
    leg_pieces,
    waypoint_footholds,
)
from compliant_walk.controller.params.modes import GaitMode
from compliant_walk.scenarios.loader import scenario_from_dict
from compliant_walk.sim.closed_loop import simulate

GOAL_TOL_M = 0.03


def test_the_dynamic_gait_plans_a_goal_behind_in_its_short_backward_steps():
    gait = GaitParams(mode="dynamic", steps=1)  # the mode's defaults (0.4 m steps)
    positions, _, sides = waypoint_footholds([(-1.5, 0.0, 0.0)], gait.step_length_m, gait.step_width_m, 15.0,
                                             GaitMode.DYNAMIC)
    foot_to_foot = np.diff(np.concatenate([[0.0], positions[:, 0]]))
    assert foot_to_foot.min() >= -BACKWARD_STEP_M[GaitMode.DYNAMIC] - 1e-12
    assert positions[-2:, 0].mean() == pytest.approx(-1.5, abs=1e-12)
    ahead, _, _ = waypoint_footholds([(1.5, 0.0, 0.0)], gait.step_length_m, gait.step_width_m, 15.0, GaitMode.DYNAMIC)
    # forward, the steps are as long as step_length allows: 1.5 m in 4 steps of 0.375 m
    assert np.diff(np.concatenate([[0.0], ahead[:, 0]])).max() == pytest.approx(1.5 / 4)
    assert len(sides) == 9 and len(ahead) == 5  # 8 backward steps of 0.1875 m and a closing one


def test_the_quasi_dynamic_gait_splits_diagonals_and_long_backward_legs():
    assert leg_pieces(0.4, -0.1, GaitMode.QUASI_DYNAMIC) == [(0.4, 0.0), (0.0, -0.1)]
    back = leg_pieces(-1.0, 0.0, GaitMode.QUASI_DYNAMIC)
    assert len(back) == 3 and all(-QD_BACKWARD_LEG_M <= x < 0.0 and y == 0.0 for x, y in back)
    assert sum(x for x, _ in back) == pytest.approx(-1.0)
    assert leg_pieces(0.4, -0.1, GaitMode.STATIC) == [(0.4, -0.1)]
    assert leg_pieces(0.4, -0.1, GaitMode.DYNAMIC) == [(0.4, -0.1)]


@pytest.mark.parametrize(("mode", "goal"), [
    ("dynamic", (-1.5, 0.0)), ("dynamic", (0.0, 0.5)), ("dynamic", (-1.0, -0.3)),
    ("quasi-dynamic", (-1.0, 0.0)), ("quasi-dynamic", (0.4, -0.1)), ("quasi-dynamic", (-0.6, 0.2)),
])
def test_a_goal_behind_or_beside_walks_with_the_default_gait(mode, goal):
    scenario = scenario_from_dict({"name": "goal", "gait": {"mode": mode, "goal": [*goal, 0.0]}})
    result = simulate(scenario)
    assert result.error is None and not result.fell and result.steps_completed == scenario.gait.steps
    error = summarize(result)["goal_error"]
    assert error < GOAL_TOL_M, f"ended {error * 100:.1f} cm from the goal (limit 3 cm)"
