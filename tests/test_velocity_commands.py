"""Velocity commands to the dynamic gait (``controller.command``, dcm/commanded_walk.py): the
footholds are replanned each step from the command in force; zero stops the robot standing on
both feet, and a new command starts it again.

Tolerances: the issue's, the true CoM velocity averaged over each window (its first step
skipped, analysis/commands.py) within 0.05 m/s forward, 0.1 m/s sideways and 3 deg/s; standing
means every logged cycle after the closing step in double support with the true CoM moving
less than 2 cm/s.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from compliant_walk.analysis.commands import command_windows
from compliant_walk.analysis.metrics import summarize
from compliant_walk.controller.controller import CompliantWalkController
from compliant_walk.controller.interface.enums import Support
from compliant_walk.controller.params.config import GaitParams
from compliant_walk.errors import ConfigError
from compliant_walk.scenarios import load_scenario
from compliant_walk.scenarios.loader import scenario_from_dict
from compliant_walk.sim.closed_loop import simulate

STANDING_SPEED_M_S = 0.02


def _walk(schedule, duration_s, hip_yaw_free=False):
    scenario = scenario_from_dict({"name": "steer", "gait": {"mode": "dynamic"}, "sim": {"duration": duration_s},
                                   "command": [{"time": t, "velocity": v} for t, v in schedule],
                                   "plant": {"lock_hip_yaw": not hip_yaw_free}})
    result = simulate(scenario)
    assert result.error is None and not result.fell
    return result


def _standing(log, from_s: float, to_s: float) -> bool:
    rows = (log["time"] >= from_s) & (log["time"] < to_s)
    speed = np.hypot(*np.gradient(log["com_true_world"][:, :2], log["time"], axis=0).T)
    return bool(np.all(log["support"][rows] == Support.DOUBLE) and speed[rows].max() < STANDING_SPEED_M_S)


def test_a_command_walks_at_its_speed_then_zero_stops_it_standing_on_both_feet():
    result = _walk([(0.0, [0.3, 0.0, 0.0]), (4.0, [0.0, 0.0, 0.0])], 7.5)
    walk, stop = command_windows(result.log)
    assert abs(walk["measured"][0] - 0.3) <= 0.05 and abs(walk["measured"][1]) <= 0.1, walk
    assert result.steps_completed >= 4
    assert _standing(result.log, 6.0, 7.5), "not standing still on both feet 2 s after the stop"
    assert stop["within"], stop


@pytest.mark.parametrize("velocity", [(0.5, 0.0, 0.0), (0.0, 0.2, 0.0), (0.0, -0.2, 0.0), (0.0, 0.0, 20.0),
                                      (-0.2, 0.0, 0.0), (0.5, 0.13, 0.0)])
def test_each_of_dynamic_commands_velocities_walks_from_standing(velocity):
    result = _walk([(0.0, list(velocity))], 6.0, hip_yaw_free=velocity[2] != 0.0)
    window = command_windows(result.log)[0]
    assert window["within"], window


def test_a_new_command_after_a_stop_starts_the_robot_again():
    result = _walk([(0.0, [0.3, 0.0, 0.0]), (3.0, [0.0, 0.0, 0.0]), (6.0, [0.3, 0.0, 0.0])], 9.5)
    log = result.log
    steps_at = [int(log["step_index"][np.searchsorted(log["time"], t)]) for t in (5.5, 6.0, 9.4)]
    assert _standing(log, 5.5, 6.0)
    assert steps_at[0] == steps_at[1] and steps_at[2] >= steps_at[1] + 3, steps_at


def test_a_command_given_during_the_closing_step_walks_once_the_robot_stands():
    result = _walk([(0.0, [0.3, 0.0, 0.0]), (3.0, [0.0, 0.0, 0.0]), (4.4, [0.3, 0.0, 0.0])], 9.5)
    log = result.log
    steps_at = [int(log["step_index"][np.searchsorted(log["time"], t)]) for t in (4.4, 9.4)]
    assert steps_at[1] >= steps_at[0] + 4, steps_at


class _CommandAt:
    """A loop watcher that gives the controller one command at a time [s]."""

    def __init__(self, at_s: float, velocity):
        self.at_s, self.velocity, self.controller = at_s, velocity, None

    def attach(self, plant, controller) -> None:
        self.controller = controller

    def after_cycle(self, time_s: float) -> bool:
        if self.at_s is not None and time_s >= self.at_s:
            self.controller.command(*self.velocity)
            self.at_s = None
        return True


def test_a_command_in_the_middle_of_a_fixed_plan_replaces_it_from_the_next_double_support():
    scenario = load_scenario("dynamic")  # 20 planned steps
    result = simulate(scenario, watcher=_CommandAt(3.0, (0.0, 0.0, 0.0)))
    assert result.error is None and not result.fell
    assert 3 <= result.steps_completed <= 6, result.steps_completed  # the step under way, a closing one
    assert _standing(result.log, result.sim_time - 1.0, result.sim_time + 1.0)


def test_command_is_a_clear_error_where_it_cannot_steer():
    static = CompliantWalkController(GaitParams(steps=0), warm_up=False)
    with pytest.raises(ConfigError, match="steer the dynamic gait") as err:
        static.command(0.3, 0.0, 0.0)
    assert err.value.key == "gait.mode"
    dynamic = CompliantWalkController(GaitParams(mode="dynamic", steps=0), warm_up=False)
    with pytest.raises(ConfigError, match="hip-yaw") as err:
        dynamic.command(0.0, 0.0, 10.0)
    assert err.value.key == "command.yaw_rate_deg_s"
    with pytest.raises(ConfigError, match=r"vy_m_s \[-0\.\d+, 0\.\d+\]"):
        dynamic.command(0.0, 1.0, 0.0)
    assert dynamic.blocks.commands is None  # a rejected command changes nothing
    dynamic.command(0.3, 0.0, 0.0)  # standing as the static gait does: the blocks are rebuilt to walk
    assert dynamic.blocks.commands is not None and dynamic.blocks.commands.active


@pytest.mark.slow
def test_dynamic_commands_follows_each_command_within_the_tolerances():
    """About 5 s of CPU: 25 s simulated, 29 steps (measured: 0.513, 0.201 sideways, 19.60 deg/s,
    -0.202 m/s and standing)."""
    scenario = load_scenario("dynamic-commands")
    result = simulate(dataclasses.replace(scenario))
    assert result.error is None and not result.fell
    windows = summarize(result)["command_windows"]
    assert len(windows) == 5
    for window in windows:
        assert window["within"], window
    assert _standing(result.log, 23.0, 25.0)
