"""References in time: the rest-to-rest blends, the swing-foot trajectory (2a), the CoM
segments (1a) and the gait sequencer's offline plan.

Tolerances (stated once, used below):
* boundary values of the blends and trajectories: 1e-12 (closed-form polynomials);
* analytic derivatives against central finite differences (step 1e-6 s): 1e-6;
* footstep plan positions and phase durations: 1e-12 m / s (products of TOML literals).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from compliant_walk.controller.kernels.cubic import cubic, cubic_blend, quintic_blend
from compliant_walk.controller.params.config import GaitParams
from compliant_walk.controller.planning.gait_sequencer import (
    DOUBLE,
    LEFT,
    RIGHT,
    SINGLE,
    GaitSequencer,
    make_plan,
    plan_duration_s,
)
from compliant_walk.controller.static_gait.com_trajectory import ComSegment, hold, stance_target
from compliant_walk.controller.swing.swing_trajectory import SwingTrajectory

TOL = 1e-12
FD_STEP_S = 1e-6
FD_TOL = 1e-6
# just inside either end, so the polynomial branch (not the clamp) is evaluated: with these,
# h, h' and h'' of the blends are below 1e-12 away from their end values analytically
INSIDE = 1e-15


@pytest.mark.parametrize("duration_s", [0.5, 1.5, 2.0])
@pytest.mark.parametrize("blend", [cubic_blend, quintic_blend])
def test_blends_start_at_zero_end_at_one_with_zero_end_velocity(blend, duration_s):
    for t in (0.0, INSIDE * duration_s):
        h, dh, _ = blend(t, duration_s)
        assert abs(h) <= TOL and abs(dh) <= TOL, f"{blend.__name__} at t={t}: h={h}, h'={dh} (1e-12)"
    for t in (duration_s, duration_s * (1.0 - INSIDE)):
        h, dh, _ = blend(t, duration_s)
        assert abs(h - 1.0) <= TOL and abs(dh) <= TOL, f"{blend.__name__} at t={t}: h={h}, h'={dh} (1e-12)"
    h_mid, dh_mid, _ = blend(0.5 * duration_s, duration_s)
    assert abs(h_mid - 0.5) <= TOL, "symmetric blend passes 1/2 at mid-time (1e-12)"
    assert dh_mid > 1.0 / duration_s, "the blend moves fastest mid-way, faster than a linear ramp"


@pytest.mark.parametrize("duration_s", [0.5, 2.0])
def test_quintic_blend_also_has_zero_end_accelerations(duration_s):
    for t in (0.0, INSIDE * duration_s, duration_s * (1.0 - INSIDE), duration_s):
        assert abs(quintic_blend(t, duration_s)[2]) <= TOL, f"quintic h'' at t={t} (1e-12)"
    # the cubic's acceleration steps at the ends: that is what the quintic removes
    assert abs(cubic_blend(INSIDE * duration_s, duration_s)[2] - 6.0 / duration_s**2) <= 1e-9


@pytest.mark.parametrize("blend", [cubic_blend, quintic_blend])
def test_blend_velocity_and_acceleration_are_the_derivatives_of_position(blend):
    duration = 1.7
    for t in np.linspace(0.05, 1.65, 17):
        h_p, dh_p, _ = blend(t + FD_STEP_S, duration)
        h_m, dh_m, _ = blend(t - FD_STEP_S, duration)
        _, dh, ddh = blend(t, duration)
        assert abs((h_p - h_m) / (2 * FD_STEP_S) - dh) <= FD_TOL, f"h' at t={t} (1e-6)"
        assert abs((dh_p - dh_m) / (2 * FD_STEP_S) - ddh) <= FD_TOL, f"h'' at t={t} (1e-6)"


def test_blends_hold_their_end_values_outside_the_interval():
    for blend in (cubic_blend, quintic_blend):
        assert blend(-0.3, 1.0) == (0.0, 0.0, 0.0)
        assert blend(1.3, 1.0) == (1.0, 0.0, 0.0)
        assert blend(0.2, 0.0) == (1.0, 0.0, 0.0), "a zero duration is an immediate step"


def test_cubic_goes_from_p0_to_p1_at_rest():
    p0, p1, duration = np.array([0.1, -0.2, 0.7]), np.array([0.3, 0.05, 0.68]), 2.0
    for t, expected in ((0.0, p0), (INSIDE * duration, p0), (duration * (1 - INSIDE), p1), (duration, p1)):
        pos, vel, _ = cubic(t, duration, p0, p1)
        np.testing.assert_allclose(pos, expected, rtol=0, atol=TOL, err_msg=f"cubic position at t={t} (1e-12)")
        np.testing.assert_allclose(vel, 0.0, atol=TOL, err_msg=f"cubic velocity at t={t} (1e-12)")
    pos, _, _ = cubic(0.5 * duration, duration, p0, p1)
    np.testing.assert_allclose(pos, 0.5 * (p0 + p1), atol=TOL, err_msg="cubic mid-point (1e-12)")


# ------------------------------------------------------------------ swing trajectory (2a)
def swing(start=(0.0, -0.30, 0.01), goal=(0.20, -0.30, 0.0), fraction=0.85) -> SwingTrajectory:
    return SwingTrajectory(t0_s=3.0, duration_s=1.5, start=np.array(start), goal=np.array(goal), lift_height_m=0.20,
                           horizontal_fraction=fraction, start_roll_pitch=np.array([0.02, -0.03]))


def test_swing_starts_at_the_lift_off_point_and_ends_at_the_foothold_at_rest():
    traj = swing()
    pos, vel, roll_pitch = traj.at(traj.t0_s)
    np.testing.assert_allclose(pos, traj.start, atol=TOL, err_msg="swing start (1e-12 m)")
    np.testing.assert_allclose(vel, 0.0, atol=TOL, err_msg="swing starts at rest (1e-12 m/s)")
    np.testing.assert_allclose(roll_pitch, traj.start_roll_pitch, atol=TOL, err_msg="lift-off sole attitude")
    pos, vel, roll_pitch = traj.at(traj.t0_s + traj.duration_s)
    np.testing.assert_allclose(pos, traj.goal, atol=TOL, err_msg="swing ends on the foothold (1e-12 m)")
    np.testing.assert_allclose(vel, 0.0, atol=TOL, err_msg="swing ends at rest (1e-12 m/s)")
    np.testing.assert_allclose(roll_pitch, 0.0, atol=TOL, err_msg="sole level at touchdown (1e-12 rad)")
    assert traj.phase(traj.t0_s) == 0.0 and traj.phase(traj.t0_s + traj.duration_s) == 1.0


@pytest.mark.parametrize(("start_z", "goal_z"), [(0.0, 0.0), (0.01, 0.0), (0.0, 0.05)])
def test_swing_reaches_lift_height_above_the_higher_end_at_mid_swing(start_z, goal_z):
    traj = swing(start=(0.0, -0.3, start_z), goal=(0.2, -0.3, goal_z))
    mid = traj.t0_s + 0.5 * traj.duration_s
    pos, vel, _ = traj.at(mid)
    top = max(start_z, goal_z) + traj.lift_height_m
    assert abs(pos[2] - top) <= TOL, f"mid-swing height {pos[2]} m, wanted {top} m (1e-12 m)"
    assert abs(vel[2]) <= TOL, "the apex is a turning point (1e-12 m/s)"
    heights = [traj.at(t)[0][2] for t in np.linspace(traj.t0_s, traj.t0_s + traj.duration_s, 301)]
    assert max(heights) <= top + TOL, "the apex is the highest point"


@pytest.mark.parametrize("fraction", [0.5, 0.85, 1.0])
def test_swing_horizontal_motion_is_over_by_the_horizontal_fraction(fraction):
    traj = swing(fraction=fraction)
    t_end = traj.t0_s + fraction * traj.duration_s
    for t in np.linspace(t_end, traj.t0_s + traj.duration_s, 20):
        pos, vel, _ = traj.at(t)
        np.testing.assert_allclose(pos[:2], traj.goal[:2], atol=TOL, err_msg=f"horizontal at the goal at t={t} (1e-12 m)")
        np.testing.assert_allclose(vel[:2], 0.0, atol=TOL, err_msg=f"no horizontal motion at t={t} (1e-12 m/s)")
    # ... and not before: just before t_end the foot is still moving toward the goal
    pos, vel, _ = traj.at(t_end - 0.05 * traj.duration_s)
    assert pos[0] < traj.goal[0] - 1e-5 and vel[0] > 1e-3, "horizontal motion must last until the fraction"


def test_swing_velocity_is_the_derivative_of_its_position():
    traj = swing()
    for t in np.linspace(traj.t0_s + 0.01, traj.t0_s + traj.duration_s - 0.01, 37):
        fd = (traj.at(t + FD_STEP_S)[0] - traj.at(t - FD_STEP_S)[0]) / (2 * FD_STEP_S)
        np.testing.assert_allclose(traj.at(t)[1], fd, atol=FD_TOL, err_msg=f"swing velocity at t={t} (1e-6 m/s)")


# ------------------------------------------------------------------ CoM segments (1a)
@pytest.mark.parametrize("profile", ["cubic", "quintic"])
@pytest.mark.parametrize("midpoint", [False, True])
def test_com_segment_starts_where_the_last_desired_com_was_and_reaches_its_goal(profile, midpoint):
    start = np.array([0.01, -0.14, 0.76])           # relative to the anchor (right) foot
    goal = np.array([0.04, 0.04, 0.76]) if not midpoint else np.array([0.0, 0.0, 0.76])
    entry = np.array([0.2, 0.3, 0.0])               # target foot from the anchor at t0
    now = np.array([0.205, 0.297, 0.002])           # ... as measured later (the feet moved a little)
    seg = ComSegment(anchor=RIGHT, t0_s=5.5, duration_s=2.0, start_rel_anchor=start, goal_rel_target=goal,
                     target=LEFT, target_rel_anchor_entry=entry, midpoint=midpoint, profile=profile)
    for t in (seg.t0_s - 0.1, seg.t0_s):
        rel, vel, acc = seg.desired(t, now)
        np.testing.assert_allclose(rel, start, atol=TOL, err_msg="continuous at the segment start (1e-12 m)")
        np.testing.assert_allclose(vel, 0.0, atol=TOL, err_msg="starts at rest (1e-12 m/s)")
    # right after the start the reference moves off smoothly (within the blend's h(t) scale)
    rel, _, _ = seg.desired(seg.t0_s + 1e-4, now)
    assert np.linalg.norm(rel - start) < 1e-6, "no jump just after the start (1e-6 m after 0.1 ms)"
    expected = (0.5 * now if midpoint else now) + goal
    for t in (seg.t0_s + seg.duration_s, seg.t0_s + seg.duration_s + 1.0):
        rel, vel, acc = seg.desired(t, now)
        np.testing.assert_allclose(rel, expected, atol=TOL,
                                   err_msg="goal relative to the target foot as measured now (1e-12 m)")
        np.testing.assert_allclose(vel, 0.0, atol=TOL, err_msg="arrives at rest (1e-12 m/s)")
        np.testing.assert_allclose(acc, 0.0, atol=TOL)
    if profile == "quintic":
        np.testing.assert_allclose(seg.desired(seg.t0_s, now)[2], 0.0, atol=TOL,
                                   err_msg="quintic starts without an acceleration step (1e-12 m/s^2)")


def test_com_segment_refuses_an_output_that_is_not_a_com_reference_record_each_new_buffer_checked():
    from compliant_walk.controller.static_gait.com_trajectory import new_com_reference
    seg = hold(RIGHT, 1.0, np.array([0.04, 0.04, 0.76]))
    feet = np.zeros((2, 3))
    good = new_com_reference()
    seg.desired_into(1.5, feet, good)  # checked once, then taken as checked
    seg.desired_into(1.6, feet, good)
    np.testing.assert_allclose(good["rel"][0], [0.04, 0.04, 0.76], atol=TOL)
    for bad in (np.zeros(1, dtype=[("rel", "f8", 3)]), np.zeros((2,), dtype=good.dtype)):
        with pytest.raises(ValueError, match="COM_REFERENCE"):
            seg.desired_into(1.7, feet, bad)  # a different buffer is checked again


def test_com_hold_stays_put_and_stance_targets_lie_toward_the_other_foot():
    point = np.array([0.04, 0.04, 0.76])
    seg = hold(RIGHT, 1.0, point)
    assert seg.target == seg.anchor == RIGHT
    for t in (0.5, 1.0, 3.0):
        rel, vel, acc = seg.desired(t, np.zeros(3))  # target == anchor: the controller passes a zero offset
        np.testing.assert_allclose(rel, point, atol=TOL)
        np.testing.assert_allclose(np.concatenate([vel, acc]), 0.0, atol=TOL)
    np.testing.assert_allclose(stance_target(LEFT, 0.04, 0.03, 0.76), [0.04, -0.03, 0.76], atol=TOL)
    np.testing.assert_allclose(stance_target(RIGHT, 0.04, 0.03, 0.76), [0.04, 0.03, 0.76], atol=TOL)


# ------------------------------------------------------------------ gait sequencer
def test_ten_step_plan_has_footholds_step_length_apart_alternating_sides():
    gait = GaitParams(steps=10)
    plan, _ = make_plan(gait)
    half = 0.5 * gait.step_width_m
    assert plan.positions.shape == (12, 3), "two initial footholds and one per step"
    np.testing.assert_allclose(plan.positions[:2], [[0.0, half, 0.0], [0.0, -half, 0.0]], atol=TOL)
    assert list(plan.sides[:2]) == [LEFT, RIGHT]
    steps = plan.positions[2:]
    assert list(plan.sides[2:]) == [RIGHT, LEFT] * 5, "right foot first, then alternating"
    np.testing.assert_allclose(np.diff(plan.positions[1:, 0]), 0.20, atol=TOL, err_msg="0.2 m apart in x (1e-12 m)")
    np.testing.assert_allclose(steps[:, 1], np.where(plan.sides[2:] == LEFT, 0.15, -0.15), atol=TOL,
                               err_msg="y = +0.15 m left, -0.15 m right (1e-12 m)")
    np.testing.assert_allclose(steps[:, 2], 0.0, atol=TOL, err_msg="flat ground")
    np.testing.assert_allclose(steps[-1, 0], 10 * 0.20, atol=TOL)


def test_ten_step_plan_phase_durations_come_from_gait_params():
    gait = GaitParams(steps=10, double_support_s=2.0, single_support_s=1.5)
    _, phases = make_plan(gait)
    assert len(phases) == 22, "initial transfer, then a swing and a transfer per step, then the final stance"
    assert [p.kind for p in phases[:-1]] == [DOUBLE] + [SINGLE, DOUBLE] * 10
    for p in phases[:-1]:
        expected = gait.single_support_s if p.kind == SINGLE else gait.double_support_s
        assert abs(p.duration_s - expected) <= TOL, f"{p.kind} phase of step {p.step}: {p.duration_s} s"
    assert phases[-1].kind == DOUBLE and math.isinf(phases[-1].duration_s) and phases[-1].to_midpoint
    swings = [p for p in phases if p.kind == SINGLE]
    assert [p.other for p in swings] == [RIGHT, LEFT] * 5 and all(p.stance == 1 - p.other for p in swings)
    assert [p.step for p in swings] == list(range(10))
    finite = sum(p.duration_s for p in phases[:-1])
    assert abs(finite - (2.0 + 10 * 3.5)) <= TOL
    assert abs(plan_duration_s(gait, settle_s=1.0) - (finite + 1.0)) <= TOL


def test_other_gait_params_change_the_plan_accordingly():
    gait = GaitParams(steps=3, step_length_m=0.15, step_width_m=0.25, double_support_s=1.2, single_support_s=0.8)
    plan, phases = make_plan(gait)
    np.testing.assert_allclose(plan.positions[2:, 0], [0.15, 0.30, 0.45], atol=TOL)
    np.testing.assert_allclose(np.abs(plan.positions[:, 1]), 0.125, atol=TOL)
    assert {p.duration_s for p in phases[:-1] if p.kind == SINGLE} == {0.8}
    assert {p.duration_s for p in phases[:-1] if p.kind == DOUBLE} == {1.2}


def test_sequencer_switches_phases_on_the_plan_clock_and_gives_swing_goals_relative_to_stance():
    gait = GaitParams(steps=10)
    seq = GaitSequencer(gait)
    period = 0.002
    switches = []
    for k in range(int(round(12.0 / period))):
        t = k * period
        if seq.update(t):
            switches.append((round(t, 9), seq.phase.kind))
    expected_times = [0.0, 2.0, 3.5, 5.5, 7.0, 9.0, 10.5]
    assert [s[0] for s in switches] == pytest.approx(expected_times, abs=period + 1e-9), \
        "phase changes at the cumulative planned durations (one control period)"
    assert [s[1] for s in switches] == [DOUBLE, SINGLE, DOUBLE, SINGLE, DOUBLE, SINGLE, DOUBLE]
    # the first swing (right) lands 0.2 m ahead of and 0.3 m right of the left stance foot
    first_swing = next(p for p in seq.phases if p.kind == SINGLE)
    np.testing.assert_allclose(seq.foothold_offset(first_swing), [0.20, -0.30, 0.0], atol=TOL)
    second_swing = [p for p in seq.phases if p.kind == SINGLE][1]
    np.testing.assert_allclose(seq.foothold_offset(second_swing), [0.20, 0.30, 0.0], atol=TOL)
