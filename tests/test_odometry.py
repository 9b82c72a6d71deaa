"""Leg odometry (controller/estimation/odometry.py): the robot's CoM in the walk's start frame O from
joint angles, the IMU and the controller's own load split, against the truth.

Tolerances: the kernel's bookkeeping is exact to 1e-12 m; on level ground the estimate
stays within 1 cm of the true CoM over four 0.2 m steps (measured: 2-5 mm).
"""

from __future__ import annotations

import numpy as np

from compliant_walk.analysis.odometry import odometry_error
from compliant_walk.controller.estimation.odometry import LegOdometry
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

EXACT_M = 1e-12
LEVEL_TOL_M = 0.01
BOTH, LEFT_ONLY = np.ones(8, dtype=bool), np.repeat([True, False], 4)


def _soles(trunk_in_world: np.ndarray, feet_in_world: np.ndarray) -> np.ndarray:
    """Sole centres in G (the trunk at G's origin, axes of W) for feet and trunk in W."""
    return feet_in_world - trunk_in_world


def test_the_start_frame_is_the_midpoint_of_the_soles_and_a_trunk_moving_over_planted_feet_is_followed():
    feet = np.array([[0.3, 0.15, 0.0], [0.3, -0.15, 0.0]])  # in W
    odo = LegOdometry()
    trunk = np.array([0.3, 0.0, 0.8])
    com_in_g = np.array([0.01, 0.0, -0.05])
    odo.update(_soles(trunk, feet), com_in_g, np.full(8, 75.0), BOTH)
    np.testing.assert_allclose(odo.feet, [[0.0, 0.15, 0.0], [0.0, -0.15, 0.0]], atol=EXACT_M)
    np.testing.assert_allclose(odo.com, [0.01, 0.0, 0.75], atol=EXACT_M)
    trunk2 = trunk + np.array([0.05, -0.02, 0.01])  # the trunk moves, the feet stay
    odo.update(_soles(trunk2, feet), com_in_g, np.r_[np.full(4, 100.0), np.full(4, 50.0)], BOTH)
    np.testing.assert_allclose(odo.com, [0.06, -0.02, 0.76], atol=EXACT_M)
    np.testing.assert_allclose(odo.feet, [[0.0, 0.15, 0.0], [0.0, -0.15, 0.0]], atol=EXACT_M)


def test_the_swing_foot_follows_the_kinematics_and_lands_where_they_put_it():
    feet = np.array([[0.0, 0.15, 0.0], [0.0, -0.15, 0.0]])
    trunk = np.array([0.0, 0.1, 0.8])
    odo = LegOdometry()
    odo.update(_soles(trunk, feet), np.zeros(3), np.full(8, 75.0), BOTH)
    swing = feet.copy()
    swing[1] = [0.2, -0.15, 0.05]  # the right foot in the air, 0.2 m ahead
    odo.update(_soles(trunk, swing), np.zeros(3), np.r_[np.full(4, 150.0), np.zeros(4)], LEFT_ONLY)
    np.testing.assert_allclose(odo.feet[1], [0.2, -0.15, 0.05], atol=EXACT_M)
    landed = swing.copy()
    landed[1, 2] = 0.0  # down to the ground, still unloaded
    odo.update(_soles(trunk, landed), np.zeros(3), np.r_[np.full(4, 150.0), np.zeros(4)], LEFT_ONLY)
    trunk2 = trunk + np.array([0.1, -0.1, 0.0])  # the CoM moves onto it: the left foot's load falls
    odo.update(_soles(trunk2, landed), np.zeros(3), np.r_[np.full(4, 20.0), np.full(4, 130.0)], BOTH)
    np.testing.assert_allclose(odo.com, [0.1, 0.0, 0.8], atol=EXACT_M)
    np.testing.assert_allclose(odo.feet[1], [0.2, -0.15, 0.0], atol=EXACT_M)


def test_on_level_ground_the_odometry_stays_within_1_cm_of_the_true_com_over_four_steps():
    result = simulate(load_scenario("level").with_steps(4))
    assert not result.fell and result.steps_completed == 4
    err = odometry_error(result.log)
    travelled = result.log["com_true_world"][-1, 0] - result.log["com_true_world"][0, 0]
    assert travelled > 0.7, f"the walk must cover about 0.8 m (it covered {travelled:.3f} m)"
    assert err[0] < 1e-3, f"O starts at the soles' midpoint: first-row error {err[0] * 1e3:.2f} mm"
    assert err.max() < LEVEL_TOL_M, f"odometry error reached {err.max() * 1e3:.1f} mm (limit 10 mm)"


def test_what_a_lightly_loaded_foot_slides_is_not_handed_on_when_the_load_moves_onto_it():
    """The right foot carries 10 % and slides 1 cm forward over 10 cycles (the trunk stays);
    then the load moves onto it. The trunk estimate stays within 2 mm of where it is
    (taking the slipping foot's kinematics at face value would put it 9 mm off)."""
    feet = np.array([[0.0, 0.15, 0.0], [0.0, -0.15, 0.0]])
    trunk = np.array([0.0, 0.0, 0.8])
    odo = LegOdometry()
    light_right = np.r_[np.full(4, 135.0), np.full(4, 15.0)]
    odo.update(_soles(trunk, feet), np.zeros(3), light_right, BOTH)
    for k in range(1, 11):
        slid = feet.copy()
        slid[1, 0] = 0.001 * k
        odo.update(_soles(trunk, slid), np.zeros(3), light_right, BOTH)
    for k in range(1, 11):
        share = 0.1 + 0.08 * k
        odo.update(_soles(trunk, slid), np.zeros(3), np.r_[np.full(4, 150 * (1 - share)), np.full(4, 150 * share)],
                   BOTH)
    assert abs(odo.com[0] - 0.0) < 0.002, f"trunk estimate {odo.com[0] * 1e3:.2f} mm off (limit 2 mm)"
