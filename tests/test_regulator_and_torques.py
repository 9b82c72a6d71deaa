"""(1b) and (1d) kernels against the paper's formulas written out in numpy here.

    f_P = m (rdd_d + Kp (r_d - r_C) + Kd (rd_d - (rd_C - v_S))) + m g e_z,   CoP = z_P f_xy / f_z

with the horizontal error clipped to its limit, f_zP clamped to [0.3, 2.5] m g, and v_S, z_P
the support's velocity and depth weighted by last cycle's corner loads; then the torques
tau = -J_s^T f - D qd plus the trunk moment shared by load, the swing top-up and the hip-yaw
hold. Tolerance: 1e-9 (N, m or N m).
"""

from __future__ import annotations

import numpy as np

from compliant_walk.controller.estimation.estimation import KinematicState
from compliant_walk.controller.static_gait.com_regulator import ComRegulator
from compliant_walk.controller.static_gait.com_trajectory import new_com_reference
from compliant_walk.controller.torques.joint_torques import cycle_torques, eq6_into, torque_gains, torque_record
from compliant_walk.robot.names import LEG

TOL = 1e-9
GRAVITY_M_S2 = 9.81


def _record(rows: np.ndarray) -> np.recarray:
    """The CoM reference whose rel, vel, acc and pos are the four rows of ``rows`` (4, 3)."""
    reference = new_com_reference()
    r = reference[0]
    r.rel, r.vel, r.acc, r.pos = rows
    return reference


def test_regulator_kernel_is_the_com_pd_with_feedforward_clipping_and_clamping():
    rng = np.random.default_rng(3)
    reg = ComRegulator(mass_kg=62.25, gravity_m_s2=GRAVITY_M_S2, kp=(40.0, 40.0, 100.0), kd=(12.0, 12.0, 20.0),
                       error_limit_m=0.05)
    for trial in range(200):
        reference = rng.normal(0.0, 0.05, (4, 3))
        com = reference[3] + rng.normal(0.0, 0.04 if trial % 2 else 0.2, 3)  # every other error beyond the limit
        com_vel, corners, corner_vel = rng.normal(0, 0.2, 3), rng.normal(0, 0.1, (8, 3)), rng.normal(0, 0.1, (8, 3))
        corners[:, 2] -= 0.76
        last_fz, supporting = rng.uniform(0.0, 200.0, 8), rng.random(8) < 0.7
        supporting[0] = True
        f_p, cop = np.zeros(3), np.empty(3)  # f_zP = 0: no low-pass state yet
        reg.ground_force(_record(reference), com, com_vel, corners, corner_vel, last_fz, supporting, f_p, cop)
        w = np.where(supporting, last_fz, 0.0)
        w = w / w.sum()
        error = reference[3] - com
        norm = np.hypot(*error[:2])
        if norm > 0.05:
            error[:2] *= 0.05 / norm
        vel_error = reference[1] - (com_vel - w @ corner_vel)
        weight = 62.25 * GRAVITY_M_S2
        expected = 62.25 * (reference[2] + np.array([40.0, 40.0, 100.0]) * error + np.array([12.0, 12.0, 20.0]) * vel_error)
        expected[2] = np.clip(expected[2] + weight, 0.3 * weight, 2.5 * weight)
        depth = w @ corners[:, 2] - com[2]
        np.testing.assert_allclose(f_p, expected, rtol=0, atol=TOL)
        np.testing.assert_allclose(cop, [depth * expected[0] / expected[2], depth * expected[1] / expected[2], depth],
                                   rtol=0, atol=TOL)


def test_regulator_low_pass_moves_a_fraction_dt_over_tau_plus_dt_toward_the_new_force():
    reg = ComRegulator(mass_kg=60.0, gravity_m_s2=GRAVITY_M_S2, kp=(40.0, 40.0, 100.0), kd=(12.0, 12.0, 20.0),
                       filter_s=0.018, period_s=0.002)
    reference, com = new_com_reference(), np.array([0.01, 0.0, 0.0])
    corners = np.zeros((8, 3))
    corners[:, 2] = -0.76
    previous = np.array([5.0, -3.0, 580.0])
    f_p, cop = previous.copy(), np.empty(3)
    reg.ground_force(reference, com, np.zeros(3), corners, np.zeros((8, 3)), np.ones(8), np.ones(8, bool), f_p, cop)
    raw = np.array([60.0 * 40.0 * -0.01, 0.0, 60.0 * GRAVITY_M_S2])
    np.testing.assert_allclose(f_p, previous + 0.1 * (raw - previous), rtol=0, atol=TOL)


def test_torque_kernels_are_eq6_plus_the_trunk_moment_swing_top_up_and_yaw_hold():
    rng = np.random.default_rng(4)
    nv, active = 18, np.array([1, 2, 3, 4, 5, 7, 8, 9, 10, 11])
    dof_adr = np.arange(6, 18)
    for swing in (-1, 0, 1):
        jac, forces = rng.normal(0, 0.3, (8, 3, nv)), rng.normal(0, 80.0, (8, 3))
        com_jac, q, qd = rng.normal(0, 0.3, (3, nv)), rng.normal(0, 0.3, 12), rng.normal(0, 1.0, 12)
        rpy, rate, fz = rng.normal(0, 0.05, 3), rng.normal(0, 0.2, 3), rng.uniform(10, 200, 8)
        supporting = np.ones(8, bool) if swing < 0 else np.repeat([swing == 1, swing == 0], 4)
        forces[:, 2] = fz
        full = np.full(12, np.nan)
        eq6_into(full, jac, forces, active, dof_adr, qd, 5.0)
        expected_eq6 = -(forces.reshape(-1) @ jac.reshape(-1, nv))[dof_adr[active]] - 5.0 * qd[active]
        np.testing.assert_allclose(full[active], expected_eq6, rtol=0, atol=TOL)
        assert np.all(np.delete(full, active) == 0.0)
        tau, gains = np.full(12, np.nan), torque_gains(300.0, 30.0, 200.0, 5.0)
        state = KinematicState(nv)
        state.trunk_rpy[:], state.trunk_rate[:], state.joint_pos[:], state.joint_vel[:] = rpy, rate, q, qd
        state.jacobians[:8], state.jacobians[8] = jac, com_jac
        layout = torque_record(active, dof_adr, nv, 5.0, False, 0.0, 0.0)
        cycle_torques(tau, layout, gains, state.record, state.jacobians, forces, supporting, swing, 37.0, 0.0)
        expected = np.zeros(12)
        expected[active] = expected_eq6
        moment = -300.0 * rpy[:2] - 30.0 * rate[:2]
        loads = np.array([fz[:4] @ supporting[:4], fz[4:] @ supporting[4:]])
        for side in (0, 1):
            expected[LEG * side + 1:LEG * side + 3] -= loads[side] / loads.sum() * moment
        if swing >= 0:
            legs = np.arange(LEG * swing + 1, LEG * swing + LEG)
            expected[legs] += 37.0 * com_jac[2, dof_adr[legs]]
        expected[[0, LEG]] -= 200.0 * q[[0, LEG]] + 5.0 * qd[[0, LEG]]
        np.testing.assert_allclose(tau, expected, rtol=0, atol=TOL)


def _state(com, corners, corner_vel) -> KinematicState:
    """An estimator state with these CoM, corners and corner velocities (the CoM at rest)."""
    state = KinematicState(1)
    state.com[:], state.corners[:], state.corner_vel[:] = com, corners, corner_vel
    return state


def test_support_velocity_low_pass_lags_a_step_in_the_supports_velocity_by_dt_over_tau_plus_dt():
    """With ``support_filter_s`` the D term sees the support's velocity low-passed: the first
    cycle takes it as measured, a step then moves it dt / (tau + dt) of the way per cycle
    (0.02 s and 2 ms: 1/11). Tolerance 1e-9 N."""
    reg = ComRegulator(mass_kg=60.0, gravity_m_s2=GRAVITY_M_S2, kp=(40.0, 40.0, 100.0), kd=(12.0, 12.0, 20.0),
                       support_filter_s=0.02, period_s=0.002)
    reference, com, corners = new_com_reference(), np.zeros(3), np.zeros((8, 3))
    corners[:, 2] = -0.76
    reference[0].pos = com

    def f_x(corner_vx: float) -> float:
        corner_vel = np.zeros((8, 3))
        corner_vel[:, 0] = corner_vx
        f_p, _ = reg.update(reference, _state(com, corners, corner_vel), np.ones(8, bool))
        return float(f_p[0])

    assert abs(f_x(0.0)) < TOL
    # the support moves at 0.1 m/s: the CoM's velocity relative to it is -0.1 m/s, D term +12 * 0.1 m/s^2
    assert abs(f_x(0.1) - 60.0 * 12.0 * 0.1 / 11.0) < TOL
    unfiltered = ComRegulator(mass_kg=60.0, gravity_m_s2=GRAVITY_M_S2, kp=(40.0, 40.0, 100.0), kd=(12.0, 12.0, 20.0))
    corner_vel = np.zeros((8, 3))
    corner_vel[:, 0] = 0.1
    f_p, _ = unfiltered.update(reference, _state(com, corners, corner_vel), np.ones(8, bool))
    assert abs(f_p[0] - 60.0 * 12.0 * 0.1) < TOL
