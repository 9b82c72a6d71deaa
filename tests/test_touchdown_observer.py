"""Touchdown without sole sensors: the swing leg's momentum observer (controller/swing/).

The swing leg is driven through a known motion on the controller's own model, the trunk
held still: for each 2 ms cycle the joint angles, velocities and accelerations are known
in closed form, and the "measured" joint torques are what the leg's rigid-body dynamics
need for that motion (MuJoCo's mass matrix, bias and passive forces on the controller's
model), minus J_sole^T f when the ground pushes on the sole centre with a known force f.
The swing leg sees only SensorReadings built from them, as in the closed loop.

Claims (requirements) and what was measured:
* with the leg moving at touchdown speed (up to 1.5 rad/s in the hip pitch and knee, as
  the shipped level gait's swing leg in its last 50 ms before touchdown: 1.5 rad/s knee,
  0.9 rad/s hip pitch), a 150 N vertical ground force (with 25 N and -15 N of friction) is
  detected as touchdown within 20 ms (10 cycles) of its onset, and never before it;
  measured 10-12 ms at four points of the motion's cycle (the observer's 100/s bandwidth
  and its 10 ms low-pass);
* from 60 ms after the onset the estimated vertical force is within 20 % (30 N) of the
  applied 150 N, so it stays above twice the 60 N threshold, and the horizontal force
  within 10 N; measured 10-19 N and 3.4 N (the observer neglects the Coriolis terms,
  whose error grows with the square of the joint speeds);
* in free swing, no force and the leg moving fast (up to 3.8 rad/s in every joint at once,
  faster than the level gait's swing peak of 3.1 rad/s at the knee), no touchdown is
  found over the armed half of the swing. (Detection is not asserted on the fast leg: the
  threshold rises with the observer's free-swing spread, and a force there was found
  after 14-94 ms.)
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from compliant_walk.controller.estimation.estimation import KinematicEstimator
from compliant_walk.controller.interface.types import SensorReading
from compliant_walk.controller.params.config import ControllerConfig
from compliant_walk.controller.planning.gait_sequencer import LEFT, RIGHT
from compliant_walk.controller.swing.swing_leg import SwingLeg
from compliant_walk.robot import load_robot_model, names, require_id
from compliant_walk.sim.standing_pose import standing_pose

PERIOD_S = 0.002
SWING_S = 1.0           # the swing's duration; the observer is armed over its second half
ARMED_FROM_S = 0.5
RIGHT_ACTIVE = slice(7, 12)  # right hip roll .. ankle roll in names.JOINTS
AMPLITUDE_RAD = np.array([0.05, 0.30, 0.30, 0.25, 0.05])  # fast: up to 3.8 rad/s at 2 Hz
FREQUENCY_HZ = 2.0
FAST, TOUCHDOWN_SPEED = 1.0, 0.4      # scales of the amplitudes: peaks 3.8 and 1.5 rad/s
PHASES_RAD = (0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi)  # where in its cycle the motion starts
PHASE_IDS = ("from-0deg", "from-90deg", "from-180deg", "from-270deg")
CONTACT_FORCE_N = np.array([25.0, -15.0, 150.0])
CONTACT_AT_S = 0.7
DETECT_WITHIN_S = 0.020
CONVERGED_AFTER_S = 0.060
VERTICAL_TOL_N, HORIZONTAL_TOL_N = 0.20 * 150.0, 10.0


class LegBench:
    """The controller's model with the trunk held at the origin, the right leg moving."""

    def __init__(self, scale: float = FAST, phase_rad: float = 0.0) -> None:
        self.amplitude_rad, self.phase_rad = scale * AMPLITUDE_RAD, phase_rad
        self.model = load_robot_model()
        self.data = mujoco.MjData(self.model)
        self.q0, _, _ = standing_pose(self.model, 0.30, 0.76)
        obj = mujoco.mjtObj
        joints = [require_id(self.model, obj.mjOBJ_JOINT, j) for j in names.JOINTS]
        self.qpos_adr = np.array([self.model.jnt_qposadr[j] for j in joints])
        self.dof_adr = np.array([self.model.jnt_dofadr[j] for j in joints])
        self.sole = require_id(self.model, obj.mjOBJ_SITE, names.SOLE_CENTRE_SITES["right"])
        self.inertial = np.zeros(self.model.nv)
        self.jac = np.zeros((3, self.model.nv))

    def motion(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(12,) joint angles [rad], velocities [rad/s], accelerations [rad/s^2] at ``t``."""
        w, a, at = 2.0 * math.pi * FREQUENCY_HZ, self.amplitude_rad, 2.0 * math.pi * FREQUENCY_HZ * t + self.phase_rad
        q, qd, qdd = self.q0.copy(), np.zeros(12), np.zeros(12)
        q[RIGHT_ACTIVE] += a * math.sin(at)
        qd[RIGHT_ACTIVE] = a * w * math.cos(at)
        qdd[RIGHT_ACTIVE] = -a * w * w * math.sin(at)
        return q, qd, qdd

    def reading(self, t: float, sole_force_n: np.ndarray) -> SensorReading:
        """The sensors at ``t``: the torques the motion needs with ``sole_force_n`` on the sole."""
        m, d = self.model, self.data
        q, qd, qdd = self.motion(t)
        d.qpos[:] = 0.0
        d.qpos[3] = 1.0                        # trunk upright at the origin, held still
        d.qpos[self.qpos_adr] = q
        d.qvel[:] = 0.0
        d.qvel[self.dof_adr] = qd
        mujoco.mj_forward(m, d)
        qacc = np.zeros(m.nv)
        qacc[self.dof_adr] = qdd
        mujoco.mj_mulM(m, d, self.inertial, qacc)
        mujoco.mj_jacSite(m, d, self.jac, None, self.sole)
        generalised = self.inertial + d.qfrc_bias - d.qfrc_passive - self.jac.T @ sole_force_n
        tau = generalised[self.dof_adr]
        tau[:6] = 0.0                          # the stance leg's torques are not the observer's
        return SensorReading(time_s=t, joint_pos_rad=q, joint_vel_rad_s=qd, joint_torque_nm=tau,
                             imu_quat_wxyz=np.array([1.0, 0.0, 0.0, 0.0]), imu_gyro_rad_s=np.zeros(3))


def run_swing(force_from_s: float | None, scale: float, phase_rad: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Drive one swing of the right leg; return times [s], touchdown flags and force estimates [N]."""
    bench, config = LegBench(scale, phase_rad), ControllerConfig()
    estimator = KinematicEstimator(bench.model)
    weight_n = estimator.total_mass_kg * float(np.linalg.norm(bench.model.opt.gravity))
    swing = SwingLeg(bench.model, config, 0.2, PERIOD_S, estimator.dof_adr)
    state = estimator.update(bench.reading(0.0, np.zeros(3)))
    swing.start(0.0, RIGHT, LEFT, np.array([0.2, -0.3, 0.0]), state, SWING_S, estimator.foot_rotation(RIGHT))
    times, found, estimates = [], [], []
    for k in range(1, int(round(SWING_S / PERIOD_S))):  # every cycle of the swing, as in the controller
        t = k * PERIOD_S
        force = CONTACT_FORCE_N if force_from_s is not None and t >= force_from_s - 1e-12 else np.zeros(3)
        reading = bench.reading(t, force)
        state = estimator.update(reading)
        dofs = swing.observed_dofs(t)  # as the controller calls it
        found.append(swing.touchdown(state, reading, None if dofs is None else estimator.momentum(dofs), weight_n))
        times.append(t)
        estimates.append(np.array(swing.force_estimate, copy=True))
    armed = np.array(times) >= ARMED_FROM_S - 1e-12  # the observer may end the swing from here
    return np.array(times)[armed], np.array(found)[armed], np.array(estimates)[armed]


def peak_speed(scale: float) -> float:
    bench = LegBench(scale)
    return max(np.abs(bench.motion(t)[1][RIGHT_ACTIVE]).max() for t in np.arange(ARMED_FROM_S, SWING_S, PERIOD_S))


def test_the_bench_leg_moves_fast_or_at_touchdown_speed():
    """Guard on the cases below: fast is faster than the shipped gait's swing peak (3.1 rad/s),
    touchdown speed as fast as its swing leg just before touchdown (1.5 rad/s)."""
    assert peak_speed(FAST) >= 3.7 and 1.45 <= peak_speed(TOUCHDOWN_SPEED) <= 1.55


@pytest.mark.parametrize("phase_rad", PHASES_RAD, ids=PHASE_IDS)
def test_observer_detects_a_known_sole_force_within_20_ms(phase_rad):
    times, found, _ = run_swing(CONTACT_AT_S, TOUCHDOWN_SPEED, phase_rad)
    assert not found[times < CONTACT_AT_S - 1e-12].any(), "touchdown found before the ground force began"
    assert found.any(), "the ground force was never found"
    delay = times[np.argmax(found)] - CONTACT_AT_S
    assert delay <= DETECT_WITHIN_S, f"touchdown found {delay * 1e3:.0f} ms after the force's onset (limit 20 ms)"


@pytest.mark.parametrize("phase_rad", PHASES_RAD, ids=PHASE_IDS)
def test_at_touchdown_speed_the_force_estimate_is_within_20_percent_after_60_ms(phase_rad):
    times, _, estimates = run_swing(CONTACT_AT_S, TOUCHDOWN_SPEED, phase_rad)
    settled = times >= CONTACT_AT_S + CONVERGED_AFTER_S
    error = np.abs(estimates[settled] - CONTACT_FORCE_N).max(axis=0)
    assert error[2] <= VERTICAL_TOL_N, f"vertical force estimate off by {error[2]:.1f} N after 60 ms (limit 30 N)"
    assert np.all(error[:2] <= HORIZONTAL_TOL_N), f"horizontal estimate off by {np.round(error[:2], 1)} N (limit 10 N)"


@pytest.mark.parametrize("phase_rad", PHASES_RAD, ids=PHASE_IDS)
def test_observer_finds_no_touchdown_in_free_swing_with_the_leg_moving_fast(phase_rad):
    times, found, estimates = run_swing(None, FAST, phase_rad)
    threshold = ControllerConfig().touchdown.force_n
    assert not found.any(), f"touchdown found in free swing at t = {times[np.argmax(found)]:.3f} s"
    assert estimates[:, 2].max() < threshold, f"free swing: estimated vertical force reached {estimates[:, 2].max():.1f} N"


def test_the_observer_refuses_arrays_its_kernel_would_read_out_of_bounds_in_every_swing():
    """The observer's kernel reads by index without bounds checks, so each swing's first update
    checks what it is handed (in full once per leg, dofs and shapes): a dof column beyond the
    Jacobians, a wrong dtype or a short momentum raise ValueError, also after a good swing of
    the same leg."""
    from compliant_walk.controller.swing.contact_estimation import SwingContactObserver

    observer = SwingContactObserver(100.0, 0.002)
    jac, good = np.zeros((9, 3, 18)), np.arange(7, 12, dtype=np.int64)
    for _ in range(2):  # the second swing's first update skips the full check of the same arguments
        observer.reset()
        observer.update(np.zeros(5), np.zeros(5), jac, LEFT, good, 900.0)
    for dofs, momentum in ((np.arange(14, 19, dtype=np.int64), np.zeros(5)), (good.astype(np.int32), np.zeros(5)),
                           (good, np.zeros(4))):
        observer.reset()
        with pytest.raises(ValueError):
            observer.update(momentum, np.zeros(5), jac, LEFT, dofs, 900.0)
