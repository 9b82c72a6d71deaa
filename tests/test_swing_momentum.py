"""The swing leg's centroidal angular momentum rate (controller/swing/swing_momentum.py) against
MuJoCo's own kinematics and momentum.

Tolerances:
* the chain's forward kinematics against mj_kinematics: 1e-12 m and 1e-12 per rotation entry
  (the same products in another order);
* the momentum rate against MuJoCo's whole-body angular momentum about the CoM (mj_subtreeVel)
  differenced over +-1e-5 s: 0.01 % of its size (the kernel's second differences over the 2 ms
  control period are O(h^2) on a joint motion of 5-20 rad/s^2; measured 0.001-0.002 %).
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from compliant_walk.controller.controller import CompliantWalkController
from compliant_walk.controller.interface.enums import DOUBLE
from compliant_walk.controller.swing.swing_momentum import MAX_BODIES, leg_pose, momentum_rate, new_chain
from compliant_walk.errors import ConfigError
from compliant_walk.robot import load_robot_model, names
from compliant_walk.robot.adapter import robot_names
from compliant_walk.robot.description import load_robot
from compliant_walk.robot.robot_names import TAEMU_NAMES
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate
from law_rerun import cop_is_free, rerun_law
from robot_data import has_robot_data

FK_TOL = 1e-12
RATE_REL_TOL = 1e-4
PERIOD_S = 0.002
FD_S = 1e-5


def _leg_qpos(model: mujoco.MjModel, side: int) -> np.ndarray:
    """The qpos addresses of leg ``side``'s joints, hip yaw first."""
    joints = TAEMU_NAMES.joints[names.LEG * side:names.LEG * side + names.LEG]
    return np.array([model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in joints])


def _posed(model, data, adr, q, qd=None):
    data.qpos[:] = model.qpos0
    data.qpos[:3] = (0.1, -0.2, 0.8)  # the trunk anywhere, unturned: its frame is the world's, moved
    data.qvel[:] = 0.0
    data.qpos[adr] = q
    if qd is not None:
        data.qvel[adr - 1] = qd  # a free joint first: qvel addresses are qpos addresses - 1 for the hinges
    mujoco.mj_forward(model, data)


@pytest.mark.parametrize("side", [0, 1])
def test_leg_chain_places_each_link_as_mujoco_does(side):
    model = load_robot_model()
    data = mujoco.MjData(model)
    chain = new_chain(model, TAEMU_NAMES)
    adr = _leg_qpos(model, side)
    q = np.array([0.1, -0.2, -0.7, 1.1, -0.4, 0.15])
    _posed(model, data, adr, q)
    com, rot = np.zeros((MAX_BODIES, 3)), np.zeros((MAX_BODIES, 3, 3))
    leg_pose(chain, side, q, com, rot, np.zeros((MAX_BODIES, 3)))
    root = int(model.jnt_bodyid[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT,
                                                   TAEMU_NAMES.joints[names.LEG * side])])
    n = int(chain[0].n[side])
    assert n == 6
    for slot, body in enumerate(range(root, root + n)):
        assert np.abs(com[slot] - (data.xipos[body] - data.qpos[:3])).max() < FK_TOL
        assert np.abs(rot[slot] - data.xmat[body].reshape(3, 3)).max() < FK_TOL


def _whole_momentum(model, data, adr, q, qd):
    _posed(model, data, adr, q, qd)
    mujoco.mj_subtreeVel(model, data)
    return data.subtree_angmom[1].copy(), data.subtree_com[1] - data.qpos[:3]


@pytest.mark.parametrize("side", [0, 1])
def test_momentum_rate_is_the_time_derivative_of_mujocos_angular_momentum(side):
    """A swing-like motion of one leg (the trunk and the other leg held): the kernel's rate from
    three joint samples 2 ms apart equals d/dt of MuJoCo's angular momentum about the CoM."""
    model = load_robot_model()
    data = mujoco.MjData(model)
    chain = new_chain(model, TAEMU_NAMES)
    adr = _leg_qpos(model, side)
    q0 = np.array([0.05, 0.1, -0.6, 1.2, -0.5, -0.1])
    v = np.array([0.3, -0.8, 3.0, -4.0, 1.5, 0.6])
    a = np.array([-2.0, 5.0, 20.0, -15.0, 8.0, -3.0])

    def at(t):
        return q0 + v * t + 0.5 * a * t * t, v + a * t

    rows = np.array([at(PERIOD_S)[0], at(0.0)[0], at(-PERIOD_S)[0]])
    _, com = _whole_momentum(model, data, adr, *at(0.0))
    rate = np.zeros(3)
    momentum_rate(chain, side, rows, com, PERIOD_S, np.zeros((3, MAX_BODIES, 3)), np.zeros((3, MAX_BODIES, 3, 3)),
                  np.zeros((MAX_BODIES, 3)), rate)
    ahead, _ = _whole_momentum(model, data, adr, *at(FD_S))
    behind, _ = _whole_momentum(model, data, adr, *at(-FD_S))
    expected = (ahead - behind) / (2.0 * FD_S)
    assert np.linalg.norm(expected) > 5.0  # N m: a motion that asks for a moment
    assert np.linalg.norm(rate - expected) < RATE_REL_TOL * np.linalg.norm(expected), (rate, expected)


needs_robot_data = pytest.mark.skipif(not has_robot_data(), reason="needs example-robot-data (extra 'robots')")


@needs_robot_data
def test_talos_legs_chain_matches_mujoco_and_its_dynamic_walk_takes_the_swing_momentum():
    """Any biped's chain comes from its model: TALOS's leg placed as mj_kinematics does (1e-12), and
    its dynamic walk with the swing momentum on walks its 20 steps (measured: ends 0.2 deg off its
    heading, 6.9 deg without)."""
    desc = load_robot("talos")
    model = load_robot_model(desc)
    names_ = robot_names(desc)
    data = mujoco.MjData(model)
    chain = new_chain(model, names_)
    joints = names_.joints[:names.LEG]
    adr = np.array([model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in joints])
    q = np.array([0.1, 0.05, -0.5, 0.9, -0.4, -0.05])
    data.qpos[:] = model.qpos0
    data.qpos[adr] = q
    mujoco.mj_kinematics(model, data)
    com, rot = np.zeros((MAX_BODIES, 3)), np.zeros((MAX_BODIES, 3, 3))
    leg_pose(chain, 0, q, com, rot, np.zeros((MAX_BODIES, 3)))
    root = int(model.jnt_bodyid[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joints[0])])
    trunk_pos, trunk_rot = data.xpos[model.body_parentid[root]], data.xmat[model.body_parentid[root]].reshape(3, 3)
    assert int(chain[0].n[0]) == 6
    for slot, body in enumerate(range(root, root + 6)):  # a subtree's bodies are consecutive (depth first)
        assert np.abs(trunk_rot @ com[slot] + trunk_pos - data.xipos[body]).max() < FK_TOL
    scenario = load_scenario("talos-dynamic")
    scenario = dataclasses.replace(scenario, controller=scenario.controller.with_flat(dcm_swing_momentum=1.0))
    result = simulate(scenario)
    assert result.error is None and not result.fell and result.steps_completed == scenario.gait.steps


@needs_robot_data
def test_the_swing_momentum_on_a_leg_the_differential_ik_solves_is_a_config_error():
    scenario = load_scenario("g1-dynamic")
    with pytest.raises(ConfigError, match="controller.dcm_swing_momentum.*differential IK"):
        CompliantWalkController(scenario.gait, scenario.controller.with_flat(dcm_swing_momentum=1.0),
                                model=load_robot_model(scenario.robot), robot=robot_names(scenario.robot),
                                warm_up=False)


SHIFT_TOL_M = 1e-9  # the law's arithmetic, compared with itself


def test_the_dcm_law_hands_the_distribution_a_cop_shifted_by_the_swing_moment_and_keeps_its_force():
    """Mid-swing in `dynamic-fast`, the law's cycle repeated on copies of its record with the swing
    moment and without: f_P is the same, and the CoP moves by (-k_dot_y, k_dot_x) / f_z (the moment
    balance about the CoM; docs/design.md, "A fast dynamic gait") where that point is inside the sole."""
    checked = []

    def hook(controller):
        def observe(reading, tau):
            moment = np.array(controller.dcm.regulator.law[0].moment)
            if checked or controller.sequencer.phase.kind == DOUBLE or np.linalg.norm(moment) < 20.0:
                return
            (f_with, cop_with, shift), (f_without, cop_without, none) = rerun_law(controller, "moment",
                                                                                (moment, np.zeros(3)))
            if not (cop_is_free(controller, cop_with) and cop_is_free(controller, cop_without)):
                return  # at the clip a CoP is not free to move: another cycle
            assert np.abs(f_with - f_without).max() < 1e-9
            assert np.abs(none).max() == 0.0
            assert shift == pytest.approx([-moment[1] / f_with[2], moment[0] / f_with[2]], abs=SHIFT_TOL_M)
            assert cop_with[:2] - cop_without[:2] == pytest.approx(shift, abs=SHIFT_TOL_M)
            checked.append(np.linalg.norm(shift))
        controller.add_observer(observe)

    simulate(load_scenario("dynamic-fast").with_steps(2), on_controller=hook)
    assert checked and checked[0] > 0.02  # m: a shift worth the name
