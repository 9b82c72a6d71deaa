"""Blind steps up and down: the robot ends standing ON the platform, judged by true heights.

The controller plans for flat ground and is not told about the step. Each run is the
shipped ``step-up`` / ``step-down`` scenario (8 static steps) with the step's height and
edge changed. "Standing on the platform" at the end of the run means, from the log's true
values (never the controller's estimates):
* the run completed all 8 steps without a fall or a crash;
* every one of the 8 sole corners is at the platform's height, within 3 mm (a corner
  sits 0.5 mm into the ground under load), and beyond the edge by at least 5 cm;
* every corner carries at least 20 N of simulated contact force (a quarter of its
  standing share, 62.25 kg g / 8 = 76 N): both feet stand, none hangs over the edge;
* the true CoM has risen (or dropped) by the step height, within 1 cm.

The cases tested are the README's: every claimed height with the edge at 0.7 m, and the
largest claimed height (11 cm up, 7 cm down) with the edge at 0.6 m and 0.8 m (the README
says which it tests; the other edge-height pairs it lists were measured, not tested: each
run costs 2-10 s). A case the README reports as falling is marked xfail(strict): the suite
fails when it starts to stand on the platform, so the README is then corrected.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

STEPS = 8
HEIGHT_TOL_M = 0.003
BEYOND_EDGE_M = 0.05
CORNER_LOAD_MIN_N = 20.0
COM_RISE_TOL_M = 0.01

UP_HEIGHTS_M = (0.03, 0.05, 0.07, 0.09, 0.11)
DOWN_HEIGHTS_M = (0.03, 0.05, 0.07)
CASES = ([("step-up", h, 0.7) for h in UP_HEIGHTS_M] + [("step-down", h, 0.7) for h in DOWN_HEIGHTS_M]
         + [(name, h, edge) for name, heights in (("step-up", UP_HEIGHTS_M), ("step-down", DOWN_HEIGHTS_M))
            for h in heights[-1:] for edge in (0.6, 0.8)])


def step_scenario(name: str, height_m: float, edge_m: float):
    scenario = load_scenario(name)
    signed = height_m if name == "step-up" else -height_m
    step = dataclasses.replace(scenario.terrain.step, height=signed, position=edge_m)
    return dataclasses.replace(scenario, terrain=dataclasses.replace(scenario.terrain, step=step)), signed


def assert_ends_standing_on_the_platform(result, platform_z_m: float, edge_m: float) -> None:
    assert result.error is None, f"the run crashed: {result.error}"
    assert not result.fell, f"fell at t = {result.fall_time} s"
    assert result.steps_completed == STEPS
    log = result.log
    corners = log["corner_pos_world"][-1]  # (8, 3) true sole corners at the end [m]
    off = np.abs(corners[:, 2] - platform_z_m)
    assert off.max() <= HEIGHT_TOL_M, (
        f"sole corners end at z = {np.round(corners[:, 2], 4)} m, not on the platform at {platform_z_m} m (3 mm)")
    assert corners[:, 0].min() >= edge_m + BEYOND_EDGE_M, (
        f"a corner ends at x = {corners[:, 0].min():.3f} m, within 5 cm of the edge at {edge_m} m")
    load = log["corner_force_true"][-1]
    assert load.min() >= CORNER_LOAD_MIN_N, f"corner loads at the end {np.round(load, 1)} N (each >= 20 N)"
    rise = log["com_true_world"][-1, 2] - log["com_true_world"][0, 2]
    assert abs(rise - platform_z_m) <= COM_RISE_TOL_M, f"true CoM rose {rise:.3f} m for a {platform_z_m} m step (1 cm)"


def _id(case) -> str:
    name, h, edge = case
    return f"{name}-{round(100 * h)}cm-edge-{edge}m"


# cases the README reports as falling, with why (none of the tested ones falls)
_FALLS: dict[tuple[str, float, float], str] = {}


def _case(case):
    if case not in _FALLS:
        return case
    return pytest.param(case, marks=pytest.mark.xfail(strict=True, reason=_FALLS[case]))


@pytest.mark.parametrize("case", [_case(c) for c in CASES], ids=_id)
def test_blind_walk_ends_standing_on_the_step_platform(case):
    name, height_m, edge_m = case
    scenario, platform_z = step_scenario(name, height_m, edge_m)
    assert scenario.gait.steps == STEPS
    assert_ends_standing_on_the_platform(simulate(scenario), platform_z, edge_m)


def test_a_robot_that_stays_on_the_floor_fails_the_platform_check():
    """The check above can fail: a level walk (no step) judged against a 5 cm platform."""
    result = simulate(load_scenario("level").with_steps(STEPS))
    with pytest.raises(AssertionError, match="not on the platform"):
        assert_ends_standing_on_the_platform(result, 0.05, 0.7)
