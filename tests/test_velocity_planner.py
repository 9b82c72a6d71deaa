"""The velocity planner (controller/planning/velocity_planner.py): each swing moves the midpoint
of the soles by one step time T times the command, in the heading frame, within the gait's
limits. Tolerances: 1e-12 m and rad (closed-form geometry)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from compliant_walk.controller.interface.enums import LEFT, RIGHT
from compliant_walk.controller.params.config import TURN_STEP_MAX_DEG, GaitParams
from compliant_walk.controller.params.footsteps import BACKWARD_STEP_M
from compliant_walk.controller.params.gait_region import RANGES
from compliant_walk.controller.params.modes import GaitMode
from compliant_walk.controller.planning.reach import LegGeometry
from compliant_walk.controller.planning.velocity_planner import (
    SIDEWAYS_WALKED_M_S,
    VelocityCommand,
    command_limits,
    narrowest_stance_m,
    plan_swings,
    widest_stance_m,
)
from compliant_walk.errors import ConfigError
from compliant_walk.robot import load_robot_model

GAIT = GaitParams(mode="dynamic", steps=0)
T = GAIT.cycle_s
HALF = 0.5 * GAIT.step_width_m


def _plan(command, stance=LEFT, swings=4):
    return plan_swings((0.0, HALF if stance == LEFT else -HALF), 0.0, stance, command, GAIT, swings)


def test_forward_each_foothold_lands_vx_t_ahead_of_the_other_foot_at_the_step_width():
    positions, yaws, sides = _plan(VelocityCommand(0.3, 0.0, 0.0))
    assert sides == [RIGHT, LEFT, RIGHT, LEFT]
    np.testing.assert_allclose(positions[:, 0], 0.3 * T * np.arange(1, 5), atol=1e-12)
    np.testing.assert_allclose(np.abs(positions[:, 1]), HALF, atol=1e-12)
    assert np.all(yaws == 0.0)


def test_sideways_the_leading_foot_steps_out_and_the_other_closes_to_the_narrowest_stance():
    narrow = narrowest_stance_m(GAIT)
    assert narrow == RANGES[GaitMode.DYNAMIC]["step_width"][0] < GAIT.step_width_m
    positions, _, sides = _plan(VelocityCommand(0.0, 0.2, 0.0), stance=RIGHT)
    assert sides == [LEFT, RIGHT, LEFT, RIGHT]
    widths = [positions[0, 1] + HALF, positions[0, 1] - positions[1, 1], positions[2, 1] - positions[1, 1]]
    np.testing.assert_allclose(widths, [narrow + 2 * 0.2 * T, narrow, narrow + 2 * 0.2 * T], atol=1e-12)
    # a pair of swings moves the feet 2 vy T: vy on average
    np.testing.assert_allclose(positions[3, 1] - positions[1, 1], 2 * 0.2 * T, atol=1e-12)
    np.testing.assert_allclose(positions[:, 0], 0.0, atol=1e-12)


def test_turning_each_foot_lands_yaw_rate_t_further_round_the_midpoint():
    positions, yaws, _ = _plan(VelocityCommand(0.0, 0.0, 20.0), stance=RIGHT)
    np.testing.assert_allclose(yaws, np.radians(20.0 * T) * np.arange(1, 5), atol=1e-12)
    np.testing.assert_allclose(np.hypot(positions[:, 0], positions[:, 1]), HALF, atol=1e-12)  # about the midpoint


def test_a_zero_command_is_one_closing_swing_beside_the_stance_foot():
    stance = (0.8, 0.3)
    positions, yaws, sides = plan_swings(stance, math.radians(30.0), LEFT, VelocityCommand(), GAIT)
    assert sides == [RIGHT] and yaws[0] == pytest.approx(math.radians(30.0))
    across = np.array(stance) - positions[0, :2]
    assert np.hypot(*across) == pytest.approx(GAIT.step_width_m, abs=1e-12)
    assert math.atan2(across[1], across[0]) == pytest.approx(math.radians(120.0), abs=1e-12)  # side by side


def test_the_limits_follow_from_the_gait_and_the_legs():
    legs = LegGeometry.from_model(load_robot_model())
    widest = widest_stance_m(legs, 0.64, 25.0, 0.04)
    assert 0.5 < widest < 0.7  # a stance this wide keeps the swing knee bent 25 deg at touchdown
    limits = command_limits(GAIT, widest)
    assert limits.forward_m_s == pytest.approx(RANGES[GaitMode.DYNAMIC]["step_length"][1] / T)
    assert limits.backward_m_s == pytest.approx(BACKWARD_STEP_M[GaitMode.DYNAMIC] / T)
    derived = (widest - narrowest_stance_m(GAIT)) / (2 * T)
    assert limits.sideways_m_s == pytest.approx(min(derived, SIDEWAYS_WALKED_M_S[GaitMode.DYNAMIC]))
    assert limits.yaw_rate_deg_s == pytest.approx(TURN_STEP_MAX_DEG / T)
    assert limits.sideways_m_s >= 0.2 and limits.yaw_rate_deg_s >= 20.0  # dynamic-commands' values fit
    with pytest.raises(ConfigError, match=r"vx_m_s = 0.9 .*vx_m_s \[-0.267, 0.533\]") as err:
        limits.check(VelocityCommand(0.9, 0.0, 0.0))
    assert err.value.key == "command"


def test_forward_and_sideways_together_only_where_the_swing_leg_reaches():
    from compliant_walk.controller.controller import CompliantWalkController

    limits = CompliantWalkController(GAIT, warm_up=False, steerable=True).command_limits
    at = [limits.sideways_at(vx) for vx in (-0.2, 0.0, 0.2, 0.4, limits.forward_m_s)]
    assert at[0] == at[1] == pytest.approx(limits.sideways_m_s)  # backward: the foothold is under the hip
    assert all(a >= b for a, b in zip(at[1:], at[2:], strict=False)) and 0.0 < at[-1] < at[1]
    limits.check(VelocityCommand(0.5, 0.13, 0.0))  # walks (tests/test_velocity_commands.py)
    with pytest.raises(ConfigError, match=r"does not reach .*\|vy_m_s\| <= 0\.1"):
        limits.check(VelocityCommand(0.5, 0.2, 0.0))  # fell at the fourth step


@pytest.mark.parametrize("bad", [math.nan, math.inf, "fast", True])
def test_a_command_that_is_not_a_finite_number_is_a_clear_error(bad):
    with pytest.raises(ConfigError, match="finite number") as err:
        VelocityCommand(bad, 0.0, 0.0)
    assert err.value.key == "command.vx_m_s"
