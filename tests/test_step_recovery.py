"""Stepping to recover in the dynamic gait (docs/design.md, "Stepping to recover")."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from compliant_walk.controller.dcm.dcm_plan import new_dcm_reference
from compliant_walk.controller.dcm.dcm_regulator import DCM_LAW
from compliant_walk.controller.dcm.step_recovery import capture_foothold, touchdown_dcm_error
from compliant_walk.controller.interface.enums import LEFT, RIGHT
from compliant_walk.controller.kernels.records import new_record
from compliant_walk.controller.params.config import ControllerConfig
from compliant_walk.controller.swing import retarget as rt
from compliant_walk.controller.swing.swing_trajectory import new_sole_reference
from compliant_walk.errors import ConfigError
from compliant_walk.experiments.push_limit import PushDirection, PushPhase, base_scenario, push_time_s
from compliant_walk.scenarios import PushSpec

OMEGA, GAIN, MARGIN = 3.92, 3.0, 0.01
HALF_LENGTH, HALF_WIDTH = 0.125, 0.075  # the sole [m]


def _stance(vrp=(0.0, 0.0)):
    """Corners (8, 3) and mask of a single support on a sole centred on ``vrp``."""
    corners = np.zeros((8, 3))
    for k, (sx, sy) in enumerate([(1, 1), (1, -1), (-1, -1), (-1, 1)]):
        corners[k, :2] = vrp[0] + sx * HALF_LENGTH, vrp[1] + sy * HALF_WIDTH
    supporting = np.zeros(8, dtype=bool)
    supporting[:4] = True
    return corners, supporting


def _predict(error_xy, remaining_s, ki=0.0):
    law, reference = new_record(DCM_LAW), new_dcm_reference()
    w, ref = law[0], reference[0]
    ref.xi[:2] = (0.3, 0.1)
    ref.vrp[:2] = (0.2, 0.05)
    w.xi[:2] = ref.xi[:2] + np.asarray(error_xy)
    w.gain, w.ki, w.omega, w.margin = GAIN, ki, OMEGA, MARGIN
    corners, supporting = _stance((0.2, 0.05))
    largest = touchdown_dcm_error(law, reference, corners, supporting, remaining_s)
    return w.touchdown.copy(), largest


def test_an_error_the_ankle_can_hold_decays_and_one_it_cannot_grows_as_the_pendulum_says():
    small, _ = _predict((0.02, -0.01), 0.3)  # the clipped CoP is not reached: e' = -k e
    assert small == pytest.approx(np.array([0.02, -0.01]) * math.exp(-GAIN * 0.3), rel=0.03)
    big, largest = _predict((0.2, 0.0), 0.3)  # CoP held at the toe, c = 0.125 - 0.01 from the VRP
    c = HALF_LENGTH - MARGIN
    assert big[0] == pytest.approx(c + math.exp(OMEGA * 0.3) * (0.2 - c), rel=0.02)
    assert largest == pytest.approx(abs(big[0]))
    side, _ = _predict((0.0, -0.12), 0.25)  # sideways the sole is narrower
    c = -(HALF_WIDTH - MARGIN)
    assert side[1] == pytest.approx(c + math.exp(OMEGA * 0.25) * (-0.12 - c), rel=0.02)


def test_a_dcm_offset_moves_the_foothold_by_the_predicted_touchdown_error():
    config = ControllerConfig()
    error, _ = _predict((0.0, 0.12), 0.2)  # DCM pushed toward the left swing foot's side
    assert error[1] > 0.12
    planned = np.array([0.4, 0.25])
    goal = capture_foothold(planned, error, LEFT, config)
    assert goal == pytest.approx(planned + error)
    # the kinematic limits: not beyond recovery_max_width_m, never across the stance foot, not too far ahead
    assert capture_foothold(planned, np.array([0.0, 0.5]), LEFT, config)[1] == config.recovery.max_width_m
    assert capture_foothold(planned, np.array([0.0, -0.3]), LEFT, config)[1] == 0.25  # by default never inward
    inward = ControllerConfig.from_flat({"recovery_max_inward_m": 0.1})
    assert capture_foothold(planned, np.array([0.0, -0.05]), LEFT, inward)[1] == pytest.approx(0.2)
    assert capture_foothold(planned, np.array([0.0, -0.3]), LEFT, inward)[1] == inward.recovery.min_width_m
    assert capture_foothold(np.array([0.4, -0.25]), np.array([0.0, 0.3]), RIGHT, inward)[1] == \
        -inward.recovery.min_width_m
    assert capture_foothold(planned, np.array([0.5, 0.0]), LEFT, config)[0] == config.recovery.max_step_m
    assert capture_foothold(planned, np.array([-1.2, 0.0]), LEFT, config)[0] == -config.recovery.max_step_m


def test_a_retarget_keeps_the_swing_reference_continuous_and_reaches_its_goal():
    shift = rt.new_shift()

    def at(t):
        ref = new_sole_reference()
        rt.add_shift(t, shift, ref)
        return ref[0].pos[:2].copy(), ref[0].vel[:2].copy()

    assert at(0.3)[0] == pytest.approx([0.0, 0.0])
    rt.retarget(shift, 0.2, 0.4, np.array([0.1, -0.05]))
    assert at(0.2)[0] == pytest.approx([0.0, 0.0]) and at(0.2)[1] == pytest.approx([0.0, 0.0])
    before = at(0.3)
    rt.retarget(shift, 0.3, 0.45, np.array([0.2, 0.0]))  # again, mid-way: from where and how fast it is
    after = at(0.3)
    assert after[0] == pytest.approx(before[0]) and after[1] == pytest.approx(before[1])
    assert at(0.45)[0] == pytest.approx([0.2, 0.0]) and at(0.5)[1] == pytest.approx([0.0, 0.0])
    ts = np.arange(0.3, 0.45, 0.002)
    steps = np.abs(np.diff([at(t)[0] for t in ts], axis=0)).max()
    assert steps < 0.004  # no jump: at most 2 mm per 2 ms cycle (about 1.5 m/s)


def test_recovery_widths_out_of_order_are_a_config_error():
    with pytest.raises(ConfigError, match="recovery_min_width_m"):
        ControllerConfig.from_flat({"recovery_min_width_m": 0.5, "recovery_max_width_m": 0.4})


PUSH_NS = 25.0  # above the 18 N s of standing still on the stance sole, sideways


def _pushed(recovery: bool):
    from compliant_walk.sim.closed_loop import simulate

    scenario = base_scenario("dynamic", PushPhase.SINGLE, step_recovery=recovery)
    box: dict = {}
    reference = simulate(scenario, on_controller=lambda c: box.setdefault("c", c))
    assert not reference.fell and reference.steps_completed == scenario.gait.steps
    assert box["c"].recovery is None or box["c"].recovery.steps == 0  # no push: no foothold moved
    at = push_time_s(reference.log, PushPhase.SINGLE)
    force = PUSH_NS / 0.1 * PushDirection.LEFT.unit
    push = PushSpec(start=at, duration=0.1, force=(float(force[0]), float(force[1]), 0.0))
    pushed = dataclasses.replace(scenario, pushes=(push,), sim=dataclasses.replace(scenario.sim, duration=at + 2.1))
    box.clear()
    return simulate(pushed, on_controller=lambda c: box.setdefault("c", c)), box["c"], reference


def test_a_single_support_push_beyond_the_standing_bound_is_survived_by_stepping_and_not_without():
    from compliant_walk.experiments.push_bound import model_mass_kg, push_bound

    on, controller, reference = _pushed(True)
    at = push_time_s(reference.log, PushPhase.SINGLE)
    bound = push_bound(reference.log, at, PushDirection.LEFT.unit, model_mass_kg())
    assert PUSH_NS > 1.2 * bound.standing_bound_ns  # beyond what standing still on the stance foot holds
    assert not on.fell and on.error is None, on.fall_time
    assert controller.recovery.steps >= 1 and controller.recovery.largest_shift_m > 0.03
    off, controller, _ = _pushed(False)
    assert controller.recovery is None
    assert off.fell


def test_the_limits_turn_with_the_heading():
    config = ControllerConfig()
    heading = math.radians(90.0)  # walking along +y: the left foot's side is -x
    goal = capture_foothold(np.array([0.0, 0.4]), np.array([-0.5, 0.0]), LEFT, config, heading)
    assert goal == pytest.approx([-config.recovery.max_width_m, 0.4])
    inward = ControllerConfig.from_flat({"recovery_max_inward_m": 0.1})
    goal = capture_foothold(np.array([-0.25, 0.4]), np.array([0.3, 0.0]), LEFT, inward, heading)
    assert goal == pytest.approx([-inward.recovery.min_width_m, 0.4])
