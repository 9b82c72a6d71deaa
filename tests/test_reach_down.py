"""A static swing that has not felt the ground when its time is up reaches down for it
(``[controller] reach_down_m``), the CoM reference following it, while the single support waits."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from compliant_walk.controller.interface.enums import Support
from compliant_walk.controller.params.contact_params import TouchdownParams
from compliant_walk.errors import ConfigError
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

CONTACT_N = 50.0  # a sole's true vertical force [N] taken as on the ground


def with_reach(scenario, reach_m: float):
    ctrl = scenario.controller
    return dataclasses.replace(scenario, controller=dataclasses.replace(
        ctrl, touchdown=dataclasses.replace(ctrl.touchdown, reach_down_m=reach_m)))


def first_singles_down_the_stairs(reach_m: float) -> list[tuple[float, float]]:
    """(duration [s], the swing sole's true vertical force at its end [N]) of stairs-down's
    first two single supports (the second lands on the first lower tread)."""
    log = simulate(with_reach(load_scenario("stairs-down").with_steps(2), reach_m)).log
    support, t, fz = log["support"], log["time"], log["corner_force_true"]
    single = np.flatnonzero(support != Support.DOUBLE)
    starts = single[np.r_[True, np.diff(single) > 1]]
    stops = single[np.r_[np.diff(single) > 1, True]]
    out = []
    for a, b in zip(starts[:2], stops[:2], strict=True):
        swing = slice(0, 4) if support[a] == Support.RIGHT else slice(4, 8)
        out.append((t[b] - t[a], float(fz[b, swing].sum())))
    return out


def test_reach_down_is_off_by_default_and_rejects_a_negative_depth() -> None:
    assert TouchdownParams().reach_down_m == 0.0
    with pytest.raises((ConfigError, ValueError), match="reach_down_m"):
        TouchdownParams(reach_down_m=-0.01)


def test_a_swing_above_a_lower_tread_reaches_it_before_the_single_support_ends() -> None:
    """stairs-down (10 cm): without reaching the swing over the first lower tread ends on its
    time with the sole in the air (under CONTACT_N); reaching 15 cm it ends later than its time
    (by more than 0.2 s) with the sole loaded above CONTACT_N."""
    duration = load_scenario("stairs-down").gait.single_support_s
    (_, _), (off_s, off_n) = first_singles_down_the_stairs(0.0)
    (_, _), (on_s, on_n) = first_singles_down_the_stairs(0.15)
    assert off_n < CONTACT_N and abs(off_s - duration) < 0.05
    assert on_n > CONTACT_N and on_s > duration + 0.2


def test_reaching_down_the_swing_knee_stays_bent() -> None:
    """stairs-down's second swing (the left, over the first lower tread) reaching 15 cm: its
    foothold comes down no faster than the estimated CoM, so the knee stays bent at least
    0.2 rad (11 deg) through the reach (a foothold lowered ahead of the hip straightened it
    to 0.03 rad) and the swing ends loaded above CONTACT_N on the tread, 10 cm down (within 1 cm)."""
    log = simulate(with_reach(load_scenario("stairs-down").with_steps(2), 0.15)).log
    support, t, q = log["support"], log["time"], log["q"]
    duration = load_scenario("stairs-down").gait.single_support_s
    single = np.flatnonzero(support == Support.RIGHT)
    second = single[single > np.flatnonzero(support == Support.DOUBLE)[0]]
    second = second[t[second] > t[second[0]] + duration]  # its reach
    assert len(second) > 0
    assert np.min(q[second, 3]) >= 0.2
    end = second[-1] + 1
    assert log["corner_force_true"][end, :4].sum() > CONTACT_N
    assert np.mean(log["corner_pos_world"][end, :4, 2]) == pytest.approx(-0.1, abs=0.01)


def test_the_shipped_stairs_down_walks_its_first_four_treads_blind() -> None:
    """The shipped stairs-down (reaching down, 10 cm steps), 5 steps: no fall, every step
    taken, the feet on the third and fourth lower treads (30 and 40 cm down, within 1 cm)."""
    result = simulate(load_scenario("stairs-down").with_steps(5))
    assert not result.fell and result.error is None and result.steps_completed == 5
    heights = result.log["corner_pos_world"][-1, :, 2].reshape(2, 4).mean(axis=1)
    assert sorted(heights) == pytest.approx([-0.4, -0.3], abs=0.01)


def test_reaching_down_with_the_dynamic_gait_is_an_error_naming_the_file_and_key(tmp_path) -> None:
    """The dynamic gait's late touchdown waits with the swing at its goal: a reach set there
    would do nothing, so the scenario file is refused, naming itself, the key and the value
    valid there (a library caller building the controller directly is refused too)."""
    from compliant_walk.controller.controller import CompliantWalkController
    from compliant_walk.controller.params.config import ControllerConfig, GaitParams
    from compliant_walk.robot import load_robot_model

    path = tmp_path / "down-dynamic.toml"
    path.write_text('name = "down-dynamic"\n[gait]\nmode = "dynamic"\nsteps = 4\n[controller]\nreach_down_m = 0.1\n')
    with pytest.raises(ConfigError, match="valid with the dynamic gait: 0") as err:
        load_scenario(str(path))
    assert err.value.key == "controller.reach_down_m" and str(path) in str(err.value)
    with pytest.raises(ConfigError, match="reach_down_m"):
        CompliantWalkController(GaitParams(mode="dynamic", steps=4), ControllerConfig.from_flat({"reach_down_m": 0.1}),
                                model=load_robot_model())
    assert load_scenario("stairs-down").controller.touchdown.reach_down_m > 0.0  # the static gait keeps it
