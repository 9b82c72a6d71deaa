"""``dcm_hold_before_leaving`` (controller/dcm/dcm_gait.py, on by default): a double support held
after an early touchdown waits before the leaving foot's load ramp, not at its first instant,
where that foot's corners stay capped at their loads of that instant (the force distribution then
cannot put the CoP where the DCM law asks). Shown on the walk it mends: ``step-up-dynamic`` with a
5 cm step, its edge at 1.85 m (the first foot on the platform lands early), with the settings it was
found with (tests/found_before.py: with today's defaults it walks either way)."""

from __future__ import annotations

import dataclasses

from compliant_walk.controller.params.config import ControllerConfig
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate
from found_before import AS_FOUND


def _step_up(hold_before_leaving: bool):
    scenario = load_scenario("step-up-dynamic")
    terrain = dataclasses.replace(scenario.terrain, step=dataclasses.replace(scenario.terrain.step, height=0.05,
                                                                            position=1.85))
    eight = scenario.with_steps(8)
    gait = dataclasses.replace(eight.gait, single_support_s=0.6)  # as when found: the mode's, no swing momentum
    return dataclasses.replace(eight, terrain=terrain, gait=gait,
                               controller=scenario.controller.with_flat(dcm_hold_before_leaving=hold_before_leaving,
                                                                        dcm_swing_momentum=0.0,
                                                                        **AS_FOUND))  # as found


def test_it_is_on_by_default():
    assert ControllerConfig().dcm.hold_before_leaving is True


def test_a_5_cm_step_up_walks_when_the_hold_waits_before_the_leaving_ramp():
    held = simulate(_step_up(True))
    assert held.error is None and not held.fell and held.steps_completed == 8, held.fall_time


def test_the_same_step_up_falls_when_the_hold_caps_the_leaving_foot():
    capped = simulate(_step_up(False))  # it falls after 8 steps (before the slip watch: before its 8th)
    assert capped.fell, capped.steps_completed
