"""The measured DCM's support velocity (controller/dcm/support_velocity.py): the loaded corners
that stand still weigh, a loaded corner that moves apart from them drops out."""

from __future__ import annotations

import numpy as np
import pytest

from compliant_walk.controller.dcm.support_velocity import MIN_AGREEING_SHARE, standing_support_motion
from compliant_walk.controller.static_gait.com_regulator import support_motion

RNG = np.random.default_rng(3)
STILL = np.array([-0.5, 0.1, 0.0])  # the ground's velocity in G: minus the trunk's [m/s]
TOL = 0.3  # [m/s], the dynamic gait's default


def _corners(still_velocity=STILL, moving=(), moving_velocity=(3.0, -1.0, 0.0)):
    corners = RNG.normal(size=(8, 3)) * 0.1
    corner_vel = np.tile(still_velocity, (8, 1))
    for k in moving:
        corner_vel[k] = moving_velocity
    return corners, corner_vel


def _run(corners, corner_vel, loads, supporting, previous, tol):
    out = np.zeros(3)
    height = standing_support_motion(corners, corner_vel, loads, supporting, previous, tol, out)
    return out, height


def test_tolerance_zero_is_the_load_weighted_mean_of_the_static_gait():
    corners, corner_vel = _corners(moving=(2, 3))
    corner_vel += RNG.normal(size=(8, 3))
    loads = RNG.uniform(0.0, 300.0, 8)
    supporting = np.array([True] * 6 + [False] * 2)
    expected = np.zeros(3)
    expected_height = support_motion(corners, corner_vel, loads, supporting, expected)
    out, height = _run(corners, corner_vel, loads, supporting, STILL.copy(), 0.0)
    np.testing.assert_array_equal(out, expected)  # bit for bit: the old law with the option off
    assert height == expected_height


def weight(distance_m_s: float) -> float:
    """A corner's agreement at ``distance_m_s`` from the support's velocity (the module's law)."""
    return 1.0 / (1.0 + (distance_m_s / TOL) ** 4)


def test_a_loaded_corner_sliding_at_3_m_s_moves_the_support_velocity_by_under_1_mm_s():
    corners, corner_vel = _corners(moving=(1,))
    loads = np.full(8, 100.0)  # the sliding corner carries as much as each still one
    supporting = np.ones(8, dtype=bool)
    previous = STILL.copy()
    out, _ = _run(corners, corner_vel, loads, supporting, previous, TOL)
    loads_alone = np.zeros(3)
    support_motion(corners, corner_vel, loads, supporting, loads_alone)
    assert np.linalg.norm(loads_alone - STILL) > 0.3  # the loads alone take an eighth of its slide
    assert np.linalg.norm(out - STILL) < 0.001  # its weight is 1 / (1 + (3.67 / 0.3)^4) of a still corner's
    np.testing.assert_array_equal(previous, out)  # kept for the next cycle


def test_a_landed_foot_still_sliding_does_not_count_until_it_stands():
    corners, corner_vel = _corners(moving=(0, 1, 2, 3), moving_velocity=(-4.0, -1.0, 0.0))
    loads = np.array([200.0, 200.0, 200.0, 200.0, 60.0, 60.0, 60.0, 60.0])  # most load on the landed foot
    supporting = np.ones(8, dtype=bool)
    out, _ = _run(corners, corner_vel, loads, supporting, STILL.copy(), TOL)
    # the landed foot's weight is 800 / (1 + (3.67 / 0.3)^4) = 0.04 N against the still foot's 240 N
    assert np.linalg.norm(out - STILL) < 0.001  # the loads alone: 2.8 m/s off
    assert MIN_AGREEING_SHARE < 240.0 / 1040.0
    corner_vel[:4] = STILL + 0.02  # landed and standing: it counts again
    out, _ = _run(corners, corner_vel, loads, supporting, out.copy(), TOL)
    np.testing.assert_allclose(out, STILL + 0.02 * 800.0 / 1040.0, atol=1e-4)  # its weights 0.99998 of its loads


def test_a_heel_swinging_at_0_6_m_s_keeps_a_seventeenth_of_its_weight_and_a_vertical_motion_all_of_it():
    corners, corner_vel = _corners(moving=(2, 3), moving_velocity=STILL + np.array([0.0, 0.6, 0.0]))
    loads = np.array([100.0, 100.0, 300.0, 300.0, 0, 0, 0, 0])  # the airborne heel commanded most of the load
    supporting = np.array([True] * 4 + [False] * 4)
    out, _ = _run(corners, corner_vel, loads, supporting, STILL.copy(), TOL)
    heel = 600.0 * weight(0.6)
    np.testing.assert_allclose(out, STILL + np.array([0.0, 0.6, 0.0]) * heel / (200.0 + heel), atol=1e-12)
    assert weight(0.6) == pytest.approx(1.0 / 17.0)
    corner_vel[2:4] = STILL + np.array([0.0, 0.0, 0.6])  # the same speed up and down (a board): weighed as still
    out, _ = _run(corners, corner_vel, loads, supporting, STILL.copy(), TOL)
    np.testing.assert_allclose(out, STILL + np.array([0.0, 0.0, 0.6]) * 600.0 / 800.0, atol=1e-12)


@pytest.mark.parametrize("tolerance_m_s", [TOL, 0.0])
def test_in_the_first_cycle_the_loads_alone_weigh(tolerance_m_s):
    corners, corner_vel = _corners(moving=(0, 1))
    loads = RNG.uniform(10.0, 300.0, 8)
    supporting = np.ones(8, dtype=bool)
    expected = np.zeros(3)
    support_motion(corners, corner_vel, loads, supporting, expected)
    previous = np.full(3, np.nan)  # no support velocity yet
    out, _ = _run(corners, corner_vel, loads, supporting, previous, tolerance_m_s)
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(previous, out)
