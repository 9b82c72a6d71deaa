"""The dynamic gait's slip watch (controller/dcm/slip_watch.py): a stance foot that turned on the
floor over a single support slows the later swings' forward motion."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from compliant_walk.controller.dcm.slip_watch import SlipWatch, sole_yaw_rad
from compliant_walk.controller.interface.enums import DOUBLE, LEFT, SINGLE
from found_before import AS_FOUND

SOLE = np.array([[0.15, 0.075], [0.15, -0.075], [-0.10, -0.075], [-0.10, 0.075]])  # FL, FR, BR, BL [m]


def corners_at(yaw_deg: float) -> np.ndarray:
    """(8, 3) sole corners in G: the left foot turned by ``yaw_deg``, the right one straight."""
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    left = SOLE @ np.array([[c, s], [-s, c]]) + (0.0, 0.125)
    out = np.zeros((8, 3))
    out[:4, :2], out[4:, :2] = left, SOLE + (0.0, -0.125)
    return out


def phase(kind):
    return type("Phase", (), {"kind": kind, "stance": LEFT})()


def test_the_soles_yaw_is_its_back_to_front_direction():
    """To 1e-12 rad, both ways and past 90 deg."""
    for yaw in (0.0, 7.5, -30.0, 135.0):
        assert sole_yaw_rad(corners_at(yaw), 0) == pytest.approx(math.radians(yaw), abs=1e-12)
    assert sole_yaw_rad(corners_at(40.0), 1) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize(("turn_deg", "slowed"), [(3.9, False), (-4.1, True), (12.0, True)])
def test_a_stance_foot_that_turns_past_the_limit_slows_the_next_swings(turn_deg, slowed):
    """A single support whose stance foot turns by more than 4 deg (either way) raises the
    swing's horizontal fraction from 0.7 to 0.8, once, for the rest of the walk."""
    watch, swing = SlipWatch(4.0, 0.8), type("Swing", (), {"horizontal_fraction": 0.7})()
    watch.enter_phase(type("S", (), {"corners": corners_at(1.0)})(), phase(SINGLE), swing)
    watch.enter_phase(type("S", (), {"corners": corners_at(1.0 + turn_deg)})(), phase(DOUBLE), swing)
    assert watch.slowed is slowed and swing.horizontal_fraction == (0.8 if slowed else 0.7)
    assert list(watch.turns_rad) == [pytest.approx(math.radians(turn_deg), abs=1e-12)]


def turn_over_single_supports(watch, swing, turns_deg):
    """Each turn over one single support of the left foot, from where the last one ended."""
    yaw = 0.0
    for turn in turns_deg:
        watch.enter_phase(type("S", (), {"corners": corners_at(yaw)})(), phase(SINGLE), swing)
        yaw += turn
        watch.enter_phase(type("S", (), {"corners": corners_at(yaw)})(), phase(DOUBLE), swing)


def test_every_later_turn_past_the_limit_slows_the_swings_again_up_to_the_most():
    """Limit 2.5 deg, 0.7 -> 0.8 at the first turn, then by as much (0.1, to 1e-12) at each later
    turn up to 0.9: turns of 1, 3, 1, -3 and 3 deg leave the swings at 0.8, 0.8, 0.9 and 0.9."""
    watch, swing = SlipWatch(2.5, 0.8, 0.9), type("Swing", (), {"horizontal_fraction": 0.7})()
    fractions = []
    for turn in (1.0, 3.0, 1.0, -3.0, 3.0):
        turn_over_single_supports(watch, swing, [turn])
        fractions.append(swing.horizontal_fraction)
    assert fractions == pytest.approx([0.7, 0.8, 0.8, 0.9, 0.9], abs=1e-12)
    assert watch.slowed


def test_with_the_most_at_the_first_raise_the_swings_slow_once():
    watch, swing = SlipWatch(2.5, 0.8, 0.8), type("Swing", (), {"horizontal_fraction": 0.7})()
    turn_over_single_supports(watch, swing, [5.0, -5.0, 5.0])
    assert swing.horizontal_fraction == pytest.approx(0.8, abs=1e-12)


def test_a_most_below_the_first_raise_is_a_config_error_naming_the_key_and_range():
    from compliant_walk.controller.params.config import ControllerConfig
    from compliant_walk.errors import ConfigError

    with pytest.raises(ConfigError, match=r"slip_most_fraction.*valid: slip_horizontal_fraction to 1.0"):
        ControllerConfig().with_flat(swing_slip_horizontal_fraction=0.8, swing_slip_most_fraction=0.75)


def test_a_limit_of_zero_never_slows():
    watch, swing = SlipWatch(0.0, 0.8), type("Swing", (), {"horizontal_fraction": 0.7})()
    watch.enter_phase(type("S", (), {"corners": corners_at(0.0)})(), phase(SINGLE), swing)
    watch.enter_phase(type("S", (), {"corners": corners_at(30.0)})(), phase(DOUBLE), swing)
    assert not watch.slowed and swing.horizontal_fraction == 0.7 and not watch.turns_rad


@pytest.mark.slow
def test_a_low_friction_hardware_draw_walks_its_20_steps_with_the_slip_watch_and_falls_without(tmp_path):
    """The hardware set's first draw (seed 0: friction 0.51, every imperfection at once): with the
    slip watch (the default) `dynamic` walks its 20 steps; with it off the stance foot turns 6-12
    deg a step and the walk falls in its 11th step. Both run as when this was found, with the IMU
    not levelled, no joint friction told and the settings of tests/found_before.py: told the set's
    1.5 N m, or with today's support velocity and gyro low-pass, the draw walks without the watch too
    (docs/design.md, "Joint friction fed forward", "The support's velocity")."""
    from compliant_walk.scenarios import scenario_from_dict
    from compliant_walk.sim.closed_loop import simulate
    from suite_draws import hardware_draw

    data = hardware_draw(tmp_path, runs=1)
    data["controller"].update(imu_level_start=False, actuator_friction_nm=0.0, **AS_FOUND)
    scenario = scenario_from_dict(data)
    assert scenario.plant.friction == pytest.approx(0.508, abs=0.001)
    gaits = []
    watched = simulate(scenario, on_controller=lambda c: gaits.append(c.strategy))
    assert not watched.fell and watched.error is None and watched.steps_completed == 20
    assert gaits[0].slip.slowed
    off = dataclasses.replace(scenario, controller=scenario.controller.with_flat(swing_slip_turn_deg=0.0))
    assert simulate(off).fell


def test_a_long_walk_keeps_only_the_last_turns():
    """40 single supports turning 0.1, 0.2, ... 4.0 deg: the last 32 are kept, newest last."""
    from compliant_walk.controller.dcm.slip_watch import TURNS_KEPT

    watch, swing = SlipWatch(2.5, 0.8, 0.9), type("Swing", (), {"horizontal_fraction": 0.7})()
    turns = [0.1 * (k + 1) for k in range(40)]
    turn_over_single_supports(watch, swing, turns)
    assert TURNS_KEPT == 32 and len(watch.turns_rad) == TURNS_KEPT
    assert list(watch.turns_rad) == pytest.approx([math.radians(t) for t in turns[-TURNS_KEPT:]], abs=1e-9)
