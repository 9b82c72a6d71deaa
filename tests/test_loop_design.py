"""The controller on an assumed slow actuator (controller/params/loop_design.py): the inertias its
loops are designed on, the swing's feedforward, the hip reaction and the DCM measured ahead."""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from compliant_walk.controller.blocks import build_blocks
from compliant_walk.controller.params.config import GaitParams, default_config
from compliant_walk.controller.params.loop_budget import crossover_rad_s
from compliant_walk.controller.params.loop_inertias import (
    coupled_mode,
    free_inertias,
    hip_reaction_map,
    inertia_block,
    joint_dofs,
    single_support_inverse_inertia,
    stance_qpos,
)
from compliant_walk.robot import load_robot_model
from compliant_walk.robot.robot_names import TAEMU_NAMES
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

HYDRAULIC = {"actuator_bandwidth_hz": 20.0, "actuator_sensor_delay_s": 0.004, "actuator_torque_delay_s": 0.004}


@pytest.fixture(scope="module")
def standing():
    model = load_robot_model()
    blocks = build_blocks(model, TAEMU_NAMES, GaitParams(mode="dynamic", steps=2), default_config("dynamic"), 0.002)
    return model, stance_qpos(model, TAEMU_NAMES, blocks.swing.ik, 0.25, 0.64)


def test_a_torque_on_the_one_foot_inverse_inertia_does_not_move_the_stance_foot(standing):
    """M_c^-1 maps any generalised force to accelerations that leave the stance foot still:
    J M_c^-1 = 0 within 1e-9 (and M_c^-1 is symmetric)."""
    model, qpos = standing
    minv = single_support_inverse_inertia(model, TAEMU_NAMES, qpos, stance=1)
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_forward(model, data)
    jac_p, jac_r = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    mujoco.mj_jacBody(model, data, jac_p, jac_r, model.body(TAEMU_NAMES.foot_bodies[1]).id)
    assert np.abs(np.vstack((jac_p, jac_r)) @ minv).max() < 1e-9
    np.testing.assert_allclose(minv, minv.T, atol=1e-9)


def test_a_swing_joint_with_the_trunk_free_is_lighter_than_with_the_trunk_held(standing):
    """On one foot, the swing hip's torque turns the trunk too: its free inertia is below the held
    one (TaeMu's swing hip pitch 0.50 against 1.68 kg m^2, within 0.01), the ankles' about equal."""
    model, qpos = standing
    free = free_inertias(model, TAEMU_NAMES, qpos, stance=1)
    held = np.diag(inertia_block(model, joint_dofs(model, TAEMU_NAMES), qpos))
    assert (free[1:6] <= held[1:6] + 1e-12).all()
    assert free[2] == pytest.approx(0.50, abs=0.01) and held[2] == pytest.approx(1.68, abs=0.01)
    np.testing.assert_allclose(free[4:6], held[4:6], rtol=0.1)


def test_a_diagonal_inverse_inertia_has_no_coupled_mode_above_its_joints():
    """Uncoupled joints at their own crossovers: every mode's loop gain is 1 (within 1e-12)."""
    inverse = np.diag([2.0, 3.0, 15.0])
    kp, kd = np.array([400.0, 300.0, 60.0]), np.array([40.0, 30.0, 6.0])
    w = np.array([crossover_rad_s(1.0 / inverse[j, j], kp[j], kd[j]) for j in range(3)])
    value, _ = coupled_mode(inverse, np.hypot(kp, w * kd), w)
    assert value == pytest.approx(1.0, abs=1e-12)


def _design(standing, **flat):
    model, _ = standing
    cfg = default_config("dynamic").with_flat(**HYDRAULIC, **flat)
    return build_blocks(model, TAEMU_NAMES, GaitParams(mode="dynamic", steps=2), cfg, 0.002).swing.servo


def test_the_swing_hip_pitch_and_knee_budgeted_alone_share_a_mode_crossing_over_higher(standing):
    """Budgeted joint by joint on the hydraulic actuator, the swing leg's strongest mode (the hip pitch
    and knee against each other, each at least 0.5 of the eigenvector) has over 1.3 x its joints' loop
    gain; with ``coupled_budget`` it is brought within 1.05 (1.02 in the design, whose eq. (6) relief on the
    light ankles this test leaves out) and the hip pitch and knee are softer (at a 35 deg margin)."""
    model, qpos = standing
    dofs = joint_dofs(model, TAEMU_NAMES)[1:6]
    inverse = single_support_inverse_inertia(model, TAEMU_NAMES, qpos, stance=1)[np.ix_(dofs, dofs)]
    alone = _design(standing, actuator_decoupled_servo=False, actuator_phase_margin_deg=35.0)
    coupled = _design(standing, actuator_coupled_budget=True, actuator_decoupled_servo=False,
                      actuator_phase_margin_deg=35.0)
    damping = default_config("dynamic").torques.joint_damping_nms_rad

    def mode(servo, w=None):
        total = servo.kd + damping - servo.relief
        if w is None:
            w = np.array([crossover_rad_s(1.0 / inverse[j, j], servo.kp[j], total[j]) for j in range(5)])
        return coupled_mode(inverse, np.hypot(servo.kp, w * total), w), w

    (value, vector), w = mode(alone)
    assert value > 1.3 and abs(vector[1]) > 0.5 and abs(vector[2]) > 0.5
    (value, _), _ = mode(coupled, w)
    assert value <= 1.05
    assert coupled.kp[1] < alone.kp[1] and coupled.kp[2] < alone.kp[2]


def test_the_decoupled_servo_moves_each_swing_joint_by_its_own_pd_over_its_own_inertia(standing):
    """On one foot the leg's accelerations are ``W tau`` (W its free inverse inertia); the decoupled
    servo's map C makes them ``W C p = diag(W_jj) p`` (within 1e-9): each joint accelerates by its own
    PD over its budgeted inertia ``1 / W_jj``, so every coupled mode's loop gain is 1 (within 1e-9),
    the hip pitch and knee's anti-phase mode, over 1.3 joint by joint, included. Eq. (6)'s D left on
    the joints is all given back outside the map and damps the rate error inside it."""
    model, qpos = standing
    dofs = joint_dofs(model, TAEMU_NAMES)[1:6]
    inverse = single_support_inverse_inertia(model, TAEMU_NAMES, qpos, stance=1)[np.ix_(dofs, dofs)]
    servo, alone = _design(standing), _design(standing, actuator_decoupled_servo=False)
    np.testing.assert_allclose(inverse @ servo.coupling, np.diag(np.diag(inverse)), atol=1e-9)
    total = servo.kd + servo.error_damping  # each joint's damping as budgeted [N m s/rad]
    np.testing.assert_allclose(total, alone.kd + servo.relief - alone.relief, atol=1e-9)
    w = np.array([crossover_rad_s(1.0 / inverse[j, j], servo.kp[j], total[j]) for j in range(5)])
    gains = np.hypot(servo.kp, w * total)
    loop = (inverse @ servo.coupling) * (gains / w ** 2)[None, :]  # each joint's loop gain at its crossover
    np.testing.assert_allclose(np.linalg.eigvals(loop).real, 1.0, atol=1e-9)
    assert np.allclose(servo.ref_damping, 0.0) and np.allclose(servo.relief, servo.error_damping + alone.relief)


def test_the_stance_hip_cancels_a_swing_hips_moment_on_the_trunk_of_mirrored_legs(standing):
    """TaeMu's hip roll axes are the same on both legs and the pitch axes nearly (each turned by
    its hip roll in the standing pose): the map is -I, the roll exactly, the pitch within 0.01."""
    model, qpos = standing
    reaction = hip_reaction_map(model, TAEMU_NAMES, qpos)
    for swing in (0, 1):
        assert reaction[swing][0, 0] == pytest.approx(-1.0, abs=1e-12)
        np.testing.assert_allclose(reaction[swing], -np.eye(2), atol=0.01)


def test_the_ideal_actuator_builds_no_feedforward_and_keeps_the_trunk_and_dcm_law_as_given():
    blocks = build_blocks(load_robot_model(), TAEMU_NAMES, GaitParams(mode="dynamic", steps=2),
                          default_config("dynamic"), 0.002)
    cfg = default_config("dynamic")
    law = blocks.strategy.dcm.regulator.law[0]
    assert not blocks.swing.servo.feeds_forward and law.ahead == 0.0 and law.alpha < 1.0
    trunk = blocks.strategy.trunk_gains[0]
    assert (trunk.base_kp, trunk.base_kd) == (cfg.torques.base_kp_nm_rad, cfg.torques.base_kd_nms_rad)


def test_a_told_actuator_measures_the_dcm_a_loop_delay_ahead_and_drops_the_force_filter():
    """exp(omega T) - 1 with T = 17 ms (20 Hz + 4 + 4 ms, half a 2 ms period) and omega = sqrt(g / 0.64)."""
    cfg = default_config("dynamic").with_flat(**HYDRAULIC)
    blocks = build_blocks(load_robot_model(), TAEMU_NAMES, GaitParams(mode="dynamic", steps=2), cfg, 0.002)
    law = blocks.strategy.dcm.regulator.law[0]
    delay = 0.004 + 0.004 + 1.0 / (2.0 * math.pi * 20.0) + 0.001
    assert law.ahead == pytest.approx(math.expm1(math.sqrt(9.81 / 0.64) * delay), rel=1e-3) and law.alpha == 1.0
    assert blocks.swing.servo.feeds_forward


def _first_swing_tracking(flat):
    """The largest joint error [rad] of the first swing's five joints, from 0.1 s after lift-off to
    0.1 s before its planned end, of the dynamic gait on the ideal plant with ``flat`` keys."""
    base = load_scenario("dynamic").with_steps(1)
    scenario = dataclasses.replace(base, controller=base.controller.with_flat(**flat))
    errors = []

    def hook(controller):
        def observe(reading, tau):
            swing = controller.blocks.swing
            if swing.trajectory is not None and 0.9 < reading.time_s < 1.3:
                b = swing._record[0]
                leg = slice(6 * (1 - int(b.stance)) + 1, 6 * (1 - int(b.stance)) + 6)
                errors.append(np.abs(b.q_des - reading.joint_pos_rad[leg]).max())
        controller.add_observer(observe)

    result = simulate(scenario, on_controller=hook)
    assert not result.fell and errors
    return max(errors)


def test_the_feedforward_carries_the_planned_swing_so_the_pd_only_corrects():
    """Told an actuator too fast to lower any gain much (1000 Hz, no delays: the budget keeps the
    swing's PD within 3 %), the feedforward alone is what changes: the first swing's largest joint
    error falls from about 0.06 rad to below a third of it."""
    without = _first_swing_tracking({})
    with_feedforward = _first_swing_tracking({"actuator_bandwidth_hz": 1000.0})
    assert without > 0.04 and with_feedforward < without / 3.0, (without, with_feedforward)
