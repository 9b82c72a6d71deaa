"""The loop budget (controller/params/loop_budget.py): closed-form crossover and phase margin,
the largest PD scale within the margin, and the ideal actuator leaving every gain as given."""

from __future__ import annotations

import math

import numpy as np
import pytest

from compliant_walk.controller.blocks import build_blocks
from compliant_walk.controller.params.actuator_params import ActuatorParams
from compliant_walk.controller.params.config import GaitParams, default_config
from compliant_walk.controller.params.loop_budget import (
    LEAD_MAX_RAD,
    budget_pd,
    crossover_rad_s,
    damping_limit,
    loop_delay_s,
    phase_margin_rad,
    swing_budget,
)
from compliant_walk.controller.params.loop_inertias import free_inertias, inertia_block, stance_qpos
from compliant_walk.errors import ConfigError
from compliant_walk.robot import load_robot_model
from compliant_walk.robot.robot_names import TAEMU_NAMES

HYDRAULIC = {"actuator_bandwidth_hz": 20.0, "actuator_sensor_delay_s": 0.004, "actuator_torque_delay_s": 0.004}


@pytest.mark.parametrize(("inertia", "kp", "kd"), [(0.07, 200.0, 11.0), (0.6, 800.0, 50.0), (2.8, 400.0, 17.0),
                                                   (1.0, 0.0, 3.0), (1.0, 50.0, 0.0)])
def test_the_crossover_is_where_the_open_loop_gain_is_one(inertia, kp, kd):
    w = crossover_rad_s(inertia, kp, kd)
    assert abs(math.hypot(kp, kd * w) / (inertia * w * w) - 1.0) < 1e-12


def test_the_margin_is_the_pd_lead_less_the_delay_phase_at_crossover():
    inertia, kp, kd, delay = 0.6, 800.0, 50.0, 0.017
    w = crossover_rad_s(inertia, kp, kd)
    assert phase_margin_rad(inertia, kp, kd, delay) == pytest.approx(math.atan(kd * w / kp) - w * delay, abs=1e-12)
    assert phase_margin_rad(inertia, 0.0, 0.0, delay) == math.pi


@pytest.mark.parametrize(("inertia", "kp", "kd"), [(0.071, 200.0, 11.0), (0.616, 800.0, 50.0), (0.061, 60.0, 7.0)])
def test_a_damped_pd_is_scaled_to_keep_exactly_the_margin_and_its_lead(inertia, kp, kd):
    """Leads above 75 deg: the PD becomes (s^2 kp, s kd), s in (0, 1), with exactly the margin."""
    delay, margin = 0.017, math.radians(35.0)
    new_kp, new_kd = budget_pd(inertia, kp, kd, delay, margin)
    s = new_kd / kd
    assert 0.0 < s < 1.0 and new_kp == pytest.approx(s * s * kp, rel=1e-9)
    assert phase_margin_rad(inertia, new_kp, new_kd, delay) == pytest.approx(margin, abs=1e-9)


def test_a_stiff_pd_keeps_its_crossover_and_trades_stiffness_for_damping():
    """The static gait's hip (kp 400, kd 17 on 2.8 kg m^2) has 16 deg behind 17 ms: it keeps its
    crossover, with the lead the margin needs (35 deg + w T, below 75 deg)."""
    inertia, kp, kd, delay, margin = 2.8, 400.0, 17.0, 0.017, math.radians(35.0)
    w = crossover_rad_s(inertia, kp, kd)
    new_kp, new_kd = budget_pd(inertia, kp, kd, delay, margin)
    assert new_kp < kp and new_kd > kd
    assert crossover_rad_s(inertia, new_kp, new_kd) == pytest.approx(w, rel=1e-9)
    assert phase_margin_rad(inertia, new_kp, new_kd, delay) == pytest.approx(margin, abs=1e-9)
    assert math.atan2(new_kd * w, new_kp) < LEAD_MAX_RAD


def test_a_pd_with_the_margin_already_is_left_as_it_is():
    assert budget_pd(2.8, 800.0, 65.0, 0.017, math.radians(35.0)) == (800.0, 65.0)  # the dynamic hip: 39 deg
    assert budget_pd(0.07, 200.0, 11.0, 0.0, math.radians(35.0)) == (200.0, 11.0)   # no delay


def test_the_loop_delay_is_the_delays_the_lag_and_half_a_period():
    actuator = ActuatorParams(bandwidth_hz=20.0, sensor_delay_s=0.004, torque_delay_s=0.004)
    assert loop_delay_s(actuator, 0.002) == pytest.approx(0.008 + 1.0 / (2.0 * math.pi * 20.0) + 0.001, abs=1e-15)
    assert loop_delay_s(ActuatorParams(), 0.002) == 0.0
    assert ActuatorParams().ideal and not actuator.ideal


def test_a_pure_damping_loop_keeps_the_margin_at_its_limit():
    inertia, delay, margin = 0.071, 0.017, math.radians(35.0)
    d = damping_limit(inertia, delay, margin)
    assert math.pi / 2 - (d / inertia) * delay == pytest.approx(margin, abs=1e-12)
    assert damping_limit(inertia, 0.0, margin) == math.inf


def test_damping_below_eq6s_is_given_back_by_the_servo():
    """The ankle's budget allows less damping than eq. (6)'s D of 5: the servo's own kd is 0 and it
    gives back the rest; the joint's total damping is s (kd + D)."""
    b = swing_budget((800.0, 150.0), (60.0, 4.0), 5.0, np.array([2.8, 0.071]), 0.017, math.radians(35.0))
    assert b.scale[0] == 1.0 and b.kp[0] == 800.0 and b.kd[0] == 60.0 and b.relief[0] == 0.0
    assert b.kd[1] == 0.0 and b.relief[1] == pytest.approx(5.0 - b.scale[1] * 9.0, abs=1e-12)
    assert b.margin_rad[1] == pytest.approx(math.radians(35.0), abs=1e-9)


@pytest.mark.parametrize("mode", ["static", "dynamic"])
def test_the_ideal_actuator_leaves_the_swing_gains_and_eq6s_damping_as_given(mode):
    model = load_robot_model()
    gait = GaitParams(mode=mode, steps=2)
    blocks = build_blocks(model, TAEMU_NAMES, gait, default_config(mode), 0.002)
    cfg = default_config(mode)
    np.testing.assert_array_equal(blocks.swing.servo.kp, np.array(cfg.swing.kp))
    np.testing.assert_array_equal(blocks.swing.servo.kd, np.array(cfg.swing.kd))
    assert not blocks.swing.servo.relief.any() and not blocks.torques[0].relief.any()


def test_an_assumed_hydraulic_actuator_keeps_every_swing_loop_at_the_margin_and_relieves_the_ankles():
    """At 20 Hz with 4 + 4 ms: each swing joint's PD (its servo's kd plus what eq. (6) leaves of D)
    keeps at least the dynamic gait's margin (45 deg), within 1e-6 rad, at the inertia its loop sees on one foot with
    the trunk free (loop_inertias.free_inertias), or is unchanged; the light ankles are lowered
    most; eq. (6)'s D is given back on the ankles only, down to the damping limit of the foot's
    inertia; the trunk's PD keeps the margin on the stance hip's free inertia."""
    model = load_robot_model()
    cfg = default_config("dynamic").with_flat(**HYDRAULIC)
    blocks = build_blocks(model, TAEMU_NAMES, GaitParams(mode="dynamic", steps=2), cfg, 0.002)
    servo, relief = blocks.swing.servo, blocks.torques[0].relief
    delay, margin = loop_delay_s(cfg.actuator, 0.002), math.radians(cfg.actuator.phase_margin_deg)
    d = cfg.torques.joint_damping_nms_rad
    assert relief[[0, 1, 2, 3, 6, 7, 8, 9]].tolist() == [0.0] * 8 and (relief[[4, 5, 10, 11]] > 0.0).all()
    qpos = stance_qpos(model, TAEMU_NAMES, blocks.swing.ik, 0.25, cfg.com_plan.height_m)
    held = np.diag(inertia_block(model, model.jnt_dofadr[[model.joint(j).id for j in TAEMU_NAMES.joints]], qpos))
    free = free_inertias(model, TAEMU_NAMES, qpos, stance=1)
    for j in (4, 5):
        assert damping_limit(held[j], delay, margin) == pytest.approx(d - relief[j], abs=1e-9)
    scale = servo.kp / np.array(cfg.swing.kp)
    for j in range(5):
        damped = servo.kd[j] + servo.error_damping[j]  # the decoupled servo's (loop_design.py, 7.) ...
        assert servo.relief[j] == pytest.approx(d - relief[j + 1], abs=1e-12)  # ... all of D left given back
        if scale[j] < 1.0:
            assert phase_margin_rad(free[j + 1], servo.kp[j], damped, delay) == pytest.approx(margin, abs=1e-6)
    assert scale[3] < 0.2 and scale[4] < 0.4 and (scale < 1.0).all()
    trunk = blocks.strategy.trunk_gains[0]
    assert trunk.base_kp < cfg.torques.base_kp_nm_rad and trunk.base_kd < cfg.torques.base_kd_nms_rad
    assert phase_margin_rad(min(free[7], free[8]), trunk.base_kp, trunk.base_kd, delay) == pytest.approx(margin,
                                                                                                          abs=1e-6)


def test_a_margin_out_of_range_is_a_config_error_naming_the_flat_key():
    with pytest.raises(ConfigError, match="actuator_phase_margin_deg"):
        default_config("static").with_flat(actuator_phase_margin_deg=90.0)
