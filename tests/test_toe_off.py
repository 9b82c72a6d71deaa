"""Toe-off (controller/forces/toe_off.py): in a double support, once the leaving foot's ankle
pitch is within ``toe_off_margin_rad`` of its dorsiflexion limit, that foot goes onto its toe
line until it lifts: its heel corners' upper bounds fall linearly from their loads at the
trigger to 0 N over the ramp (0 s: at once) and then leave the support mask, its toe corners
take half the heels' finite upper bound each. Bounds compared to 1e-9 N."""

from __future__ import annotations

import numpy as np
import pytest

from compliant_walk.controller.forces.contact_schedule import HEELS, TOES, UNBOUNDED_N, corner_bounds, ramp_buffer
from compliant_walk.controller.forces.toe_off import ANKLE_PITCH, ToeOff, dorsiflexion_limits_rad
from compliant_walk.controller.params.config import ControllerConfig, GaitParams
from compliant_walk.controller.planning.gait_sequencer import DOUBLE, LEFT, SINGLE, make_plan
from compliant_walk.robot import load_robot_model
from compliant_walk.robot.robot_names import LEG, TAEMU_NAMES

TOL_N = 1e-9
LIMIT_RAD = -1.0  # the shipped TaeMu's ankle pitch range is [-1, 1] rad (robot/taemu.xml)
MARGIN_RAD = 0.1


def _leaving_double_support():
    """The first double support of a dynamic walk whose foot lifts at its end, and that foot's index."""
    _, phases = make_plan(GaitParams(mode="dynamic", steps=4))
    phase = next(p for p in phases if p.kind == DOUBLE and p.lifts_next is not None and np.isfinite(p.duration_s))
    return phase, int(phase.lifts_next), phases


def _ankles(leaving: int, angle_rad: float) -> np.ndarray:
    q = np.zeros(2 * LEG)
    q[LEG * leaving + ANKLE_PITCH] = angle_rad
    return q


def test_the_taemu_ankles_dorsiflexion_limit_is_the_lower_end_of_its_pitch_range():
    limits = dorsiflexion_limits_rad(load_robot_model(), TAEMU_NAMES)
    assert limits == pytest.approx([LIMIT_RAD, LIMIT_RAD], abs=1e-12)


def test_toe_off_is_off_by_default():
    assert ControllerConfig().forces.toe_off is False
    assert ControllerConfig.from_flat({"contact_toe_off": True}).forces.toe_off is True


def test_the_leaving_foot_goes_on_its_toes_only_once_its_ankle_nears_the_limit_and_stays_there_until_lift_off():
    phase, leaving, phases = _leaving_double_support()
    toe_off = ToeOff(np.array([LIMIT_RAD, LIMIT_RAD]), MARGIN_RAD)
    assert toe_off.update(phase, 0.0, _ankles(leaving, LIMIT_RAD + MARGIN_RAD + 0.01)) == -1
    assert toe_off.update(phase, 0.0, _ankles(leaving, LIMIT_RAD + MARGIN_RAD - 0.01)) == leaving
    assert toe_off.update(phase, 0.0, _ankles(leaving, 0.0)) == leaving  # the heel lifted: the ankle left its limit
    assert toe_off.count == 1
    single = next(p for p in phases if p.kind == SINGLE)
    assert toe_off.update(single, 0.0, _ankles(leaving, LIMIT_RAD)) == -1


def test_the_other_foots_ankle_on_its_limit_starts_no_toe_off():
    phase, leaving, _ = _leaving_double_support()
    toe_off = ToeOff(np.array([LIMIT_RAD, LIMIT_RAD]), MARGIN_RAD)
    assert toe_off.update(phase, 0.0, _ankles(1 - leaving, LIMIT_RAD)) == -1


@pytest.mark.parametrize("elapsed_fraction", [0.1, 0.97])  # outside the leaving ramp, and inside it
def test_a_foot_on_its_toe_line_has_no_heel_support_and_its_toes_take_the_heels_bound(elapsed_fraction):
    phase, leaving, _ = _leaving_double_support()
    ramp_s = 0.5 * phase.duration_s
    bounds = corner_bounds(phase, elapsed_fraction * phase.duration_s, 600.0, 10.0, ramp_s, LEFT, ramp_buffer())
    src_lower, src_upper = bounds.lower.copy(), bounds.upper.copy()
    toe_off = ToeOff(np.array([LIMIT_RAD, LIMIT_RAD]), MARGIN_RAD)
    toe_off.update(phase, 0.0, _ankles(leaving, LIMIT_RAD))
    out = toe_off.bounds(bounds)
    base = 4 * leaving
    heels = [base + k for k in HEELS]
    assert np.all(out.lower[heels] == 0.0) and np.all(out.upper[heels] == 0.0)
    assert not out.supporting[heels].any() and out.supporting[[base + k for k in TOES]].all()
    for k in TOES:
        want = src_upper[base + k] if src_upper[base + k] >= UNBOUNDED_N else src_upper[base + k] + 0.5 * src_upper[heels].sum()
        assert out.upper[base + k] == pytest.approx(want, abs=TOL_N)
        assert out.lower[base + k] == pytest.approx(src_lower[base + k], abs=TOL_N)
    other = slice(4 * (1 - leaving), 4 * (1 - leaving) + 4)
    assert np.allclose(out.lower[other], src_lower[other], atol=TOL_N)
    assert np.allclose(out.upper[other], src_upper[other], atol=TOL_N)
    assert out.supporting[other].all()


def test_the_push_off_adds_plantarflexion_on_the_toe_off_ankle_in_proportion_to_its_pitch_past_the_start():
    phase, leaving, _ = _leaving_double_support()
    push_nm_rad = 500.0
    toe_off = ToeOff(np.array([LIMIT_RAD, LIMIT_RAD]), MARGIN_RAD, push_nm_rad)
    q = _ankles(leaving, LIMIT_RAD + 0.04)  # 0.06 rad past the start
    tau = np.zeros(2 * LEG)
    toe_off.add_push(tau, q)  # no toe-off yet: nothing
    assert not tau.any()
    toe_off.update(phase, 0.0, q)
    toe_off.add_push(tau, q)
    ankle = LEG * leaving + ANKLE_PITCH
    assert tau[ankle] == pytest.approx(push_nm_rad * (MARGIN_RAD - 0.04), abs=1e-9)
    assert np.count_nonzero(tau) == 1
    tau[:] = 0.0
    toe_off.add_push(tau, _ankles(leaving, LIMIT_RAD + MARGIN_RAD + 0.05))  # the ankle past the start the other way
    assert not tau.any()


def test_the_heels_load_falls_linearly_from_its_value_at_the_trigger_over_the_ramp():
    phase, leaving, _ = _leaving_double_support()
    bounds = corner_bounds(phase, 0.1 * phase.duration_s, 600.0, 10.0, 0.5 * phase.duration_s, LEFT, ramp_buffer())
    src_lower = bounds.lower.copy()
    ramp_s, start_n = 0.1, 200.0
    toe_off = ToeOff(np.array([LIMIT_RAD, LIMIT_RAD]), MARGIN_RAD, 0.0, ramp_s)
    loads = np.full(8, start_n)
    toe_off.update(phase, 0.02, _ankles(leaving, LIMIT_RAD), loads)
    heels = [4 * leaving + k for k in HEELS]
    half = toe_off.bounds(bounds, 0.02 + 0.5 * ramp_s)
    assert half.upper[heels] == pytest.approx([0.5 * start_n] * 2, abs=TOL_N)
    assert half.lower[heels] == pytest.approx(0.5 * src_lower[heels], abs=TOL_N)
    assert half.supporting[heels].all()
    done = toe_off.bounds(bounds, 0.02 + ramp_s)
    assert not done.upper[heels].any() and not done.supporting[heels].any()


@pytest.mark.slow
def test_with_toe_off_and_a_push_the_dynamic_walk_lifts_its_leaving_heels_and_leaves_the_ankle_limit_more():
    """`dynamic`, 6 steps, toe-off with a 300 N m/rad push against the defaults: both walk every
    step; in double support the leaving heel rises above its toe line (measured 20 steps: up to
    5.3 cm against 1.2 cm without; asserted >= 3 cm), and a supporting ankle sits on its -1 rad
    limit in fewer cycles (20 steps: 12.0 % against 19.7 %; asserted: fewer by 3 points)."""
    import dataclasses

    from compliant_walk.scenarios import load_scenario
    from compliant_walk.sim.closed_loop import simulate

    base = load_scenario("dynamic").with_steps(6)
    forces = dataclasses.replace(base.controller.forces, toe_off=True, toe_off_push_nm_rad=300.0)
    toe = dataclasses.replace(base, controller=dataclasses.replace(base.controller, forces=forces))
    measured = []
    for scenario in (base, toe):
        result = simulate(scenario)
        assert result.error is None and not result.fell and result.steps_completed == 6, result.fall_time
        log = result.log
        q, sc, cw = (np.asarray(log[k]) for k in ("q", "supporting_corners", "corner_pos_world"))
        feet = np.stack([sc[:, :4].any(1), sc[:, 4:].any(1)], 1)
        on_limit = np.stack([q[:, ANKLE_PITCH] <= LIMIT_RAD + 0.01, q[:, LEG + ANKLE_PITCH] <= LIMIT_RAD + 0.01], 1)
        heel_above_toe = np.stack([cw[:, 2:4, 2].mean(1) - cw[:, 0:2, 2].mean(1),
                                   cw[:, 6:8, 2].mean(1) - cw[:, 4:6, 2].mean(1)], 1)
        double = feet.all(1)
        measured.append(((on_limit & feet).any(1).mean(), heel_above_toe[double].max()))
    (limit_off, _), (limit_on, heel_on) = measured
    assert heel_on >= 0.03, measured
    assert limit_on <= limit_off - 0.03, measured
