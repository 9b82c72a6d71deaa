"""A walk that stops on both feet when the next stance foot cannot hold the DCM
(controller/dcm/double_support_rest.py): in any double support with ``recovery_double_rest``
(off by default), in the first one, the start from rest, with ``recovery_first_rest`` (on)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from compliant_walk.controller.dcm.dcm_plan import K_HOLD
from compliant_walk.controller.interface.enums import LEFT
from compliant_walk.controller.params.config import ControllerConfig
from compliant_walk.errors import ConfigError
from compliant_walk.experiments.push_bound import model_mass_kg, push_bound
from compliant_walk.experiments.push_limit import SURVIVE_S, PushDirection, PushPhase, base_scenario, push_time_s
from compliant_walk.scenarios import PushSpec
from compliant_walk.sim.closed_loop import simulate

PUSH_NS = 14.0  # a push to the right in the second double support: off, the walk falls (limit 12.4 N s)


def _walk(rest: bool):
    scenario = base_scenario("dynamic", PushPhase.DOUBLE)
    return dataclasses.replace(scenario, controller=scenario.controller.with_flat(recovery_double_rest=rest))


def _pushed(rest: bool, impulse_ns: float):
    scenario = _walk(rest)
    at = push_time_s(simulate(scenario).log, PushPhase.DOUBLE)
    force = impulse_ns / 0.1 * PushDirection.RIGHT.unit
    push = PushSpec(start=at, duration=0.1, force=(float(force[0]), float(force[1]), 0.0))
    gaits = []
    result = simulate(dataclasses.replace(scenario, pushes=(push,),
                                          sim=dataclasses.replace(scenario.sim, duration=at + 0.1 + SURVIVE_S)),
                      on_controller=lambda c: gaits.append(c.strategy))
    return result, gaits[0]


def _pushed_in_first_double(direction: PushDirection, share: float = 0.7):
    """`dynamic`'s 4-step walk pushed for 0.1 s in the middle of its first double support (the start
    from rest) with ``share`` of the capture-point bound there, watched for SURVIVE_S after the push;
    and that bound [N s]."""
    scenario = base_scenario("dynamic", PushPhase.FIRST_DOUBLE)
    reference = simulate(scenario)
    at = push_time_s(reference.log, PushPhase.FIRST_DOUBLE)
    bound = push_bound(reference.log, at, direction.unit, model_mass_kg(scenario.robot))
    force = share * bound.bound_ns / 0.1 * direction.unit
    push = PushSpec(start=at, duration=0.1, force=(float(force[0]), float(force[1]), 0.0))
    pushed = dataclasses.replace(scenario, pushes=(push,), sim=dataclasses.replace(scenario.sim,
                                                                                   duration=at + 0.1 + SURVIVE_S))
    return pushed, bound.bound_ns


def test_the_rest_is_off_by_default_and_its_key_is_a_bool():
    assert ControllerConfig().recovery.double_rest is False
    with pytest.raises(ConfigError, match="double_rest"):
        ControllerConfig().with_flat(recovery_double_rest=3.0)


def test_an_unpushed_walk_never_rests():
    gaits = []
    result = simulate(_walk(True), on_controller=lambda c: gaits.append(c.strategy))
    assert not result.fell and result.error is None
    assert gaits[0].rest.rests == 0


def test_a_sideways_push_in_double_support_that_fells_the_walk_is_survived_standing():
    """14 N s to the right (toward the next stance foot, past what it holds): off, the walk
    falls; on, the walk stops in that double support, on both feet with the DCM at rest, and
    stands for the 2 s watched after the push."""
    fallen, _ = _pushed(False, PUSH_NS)
    assert fallen.fell
    result, gait = _pushed(True, PUSH_NS)
    assert not result.fell and result.error is None
    assert gait.rest.rests == 1
    seq = gait.sequencer
    assert seq.index == 2 and seq.phase.lifts_next is None and seq.phase.duration_s == float("inf")
    assert gait.dcm.table[2].kind == K_HOLD
    support = np.asarray(result.log["support"])
    time = np.asarray(result.log["time"])
    assert np.all(support[time > time[-1] - SURVIVE_S] == 0)  # both feet down to the end


def test_the_first_rest_is_on_by_default():
    assert ControllerConfig().recovery.first_rest is True
    with pytest.raises(ConfigError, match="first_rest"):
        ControllerConfig().with_flat(recovery_first_rest="yes")


def test_a_push_the_start_cannot_hold_leaves_the_robot_standing_in_its_first_double_support():
    """A push to the right in the middle of the first double support (the start from rest, the
    right foot about to lift) of 0.7 of its capture-point bound (43 of 61.6 N s): with the first
    rest (the default) the walk never starts, and the robot stands on both feet for the 2 s
    watched after the push; with it off (and the side rest, which then watches the first double
    support too) the first swing lifts and the robot falls."""
    pushed, bound_ns = _pushed_in_first_double(PushDirection.RIGHT)
    assert bound_ns > 50.0
    gaits = []
    result = simulate(pushed, on_controller=lambda c: gaits.append(c.strategy))
    assert not result.fell and result.error is None and result.steps_completed == 0
    assert gaits[0].rest.rests == 1 and gaits[0].sequencer.index == 0
    assert np.all(np.asarray(result.log["support"]) == 0)  # both feet down throughout
    off = dataclasses.replace(pushed, controller=pushed.controller.with_flat(recovery_first_rest=False,
                                                                             recovery_side_rest=False))
    assert simulate(off).fell  # (the side rest alone, in the first double support too without the first rest, stands it)


def test_a_stop_at_rest_drops_the_f_p_low_pass_and_a_new_command_restores_it():
    """The law's low-pass gain per cycle is 1 (none) from the rest on, the configured one again once a
    commanded walk starts from that stance."""
    pushed, _ = _pushed_in_first_double(PushDirection.LEFT)
    controllers = []
    result = simulate(pushed, on_controller=controllers.append)
    assert not result.fell and result.error is None and controllers[0].strategy.rest.rests == 1
    regulator = controllers[0].strategy.dcm.regulator
    configured = regulator._alpha
    assert 0.0 < configured < 1.0 and regulator.law[0].alpha == 1.0
    controllers[0].command(0.2, 0.0, 0.0)
    assert regulator.law[0].alpha == configured


def test_the_first_double_support_pushed_toward_the_first_stance_foot_needs_the_low_pass_dropped(monkeypatch):
    """0.7 of the capture-point bound to the left in the first double support (toward the first stance
    foot, 25.1 of 35.9 N s) is survived standing; with the f_P low-pass kept through the rest, the DCM
    passes that sole's outer edge while the commanded CoP is still on its way there, and it falls."""
    from compliant_walk.controller.dcm.dcm_regulator import DcmRegulator

    pushed, bound_ns = _pushed_in_first_double(PushDirection.LEFT)
    assert 34.0 < bound_ns < 38.0
    result = simulate(pushed)
    assert not result.fell and result.error is None and result.steps_completed == 0
    monkeypatch.setattr(DcmRegulator, "unfiltered", lambda self, on: None)
    assert simulate(pushed).fell


def test_the_backward_rest_is_on_by_default_and_its_key_is_a_bool():
    assert ControllerConfig().recovery.backward_rest is True
    with pytest.raises(ConfigError, match="backward_rest"):
        ControllerConfig().with_flat(recovery_backward_rest=1.0)


@pytest.fixture(scope="module")
def walk_rest():
    """The DoubleSupportRest of a 3-step `dynamic` walk, once per module (the tests set each input they read)."""
    gaits = []
    scenario = base_scenario("dynamic", PushPhase.DOUBLE).with_steps(3)
    simulate(scenario, on_controller=lambda c: gaits.append(c.strategy))
    return gaits[0].rest


@pytest.mark.parametrize(("planned_m", "error_m", "rate_m_s", "reversed_"), [
    (0.4, -0.65, -2.0, True),    # a forward step the error takes behind the stance sole, the DCM moving back: reversed
    (0.4, -0.3, -2.0, False),    # ... to 0.14 m ahead of it (0.4 - 0.3 + 0.04, half the 8 cm trigger back): shorter
    (0.4, -0.5, -2.0, False),    # ... to 0.06 m behind its centre: within its half length (12.5 cm), beside it
    (0.4, -0.6, -2.0, True),     # ... to 0.16 m behind it: past its heel
    (0.4, -0.65, -0.5, False),   # the DCM moving back at 0.5 m/s, as it lags on the rocker board: no push
    (0.4, -0.65, math.nan, False),  # the double support not yet checked for 30 ms: no rate
    (-0.2, -0.5, -2.0, False),   # a backward step sent further back: not reversed
    (-0.2, 0.4, 2.0, True),      # a backward step the error takes ahead of the stance sole: reversed
    (0.0, -0.5, -2.0, False),    # a step beside the stance foot: behind it is no reversal
    (0.4, -0.03, -2.0, False),   # within half the trigger: no step moves
])
def test_a_step_counts_as_reversed_only_when_a_push_takes_its_foothold_across_the_stance_sole(
        walk_rest, planned_m, error_m, rate_m_s, reversed_):
    """Tolerance: none (comparisons of exact inputs; the stance sole of the walk is 0.25 m long)."""
    rest = walk_rest
    rest.predicted_along, rest._planned, rest._yaw = error_m, np.array([planned_m, 0.1]), 0.0
    rest.dcm_rate = rate_m_s
    assert rest._step_reversed() is reversed_


def test_a_backward_push_in_double_support_that_fells_the_walk_is_survived_standing():
    """Half the capture-point bound backward (28 of 56.7 N s) in the middle of the second double
    support: the foothold the next swing (the rear foot, about to swing forward) would need lies
    behind the stance sole, where that foot stands, and the DCM moves back at more than 1 m/s. With
    the backward rest (the default) the walk stops there on both feet and stands the 2 s watched
    after the push; without it the swing lifts, is sent back, and the robot falls."""
    _stands_pushed_in_double_and_falls_without(PushDirection.BACKWARD, 0.5, (50.0, 62.0),
                                               {"recovery_backward_rest": False})


def test_a_rocker_board_draw_whose_dcm_lags_and_moves_back_slowly_walks_on(tmp_path):
    """A half-set draw on the rocker board (index 53, noise seed 1): 34 ms into its 11th double support
    the DCM lags its reference by 22 cm and the step it predicts is reversed, but the DCM moves back at
    0.29 m/s. With the push speed (1 m/s) the walk goes on to its last step; without it (0 m/s) it stops
    there on both feet after 10 steps, a walk that needed no stop."""
    from compliant_walk.scenarios import scenario_from_dict
    from suite_draws import half_draw

    data = half_draw(tmp_path, scenario="rocker-across-dynamic", index=53)
    data.setdefault("sim", {})["seed"] = 1
    scenario = scenario_from_dict(data)
    gaits = []
    walked = simulate(scenario, on_controller=lambda c: gaits.append(c.strategy))
    assert not walked.fell and walked.error is None and walked.steps_completed == scenario.gait.steps
    assert gaits[0].rest.rests == 0
    eager = dataclasses.replace(scenario, controller=scenario.controller.with_flat(recovery_push_speed_m_s=0.0))
    stopped = simulate(eager, on_controller=lambda c: gaits.append(c.strategy))
    assert not stopped.fell and stopped.steps_completed < scenario.gait.steps and gaits[1].rest.rests == 1


def test_the_side_rest_is_on_by_default_and_its_key_is_a_bool():
    assert ControllerConfig().recovery.side_rest is True
    with pytest.raises(ConfigError, match="side_rest"):
        ControllerConfig().with_flat(recovery_side_rest="on")


@pytest.mark.parametrize(("predicted_m", "rate_m_s", "stops"), [
    (0.30, 1.5, True),     # 0.26 m out (less half the 8 cm trigger), beyond the 0.2 m the box gives a 0.25 m wide step
    (0.20, 1.5, False),    # 0.16 m out: the swing reaches it
    (0.30, 0.5, False),    # the error moving out at 0.5 m/s: no push
    (0.30, math.nan, False),  # not yet 30 ms into the double support: no rate
    (-0.30, -1.5, False),  # toward the stance side: left to a crossing step
])
def test_the_side_rest_stops_only_for_a_push_toward_the_swing_side_beyond_its_reach(walk_rest, predicted_m, rate_m_s,
                                                                                      stops):
    """The left foot about to swing (a 0.4 m step, 0.25 m wide: `recovery_max_width_m` 0.45 leaves it 0.2 m
    further out); the error now 5 cm. Tolerance: none (comparisons of exact inputs)."""
    rest = walk_rest
    phase = next(p for p in rest.sequencer.phases if p.lifts_next is not None and p.lifts_next == LEFT)
    rest.predicted, rest._current = (0.0, predicted_m), (0.0, 0.05)
    rest._planned, rest._yaw, rest.error_rate = np.array([0.4, 0.25]), 0.0, rate_m_s
    assert rest._pushed_beyond_reach(phase) is stops


def test_a_push_toward_the_lifting_foot_in_double_support_that_fells_the_walk_is_survived_standing():
    """0.55 of the capture-point bound to the left (21 of 38.9 N s) in the middle of the second double
    support, toward the rear foot about to lift: the next stance foot cannot hold the DCM and the swing
    cannot reach it (0.45 m beside the stance foot at most), and the error moves out at more than 1 m/s.
    With the side rest (the default) the walk stops there on both feet and stands the 2 s watched after
    the push; without it the left foot swings out as far as it may, lands inside the DCM, and the robot falls."""
    _stands_pushed_in_double_and_falls_without(PushDirection.LEFT, 0.55, (35.0, 43.0), {"recovery_side_rest": False})


def _stands_pushed_in_double_and_falls_without(direction: PushDirection, share: float, bounds_ns: tuple[float, float],
                                               off: dict) -> None:
    """`dynamic`'s 4-step walk pushed for 0.1 s in the middle of its second double support with ``share``
    of the capture-point bound (within ``bounds_ns`` [N s]): it stops there on both feet (one rest, the
    final stance) and stands the SURVIVE_S watched; with ``off`` (flat keys) it falls."""
    scenario = base_scenario("dynamic", PushPhase.DOUBLE)
    reference = simulate(scenario)
    at = push_time_s(reference.log, PushPhase.DOUBLE)
    bound = push_bound(reference.log, at, direction.unit, model_mass_kg(scenario.robot))
    assert bounds_ns[0] < bound.bound_ns < bounds_ns[1]
    force = share * bound.bound_ns / 0.1 * direction.unit
    push = PushSpec(start=at, duration=0.1, force=(float(force[0]), float(force[1]), 0.0))
    pushed = dataclasses.replace(scenario, pushes=(push,),
                                 sim=dataclasses.replace(scenario.sim, duration=at + 0.1 + SURVIVE_S))
    gaits = []
    result = simulate(pushed, on_controller=lambda c: gaits.append(c.strategy))
    assert not result.fell and result.error is None
    assert gaits[0].rest.rests == 1 and gaits[0].sequencer.phase.lifts_next is None
    support, time = np.asarray(result.log["support"]), np.asarray(result.log["time"])
    assert np.all(support[time > time[-1] - SURVIVE_S] == 0)  # both feet down to the end
    assert simulate(dataclasses.replace(pushed, controller=pushed.controller.with_flat(**off))).fell
