"""Climbing stairs blind with the dynamic gait: the swing expects part of the rise it stood on
again (``swing_follow_ground_share``: half of it by default), climbs to it first (``swing_follow_ground_climbs``),
aims at its planned foothold from the odometry (``swing_goal_from_odometry``), and where the
rise it expected is not there (the top) comes down to the plan's goal over the late
touchdown's wait (``SwingLeg.expect_less``). README, "Terrain"; docs/design.md, "Stairs up,
dynamic".
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from compliant_walk.controller.estimation.estimation import KinematicEstimator
from compliant_walk.controller.interface.enums import Support
from compliant_walk.controller.params.config import ControllerConfig
from compliant_walk.controller.swing.swing_leg import CLIMB_CLEARANCE_M, SwingLeg
from compliant_walk.errors import ConfigError
from compliant_walk.robot import load_robot_model
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

PLANNED = np.array([0.3, -0.25, 0.0])  # a foothold from the stance sole [m]
ON_PLAN_M = 0.006      # a landing from the odometry: within this of its planned x
DRIFT_M = 0.025        # without it, the 7th landing of `dynamic` at least this far beyond its plan
TREAD_TOL_M = 0.015    # a foot at a double support's start: its sole centre within this of the tread
TOP_TOL_M = 0.003      # the walk's end: every corner on the top, within this


def swing_leg(**flat) -> SwingLeg:
    model = load_robot_model()
    config = ControllerConfig.from_flat({"swing_follow_ground": True, **flat})
    return SwingLeg(model, config, 0.06, 0.002, KinematicEstimator(model).dof_adr, predict_anchor=True)


@pytest.mark.parametrize(("climbs", "clearance"), [(False, 0.0), (True, CLIMB_CLEARANCE_M)])
def test_with_a_share_of_one_the_whole_rise_is_expected_again_and_climbed_when_asked(climbs: bool,
                                                                                     clearance: float) -> None:
    """The stance sole 5 cm above the swing sole: the goal 5 cm up (1e-12 m); a climb only with
    ``swing_follow_ground_climbs``."""
    leg = swing_leg(swing_follow_ground_share=1.0, swing_follow_ground_climbs=climbs)
    goal, climb = leg.start_goal(np.array([-0.3, 0.0, -0.05]), PLANNED)
    assert goal[2] == pytest.approx(0.05, abs=1e-12) and goal[:2] == pytest.approx(PLANNED[:2], abs=0.0)
    assert climb == clearance


def test_a_share_outside_zero_to_one_is_an_error_naming_the_key() -> None:
    with pytest.raises(ConfigError) as info:
        ControllerConfig.from_flat({"swing_follow_ground_share": 1.5})
    assert "follow_ground_share" in str(info.value.key) and "1" in str(info.value)


def double_support_starts(support: np.ndarray) -> np.ndarray:
    """The log rows at which a double support begins after a swing."""
    return np.flatnonzero((support[1:] == Support.DOUBLE) & (support[:-1] != Support.DOUBLE)) + 1


def landings(log) -> list[tuple[int, float]]:
    """(the landing foot, its mean corner x [m]) at each double support's start after a swing."""
    support = log["support"]
    corners = log["corner_pos_world"].reshape(len(log["time"]), 8, 3)
    out = []
    for i in double_support_starts(support):
        foot = 0 if support[i - 1] == Support.RIGHT else 1  # the right stood: the left landed
        out.append((foot, float(corners[i, 4 * foot:4 * foot + 4, 0].mean())))
    return out


def test_goals_from_the_odometry_keep_the_footholds_on_the_plan_where_the_steps_drift_without() -> None:
    """`dynamic`, 8 steps: each landing within 6 mm of its planned x with the key; without it each
    step lands about 5 mm long from the one before, the 7th more than 2.5 cm beyond its plan."""
    base = load_scenario("dynamic").with_steps(8)
    errors = {}
    for on in (False, True):
        scenario = dataclasses.replace(base, controller=base.controller.with_flat(swing_goal_from_odometry=on))
        result = simulate(scenario)
        assert not result.fell and result.error is None
        plan = np.asarray(result.log["footstep_plan"])
        errors[on] = [x - plan[k + 2, 0] for k, (_, x) in enumerate(landings(result.log)[:7])]
    assert max(abs(e) for e in errors[True]) <= ON_PLAN_M
    assert errors[False][-1] >= DRIFT_M


def tread_height_m(x: float, stairs) -> float:
    """The stairs' height [m] under world x."""
    k = math.floor((x - stairs.position) / stairs.run) + 1
    return stairs.rise * min(max(k, 0), stairs.steps)


@pytest.mark.slow
def test_the_dynamic_gait_climbs_five_5_cm_stairs_blind_and_ends_standing_on_the_top() -> None:
    """`stairs-up-dynamic`: all 10 steps, every sole corner at the end on the top (0.25 m, within
    3 mm); at every double support's start each sole's centre within 1.5 cm of the tread under it
    (no double support starts with a foot in the air)."""
    scenario = load_scenario("stairs-up-dynamic")
    result = simulate(scenario)
    assert not result.fell and result.error is None and result.steps_completed == 10
    stairs, log = scenario.terrain.stairs, result.log
    corners = log["corner_pos_world"].reshape(len(log["time"]), 8, 3)
    top = stairs.rise * stairs.steps
    assert np.all(np.abs(corners[-1, :, 2] - top) <= TOP_TOL_M)
    for i in double_support_starts(log["support"]):
        for foot in (0, 1):
            centre = corners[i, 4 * foot:4 * foot + 4].mean(axis=0)  # a heel over the nose behind still counts
            assert centre[2] - tread_height_m(centre[0], stairs) <= TREAD_TOL_M


@pytest.mark.slow
def test_a_robot_10_percent_lighter_than_its_model_climbs_them_too() -> None:
    """`stairs-up-dynamic` with the plant's masses x 0.9: all 10 steps, no fall (with the goal back
    at the plan's only at the end of the late touchdown's wait, not halfway, it fell after the
    top, in its 9th step)."""
    scenario = load_scenario("stairs-up-dynamic")
    scenario = dataclasses.replace(scenario, plant=dataclasses.replace(scenario.plant, mass_scale=0.9))
    result = simulate(scenario)
    assert not result.fell and result.error is None and result.steps_completed == 10
