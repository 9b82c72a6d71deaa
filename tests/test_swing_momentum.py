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

import mujoco
import numpy as np
import pytest

from compliant_walk.controller.swing.swing_momentum import MAX_BODIES, leg_pose, momentum_rate, new_chain
from compliant_walk.robot import load_robot_model, names
from compliant_walk.robot.robot_names import TAEMU_NAMES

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
