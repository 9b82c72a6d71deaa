"""The IMU's tilt levelled at the start from the soles (controller/estimation/imu_levelling.py).

Unit cases feed the block soles' normals tilted by a known rotation; the closed-loop case
tilts the plant's IMU and compares the controller's trunk orientation with the simulator's."""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from compliant_walk.controller.estimation.imu_levelling import ImuLevelling, Levelling
from compliant_walk.controller.params.config import ControllerConfig
from compliant_walk.errors import ConfigError
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

PERIOD_S = 0.002
WINDOW_S = 0.2


def tilt_quat(roll_deg: float, pitch_deg: float) -> np.ndarray:
    """(w, x, y, z) of a rotation about G's x by roll, then about G's y by pitch."""
    qx, qy, q = np.zeros(4), np.zeros(4), np.zeros(4)
    mujoco.mju_axisAngle2Quat(qx, np.array([1.0, 0.0, 0.0]), math.radians(roll_deg))
    mujoco.mju_axisAngle2Quat(qy, np.array([0.0, 1.0, 0.0]), math.radians(pitch_deg))
    mujoco.mju_mulQuat(q, qy, qx)
    return q


def z_of(quat: np.ndarray) -> np.ndarray:
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, quat)
    return rot[2::3].copy()


def measured(levelling: ImuLevelling, left: np.ndarray, right: np.ndarray, until_s: float = WINDOW_S) -> None:
    """Run the block's two calls over ``until_s``, the soles' normals fixed."""
    for k in range(int(round(until_s / PERIOD_S)) + 1):
        t = k * PERIOD_S
        levelling.correct(np.array([1.0, 0.0, 0.0, 0.0]), t)
        levelling.observe(left, right, t)


def new_levelling(**kwargs) -> ImuLevelling:
    return ImuLevelling(window_s=WINDOW_S, min_deg=kwargs.pop("min_deg", 0.1), max_deg=kwargs.pop("max_deg", 3.0), **kwargs)


def test_a_1_deg_tilt_is_measured_from_the_soles_and_blended_in_over_the_next_window():
    tilt = tilt_quat(1.0, -0.7)
    normal = z_of(tilt)  # flat soles seen through the tilted IMU
    lev = new_levelling()
    measured(lev, normal, normal)
    assert lev.state is Levelling.BLENDING
    expected = math.degrees(math.acos(normal[2]))
    assert lev.correction_deg == pytest.approx(expected, abs=1e-9)
    halfway, full = tilt.copy(), tilt.copy()
    lev.correct(halfway, 1.5 * WINDOW_S)  # half the blend's cubic: half the angle
    residual_halfway = math.degrees(math.acos(min(1.0, z_of(halfway)[2])))
    assert residual_halfway == pytest.approx(0.5 * expected, abs=1e-6)
    lev.correct(full, 2.0 * WINDOW_S + PERIOD_S)
    assert lev.state is Levelling.LEVELLED
    np.testing.assert_allclose(z_of(full), [0.0, 0.0, 1.0], atol=1e-12)  # the soles now read level


@pytest.mark.parametrize("roll_deg, why", [(0.05, "under min_deg: a compliant floor's"),
                                           (5.0, "over max_deg: not the IMU's")])
def test_a_tilt_outside_the_range_is_left_as_it_reads(roll_deg, why):
    normal = z_of(tilt_quat(roll_deg, 0.0))
    lev = new_levelling()
    measured(lev, normal, normal)
    assert lev.state is Levelling.UNCHANGED, why
    assert lev.correction_deg == 0.0 and lev.measured_rad == pytest.approx(math.radians(roll_deg), abs=1e-9)
    quat = tilt_quat(roll_deg, 0.0)
    lev.correct(quat, 3 * WINDOW_S)
    np.testing.assert_array_equal(quat, tilt_quat(roll_deg, 0.0))


def test_soles_that_disagree_leave_the_imu_as_it_reads():
    """One sole 2 deg off the other (a foot not flat, or uneven ground): nothing is taken from them."""
    lev = new_levelling()
    measured(lev, z_of(tilt_quat(1.0, 0.0)), z_of(tilt_quat(-1.0, 0.0)))
    assert lev.state is Levelling.UNCHANGED and lev.correction_deg == 0.0


def test_levelling_off_never_corrects():
    normal = z_of(tilt_quat(1.0, 0.0))
    lev = new_levelling(enabled=False)
    measured(lev, normal, normal)
    assert lev.state is Levelling.UNCHANGED and lev.cycles == 0


def test_a_max_not_above_the_min_is_a_config_error_naming_the_key():
    with pytest.raises(ConfigError, match="level_max_deg"):
        ControllerConfig().with_flat(imu_level_min_deg=1.0, imu_level_max_deg=0.5)


def trunk_tilt_error_deg(bias_deg: tuple[float, float], level: bool) -> float:
    """The largest angle [deg] between the controller's trunk z axis and the simulator's over
    the last 0.3 s of a 0.8 s stand on both feet with the plant's IMU tilted by ``bias_deg``."""
    base = load_scenario("dynamic").with_steps(1)
    sc = dataclasses.replace(base, plant=dataclasses.replace(base.plant, imu_tilt_bias_deg=bias_deg),
                             sim=dataclasses.replace(base.sim, duration=0.8),
                             controller=base.controller.with_flat(imu_level_start=level))
    estimated, times = [], []

    def hook(controller):
        est = controller.estimator

        def observe(reading, torques):
            estimated.append(est.data.xmat[est.trunk_id][2::3].copy())
            times.append(reading.time_s)
        controller.add_observer(observe)

    result = simulate(sc, on_controller=hook)
    true_z = np.array([z_of(q) for q in np.asarray(result.log["base_quat"])])
    late = np.asarray(times) >= 0.5
    cosines = np.einsum("ij,ij->i", np.asarray(estimated)[late], true_z[: len(times)][late])
    return float(np.degrees(np.max(np.arccos(np.clip(cosines, -1.0, 1.0)))))


def test_the_levelled_trunk_orientation_matches_the_simulators_within_0_05_deg():
    """The sign of the correction, proven in simulation: the plant's IMU tilted by (1, -0.7) deg
    reads 1.2 deg off the true trunk; levelled at the start, within 0.05 deg (the soles' own
    tilt on the compliant floor and the estimate's rounding)."""
    assert trunk_tilt_error_deg((1.0, -0.7), level=False) > 1.1
    assert trunk_tilt_error_deg((1.0, -0.7), level=True) < 0.05


@pytest.mark.parametrize("com_y_m", [0.02, 0.025])
def test_a_dynamic_walk_that_falls_on_a_tilted_imu_walks_20_steps_levelled(com_y_m):
    """The IMU tilted 1 deg in roll and -1 deg in pitch, the trunk's CoM 2-2.5 cm to the left:
    read as it is, G's 1.4 deg tilt moves the estimated CoM 1.6 cm (0.64 m times the tilt) off
    the true one, on top of the offset, and the walk falls within its first 5 steps; levelled at
    the start it walks its 20 steps."""
    base = load_scenario("dynamic")
    plant = dataclasses.replace(base.plant, imu_tilt_bias_deg=(1.0, -1.0), com_offset=(0.0, com_y_m, 0.0))
    outcomes = {}
    for level in (False, True):
        result = simulate(dataclasses.replace(base, plant=plant, controller=base.controller.with_flat(imu_level_start=level)))
        assert result.error is None, result.error
        outcomes[level] = (result.fell, result.steps_completed)
    assert outcomes[False][0] and outcomes[False][1] <= 5, outcomes
    assert outcomes[True] == (False, base.gait.steps), outcomes


def test_a_2_9_deg_roll_starts_the_dynamic_walk_once_levelled():
    """Read as it is, 2.9 deg of roll puts the estimated DCM 3 cm aside, and the first double
    support's stop at rest (recovery_first_rest) would keep the robot standing before the
    levelling is in: the stop waits for it, and the walk goes its 20 steps; unlevelled, it does not."""
    base = load_scenario("dynamic")
    plant = dataclasses.replace(base.plant, imu_tilt_bias_deg=(2.9, 0.0))
    walks = {}
    for level in (True, False):
        result = simulate(dataclasses.replace(base, plant=plant, controller=base.controller.with_flat(imu_level_start=level)))
        assert result.error is None, result.error
        walks[level] = not result.fell and result.steps_completed == base.gait.steps
    assert walks == {True: True, False: False}


def test_each_soles_normal_comes_from_its_four_corners():
    """A 0.2 x 0.1 m sole with its toes 1 cm up, corners in CORNER_KINDS order: its normal leans
    back by atan(0.01 / 0.2); the levelling measures both feet's tilt from the 8 corners (to 1e-12)."""
    from compliant_walk.controller.estimation.imu_levelling import sole_normal

    sole = np.array([[0.1, 0.05, 0.01], [0.1, -0.05, 0.01], [-0.1, -0.05, 0.0], [-0.1, 0.05, 0.0]])
    tilt = math.atan2(0.01, 0.2)
    np.testing.assert_allclose(sole_normal(sole), [-math.sin(tilt), 0.0, math.cos(tilt)], atol=1e-12)
    lev = new_levelling()
    corners = np.vstack([sole + [0.0, 0.1, 0.0], sole + [0.0, -0.1, 0.0]])
    for k in range(int(round(WINDOW_S / PERIOD_S)) + 1):
        lev.correct(np.array([1.0, 0.0, 0.0, 0.0]), k * PERIOD_S)
        lev.observe_corners(corners, k * PERIOD_S)
    assert lev.state is Levelling.BLENDING and lev.measured_rad == pytest.approx(tilt, abs=1e-12)
