"""Smooth torques on level ground: the largest per-cycle jump of a desired joint torque
stays <= 5 % of the run's largest torque in the dynamic gait and <= 3 % in the static gait
(README; docs/design.md, "Where the dynamic gait's torque jumps come from"). The dynamic walk
ramps its leaving foot from its own load; ramped from m g instead (the default before) its
jumps at lift-off exceed 10 % (measured 12.3 %), so the test can fail."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from compliant_walk.analysis.torque_jumps import Event, JumpTrace, torque_jumps
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

DYNAMIC_STEPS, STATIC_STEPS = 8, 4


def _run(name: str, steps: int, **controller):
    scenario = load_scenario(name)
    scenario = dataclasses.replace(scenario, gait=dataclasses.replace(scenario.gait, steps=steps))
    if controller:
        scenario = dataclasses.replace(scenario, controller=scenario.controller.with_flat(**controller))
    trace = JumpTrace()
    result = simulate(scenario, on_controller=trace)
    assert result.error is None and not result.fell and result.steps_completed == steps, result.fall_time
    tau = np.asarray(result.log["tau_desired"])
    return result, trace, float(np.abs(np.diff(tau, axis=0)).max() / np.abs(tau).max())


def test_the_dynamic_gaits_largest_torque_jump_on_level_ground_is_at_most_5_percent():
    result, trace, share = _run("dynamic", DYNAMIC_STEPS)
    assert share <= 0.05, f"largest jump {100 * share:.1f} % of the largest torque"
    lift_offs = [j for j in torque_jumps(result.log, trace, 0.04) if j.event is Event.LIFT_OFF]
    assert all(j.term != "ground" for j in lift_offs), lift_offs[:3]  # the corner ramps no longer jump


def test_ramped_from_the_weight_the_dynamic_gaits_lift_off_jumps_exceed_10_percent():
    result, trace, share = _run("dynamic", DYNAMIC_STEPS, contact_ramp_from_load=False)
    assert share > 0.10
    worst = torque_jumps(result.log, trace, 0.10)[0]
    assert (worst.event, worst.term) == (Event.LIFT_OFF, "ground") and abs(worst.event_dt_s) <= 0.006, worst


@pytest.mark.parametrize("name", ["level"])
def test_the_static_gaits_largest_torque_jump_on_level_ground_is_at_most_3_percent(name):
    _, _, share = _run(name, STATIC_STEPS)
    assert share <= 0.03, f"largest jump {100 * share:.1f} % of the largest torque"


@pytest.mark.parametrize("name", ["talos-level", "g1-level"])
def test_the_static_gaits_largest_torque_jump_on_other_robots_is_at_most_5_percent(name):
    # G1's swing leg has the numerical IK: started from the last swing's landing pose, its first
    # cycles did not converge and the knee's PD jumped 17 N m (42 %) at every lift-off
    _, _, share = _run(name, 3)
    assert share <= 0.05, f"largest jump {100 * share:.1f} % of the largest torque"
