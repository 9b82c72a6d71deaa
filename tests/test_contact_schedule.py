"""Smooth allocation's corner-force bounds (controller/forces/contact_schedule.py), phase by phase.

The claim (README, "Smooth allocation"): a lifting foot's corner-force bounds are ramped
to zero over the last ``contact_ramp_s`` (0.9 s) of double support, a landed foot's ramped
up over the first ``contact_ramp_s``, both linearly, with a floor of
``corner_force_floor_n`` (10 N) per supporting corner, scaled by the same ramp. With s the
ramp's scale (1 outside the ramps): lower = s x floor, upper = s x (floor + weight) while
s < 1 and unbounded at s = 1. Single support: the stance foot's corners floor to unbounded,
the swing foot's 0 to 0. Bounds are compared to 1e-9 N.
"""

from __future__ import annotations

import numpy as np
import pytest

from compliant_walk.controller.forces.contact_schedule import corner_bounds
from compliant_walk.controller.params.config import ControllerConfig, GaitParams
from compliant_walk.controller.planning.gait_sequencer import DOUBLE, LEFT, RIGHT, SINGLE, make_plan

CONFIG = ControllerConfig()
FLOOR_N, RAMP_S = CONFIG.forces.corner_floor_n, CONFIG.forces.contact_ramp_s
WEIGHT_N = 62.25 * 9.81
GAIT = GaitParams(steps=2)  # double support 2.0 s, single support 1.5 s
TOL_N = 1e-9
BIG_N = 1e6  # "unbounded": any upper bound above this


def phases():
    _, plan = make_plan(GAIT)
    return plan


def foot(values: np.ndarray, side: int) -> np.ndarray:
    return values[4 * side:4 * side + 4]


def expected(scale: float) -> tuple[float, float]:
    """(lower, upper) of one corner at ramp scale ``scale``."""
    if scale >= 1.0:
        return FLOOR_N, np.inf
    return scale * FLOOR_N, scale * (FLOOR_N + WEIGHT_N)


def assert_foot(bounds, side: int, scale: float, where: str) -> None:
    lo, hi = expected(scale)
    np.testing.assert_allclose(foot(bounds.lower, side), lo, rtol=0, atol=TOL_N, err_msg=f"{where}: lower (1e-9 N)")
    if np.isinf(hi):
        assert np.all(foot(bounds.upper, side) > BIG_N), f"{where}: upper bound should be unbounded"
    else:
        np.testing.assert_allclose(foot(bounds.upper, side), hi, rtol=0, atol=TOL_N, err_msg=f"{where}: upper (1e-9 N)")


def test_the_shipped_ramp_and_floor_are_the_readmes():
    assert (RAMP_S, FLOOR_N) == (0.9, 10.0)


@pytest.mark.parametrize("elapsed_s", np.linspace(0.0, 2.0, 41))
def test_a_lifting_foots_bounds_ramp_linearly_to_zero_over_the_last_contact_ramp_s(elapsed_s):
    """The first double support (2.0 s): the right foot lifts at its end. Its scale is 1 until
    2.0 - 0.9 = 1.1 s, then (2.0 - t) / 0.9, reaching 0 N at lift-off; the left foot stays
    floor-to-unbounded throughout."""
    first = phases()[0]
    assert first.kind == DOUBLE and first.lifts_next == RIGHT and first.duration_s == GAIT.double_support_s
    bounds = corner_bounds(first, elapsed_s, WEIGHT_N, FLOOR_N, RAMP_S)
    scale = min(1.0, (first.duration_s - elapsed_s) / RAMP_S)
    assert_foot(bounds, RIGHT, scale, f"lifting right foot at {elapsed_s:.2f} s")
    assert_foot(bounds, LEFT, 1.0, f"staying left foot at {elapsed_s:.2f} s")
    assert bounds.feet == (True, True)


def test_at_lift_off_the_lifting_foot_is_bounded_to_zero_newtons():
    first = phases()[0]
    bounds = corner_bounds(first, first.duration_s, WEIGHT_N, FLOOR_N, RAMP_S)
    np.testing.assert_allclose(foot(bounds.upper, RIGHT), 0.0, atol=TOL_N)
    np.testing.assert_allclose(foot(bounds.lower, RIGHT), 0.0, atol=TOL_N)


@pytest.mark.parametrize("elapsed_s", np.linspace(0.0, 1.2, 25))
def test_a_landed_foots_bounds_ramp_linearly_up_over_the_first_contact_ramp_s(elapsed_s):
    """The double support after the right foot's swing (landed = right; the left lifts next,
    at 2.0 s): the right foot's scale is t / 0.9 from touchdown, 1 after 0.9 s."""
    after_swing = phases()[2]
    assert after_swing.kind == DOUBLE and after_swing.lifts_next == LEFT
    bounds = corner_bounds(after_swing, elapsed_s, WEIGHT_N, FLOOR_N, RAMP_S, landed=RIGHT)
    assert_foot(bounds, RIGHT, min(1.0, elapsed_s / RAMP_S), f"landed right foot at {elapsed_s:.2f} s")
    lift_scale = min(1.0, (after_swing.duration_s - elapsed_s) / RAMP_S)  # the left's lift-off ramp, from 1.1 s
    assert_foot(bounds, LEFT, lift_scale, f"left foot at {elapsed_s:.2f} s")


def test_the_ramps_are_linear_halfway_through():
    """At half the ramp a corner's bounds are half their full-ramp values: 5 N floor and
    5 N + half the weight above (not a smooth step, which also gives half but at another slope:
    checked at a quarter too)."""
    after_swing = phases()[2]
    for fraction in (0.25, 0.5, 0.75):
        bounds = corner_bounds(after_swing, fraction * RAMP_S, WEIGHT_N, FLOOR_N, RAMP_S, landed=RIGHT)
        np.testing.assert_allclose(foot(bounds.lower, RIGHT), fraction * FLOOR_N, atol=TOL_N)
        np.testing.assert_allclose(foot(bounds.upper, RIGHT), fraction * (FLOOR_N + WEIGHT_N), atol=TOL_N)


@pytest.mark.parametrize("index", [1, 3])
def test_single_support_bounds_the_stance_foot_to_its_floor_and_the_swing_foot_to_zero(index):
    single = phases()[index]
    assert single.kind == SINGLE
    bounds = corner_bounds(single, 0.7, WEIGHT_N, FLOOR_N, RAMP_S)
    assert_foot(bounds, single.stance, 1.0, "stance foot")
    np.testing.assert_allclose(foot(bounds.lower, single.other), 0.0, atol=TOL_N)
    np.testing.assert_allclose(foot(bounds.upper, single.other), 0.0, atol=TOL_N)
    assert bounds.feet == (single.stance == LEFT, single.stance == RIGHT)
    assert list(bounds.supporting) == [bounds.feet[0]] * 4 + [bounds.feet[1]] * 4


def test_every_supporting_corner_has_the_floor_and_the_floor_follows_the_config():
    first = phases()[0]
    for floor_n in (0.0, 10.0, 25.0):
        bounds = corner_bounds(first, 0.0, WEIGHT_N, floor_n, RAMP_S)
        np.testing.assert_allclose(bounds.lower, floor_n, atol=TOL_N, err_msg=f"floor {floor_n} N on all 8 corners")


START_LOADS = np.array([100.0, 120.0, 50.0, 30.0, 80.0, 60.0, 200.0, 150.0])  # N: the loads as the right's ramp begins


def _leaving_run(heel_lead: float, times: np.ndarray):
    """The first double support (the right foot leaves), called cycle by cycle as the
    controller does: the loads of the ramp's first call are START_LOADS, later ones twice them
    (the bounds follow the first)."""
    from compliant_walk.controller.forces.contact_schedule import leaving_top_up, ramp_buffer

    first, out, rows = phases()[0], ramp_buffer(), []
    for i, t in enumerate(times):
        loads = START_LOADS if i == 0 else 2.0 * START_LOADS
        bounds = corner_bounds(first, t, WEIGHT_N, FLOOR_N, RAMP_S, out=out, loads=loads, heel_lead=heel_lead)
        rows.append((foot(bounds.lower, RIGHT).copy(), foot(bounds.upper, RIGHT).copy(), leaving_top_up(bounds)))
    return first, rows


def test_ramped_from_its_load_a_leaving_corner_is_bounded_by_its_start_load_times_the_ramp_scale():
    """Each right corner's upper bound is s x its load at the ramp's first cycle (floor-limited),
    the lower s x floor; the foot's bound so falls linearly from its load to 0 N at lift-off,
    and the leaving leg's share of the swing top-up is 1 - s (1e-9 N)."""
    first = phases()[0]
    times = first.duration_s - RAMP_S + np.array([0.0, 0.3, 0.6, 0.9]) + 1e-12
    _, rows = _leaving_run(0.0, times)
    for t, (lower, upper, (side, share)) in zip(times, rows, strict=True):
        s = min(1.0, (first.duration_s - t) / RAMP_S)
        np.testing.assert_allclose(upper, s * np.maximum(foot(START_LOADS, RIGHT), FLOOR_N), atol=TOL_N)
        np.testing.assert_allclose(lower, s * FLOOR_N, atol=TOL_N)
        assert side == int(RIGHT) and share == pytest.approx(1.0 - s, abs=1e-9)


def test_with_a_heel_lead_the_leaving_heels_reach_zero_first_and_the_toes_may_carry_their_load():
    """Heel lead 0.5: at half the ramp the heel corners (back right, back left) are at 0 N
    and the toe corners bounded by half of (their start load + half the heels'); at lift-off all 0 N."""
    first = phases()[0]
    times = first.duration_s - RAMP_S + np.array([0.0, 0.5 * RAMP_S, RAMP_S])
    _, rows = _leaving_run(0.5, times)
    start = foot(START_LOADS, RIGHT)
    half_heels = 0.5 * (start[2] + start[3])
    np.testing.assert_allclose(rows[1][1][2:], 0.0, atol=TOL_N)
    np.testing.assert_allclose(rows[1][1][:2], 0.5 * (start[:2] + half_heels), atol=TOL_N)
    np.testing.assert_allclose(rows[2][1], 0.0, atol=TOL_N)


def test_without_loads_the_leaving_foot_ramps_from_the_weight_as_before():
    from compliant_walk.controller.forces.contact_schedule import leaving_top_up, ramp_buffer

    first, out = phases()[0], ramp_buffer()
    bounds = corner_bounds(first, first.duration_s - 0.5 * RAMP_S, WEIGHT_N, FLOOR_N, RAMP_S, out=out)
    assert_foot(bounds, RIGHT, 0.5, "no loads given")
    assert leaving_top_up(bounds) == (-1, 0.0)
