"""The dynamic swing ends at contact only once its horizontal motion is done, and not while a
retarget's shift moves the sole (``touchdown_after_horizontal``, on in the dynamic gait;
controller/swing/swing_leg.py, docs/design.md "Touchdown under noise and model error").

Both were found as falls: a draw of the robustness suite's half set, where the observer read the
swing's horizontal deceleration as contact with the foot 5 cm up, and a forward push in double
support, after which the next swing's moved foothold read as contact with the foot 6 cm up. Each is
run here with the key on (the dynamic gait's default) and off; "in the air" is a single support
ended with the swing sole's lowest corner more than 1 cm above the ground (the plant's truth, read
from the log after the run).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from compliant_walk.experiments.push_limit import PushPhase, base_scenario, push_time_s
from compliant_walk.scenarios import PushSpec, load_scenario
from compliant_walk.sim.closed_loop import simulate
from found_before import AS_FOUND

IN_AIR_M = 0.01  # a swing sole this far up when its single support ended was not on the ground [m]
#: the half set's draw 12 (seed 0 of `robustness`, 6 steps; its values rounded): heavier than the model, its trunk CoM
#: forward, a 46 Hz servo lag and one cycle of sensor delay
HALF_SET_DRAW = {"mass_scale": 1.0604, "com_offset": (0.0127, -0.0070, 0.0), "friction": 0.8617,
                 "joint_noise": 0.00111, "gyro_noise": 0.0466, "torque_bandwidth_hz": 45.57, "sensor_delay_s": 0.00073}
HALF_SET_SEED = 787150820


def swings_ended_in_the_air(log) -> list[float]:
    """The times [s] at which a single support ended with a swing sole above IN_AIR_M."""
    support, time = np.asarray(log["support"]), np.asarray(log["time"])
    corners = np.asarray(log["corner_pos_world"]).reshape(len(time), 8, 3)
    ends = np.flatnonzero((support[1:] == 0) & (support[:-1] != 0)) + 1
    return [float(time[i]) for i in ends if corners[i, :, 2].reshape(2, 4).min(axis=1).max() > IN_AIR_M]


def _walk(scenario, after_horizontal: bool, **keys):
    controller = scenario.controller.with_flat(touchdown_after_horizontal=after_horizontal, **keys)
    result = simulate(dataclasses.replace(scenario, controller=controller))
    assert result.error is None, result.error
    return result


@pytest.mark.slow
@pytest.mark.parametrize("after_horizontal", [True, False], ids=["after-horizontal", "armed-at-half"])
def test_a_dynamic_swing_is_not_ended_in_the_air_by_its_own_deceleration(after_horizontal):
    """The half set's draw: armed from the middle of the swing, a single support ends with the foot
    in the air and the walk falls; armed at the horizontal motion's end it walks its 6 steps. The slip
    watch is off in both, as when the fall was found: armed at half, this draw's stance foot turns 2.8
    deg in its third single support, and the swings slowed from then on walk it. With the settings it
    was found with (tests/found_before.py); with today's defaults and the slip watch off it falls
    either way, after its 6 steps (on, it walks either way)."""
    base = load_scenario("dynamic").with_steps(6)
    scenario = dataclasses.replace(base, plant=dataclasses.replace(base.plant, **HALF_SET_DRAW),
                                   sim=dataclasses.replace(base.sim, seed=HALF_SET_SEED))
    result = _walk(scenario, after_horizontal, swing_slip_turn_deg=0.0, **AS_FOUND)
    in_air = swings_ended_in_the_air(result.log)
    if after_horizontal:
        assert not result.fell and result.steps_completed == 6, (result.fall_time, in_air)
    else:
        assert result.fell and in_air and in_air[0] < result.fall_time, (result.fall_time, in_air)


@pytest.mark.slow
@pytest.mark.parametrize("after_horizontal", [True, False], ids=["after-the-shift", "during-the-shift"])
def test_a_swing_whose_foothold_a_push_moved_is_not_ended_while_the_foothold_moves(after_horizontal):
    """A 12 N s forward push (0.1 s) in the middle of the 4-step walk's second double support: the
    next swing's foothold moves; ended by contact while it moves, the swing stops 6 cm up and the walk
    falls; waiting for the shift, the walk survives the 2 s after the push (push-limit's criterion)."""
    scenario = base_scenario("dynamic", PushPhase.DOUBLE)
    at_s = push_time_s(simulate(scenario).log, PushPhase.DOUBLE)
    push = PushSpec(start=at_s, duration=0.1, force=(120.0, 0.0, 0.0))
    pushed = dataclasses.replace(scenario, pushes=(push,), sim=dataclasses.replace(scenario.sim, duration=at_s + 2.6))
    result = _walk(pushed, after_horizontal)
    in_air = swings_ended_in_the_air(result.log)
    if after_horizontal:
        assert not result.fell, (result.fall_time, in_air)
    else:
        assert result.fell and in_air and in_air[0] < result.fall_time, (result.fall_time, in_air)
