"""The TSID peer: model conversion, a static balance check, timings, and graceful absence.

Tests that need TSID skip when the optional extra ``peers`` is not installed (as in CI).
"""

from __future__ import annotations

import dataclasses
import sys

import mujoco
import numpy as np
import pytest

from compliant_walk.bench import tsid_peer
from compliant_walk.robot import load_robot_model

ROBOT_MASS_KG = 62.25
GRAVITY_M_S2 = 9.81


@pytest.fixture
def tsid_installed() -> None:
    """Skip the test when TSID (and pinocchio) are not importable."""
    pytest.importorskip("tsid.tsid_pywrap")
    pytest.importorskip("pinocchio")


@pytest.fixture(scope="module")
def stand_log() -> dict[str, np.ndarray]:
    """Log of a 0.5 s ``stand`` run of our simulator."""
    from compliant_walk.scenarios import load_scenario
    from compliant_walk.sim.closed_loop import simulate

    sc = load_scenario("stand")
    sc = dataclasses.replace(sc, sim=dataclasses.replace(sc.sim, duration=0.5))
    result = simulate(sc)
    assert not result.fell and result.error is None
    return result.log


def test_without_tsid_measure_says_why(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "tsid.tsid_pywrap", None)  # makes the import raise ImportError
    monkeypatch.setitem(sys.modules, "tsid", None)
    ok, why = tsid_peer.peer_available()
    assert not ok and "pip install 'compliant-walk[peers]'" in why
    log = {"time": np.zeros(3), "base_pos": np.zeros((3, 3)), "base_quat": np.tile([1.0, 0, 0, 0], (3, 1)),
           "q": np.zeros((3, 12)), "qd": np.zeros((3, 12))}
    out = tsid_peer.measure_peer_cost(log, cycles=3)
    assert out["available"] is False
    assert "pip install 'compliant-walk[peers]'" in out["why"]
    with pytest.raises(ImportError):
        tsid_peer.TsidBalancePeer()


def test_log_states_differentiates_the_base() -> None:
    t = np.arange(5) * 0.002
    yaw = 0.3 * t  # 0.3 rad/s about z
    quat = np.stack([np.cos(yaw / 2), 0 * t, 0 * t, np.sin(yaw / 2)], axis=1)
    pos = np.stack([0.1 * t, 0 * t, 0.8 + 0 * t], axis=1)  # 0.1 m/s along x
    log = {"time": t, "base_pos": pos, "base_quat": quat, "q": np.ones((5, 12)), "qd": 2 * np.ones((5, 12))}
    states = list(tsid_peer.log_states(log, np.arange(5)))
    qpos, qvel, time_s = states[2]
    assert qpos.shape == (19,) and qvel.shape == (18,)
    assert time_s == pytest.approx(0.004)
    np.testing.assert_allclose(qpos[:7], np.concatenate([pos[2], quat[2]]))
    np.testing.assert_allclose(qvel[:6], [0.1, 0, 0, 0, 0, 0.3], atol=1e-9)
    np.testing.assert_allclose(qvel[6:], 2.0)


def test_conversion_matches_mujoco(tsid_installed: None) -> None:
    """Pinocchio's frames and frame velocities from the converted state equal MuJoCo's."""
    import pinocchio as pin

    peer = tsid_peer.TsidBalancePeer()
    m = load_robot_model()
    d = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    d.qpos[:3] = [0.3, -0.2, 0.9]
    quat = rng.normal(size=4)
    d.qpos[3:7] = quat / np.linalg.norm(quat)
    d.qpos[7:] = rng.uniform(-0.3, 0.3, 12)
    d.qvel[:] = rng.normal(size=18)
    mujoco.mj_forward(m, d)
    q, v = tsid_peer.mujoco_to_pinocchio(d.qpos, d.qvel)
    data = peer.model.createData()
    pin.forwardKinematics(peer.model, data, q, v)
    pin.updateFramePlacements(peer.model, data)
    for body in ("trunk", "left_foot", "right_foot"):
        bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, body)
        fid = peer.model.getFrameId(body)
        np.testing.assert_allclose(data.oMf[fid].translation, d.xpos[bid], atol=1e-9)
        np.testing.assert_allclose(data.oMf[fid].rotation, d.xmat[bid].reshape(3, 3), atol=1e-9)
        vel = np.zeros(6)  # (angular, linear), world-oriented, at the body frame origin
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_XBODY, bid, vel, 0)
        twist = pin.getFrameVelocity(peer.model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(twist.linear, vel[3:], atol=1e-9)
        np.testing.assert_allclose(twist.angular, vel[:3], atol=1e-9)
    assert pin.computeTotalMass(peer.model) == pytest.approx(ROBOT_MASS_KG)


def test_standing_forces_carry_the_weight(tsid_installed: None, stand_log: dict[str, np.ndarray]) -> None:
    peer = tsid_peer.TsidBalancePeer()
    qpos, qvel, t = next(tsid_peer.log_states(stand_log, np.array([0])))
    tau, solve_us, total_us = peer.step(qpos, qvel, t)
    assert peer.status == 0
    forces = peer.normal_forces()
    weight = ROBOT_MASS_KG * GRAVITY_M_S2
    assert sum(forces.values()) == pytest.approx(weight, rel=0.05)
    assert forces["left"] == pytest.approx(forces["right"], rel=0.2)  # a symmetric stance
    assert tau.shape == (12,) and np.all(np.isfinite(tau))
    assert np.max(np.abs(tau)) < 300.0
    assert 0 < solve_us <= total_us


def test_measure_peer_cost_reports_positive_timings(tsid_installed: None, stand_log: dict[str, np.ndarray]) -> None:
    out = tsid_peer.measure_peer_cost(stand_log, cycles=100)
    assert out["available"] is True
    assert out["cycles"] == 100
    assert out["failures"] == 0
    for key in ("per_cycle_us", "solve_us"):
        stats = out[key]
        assert 0 < stats["median"] <= stats["p99"] <= stats["max"]
    assert out["solve_us"]["median"] <= out["per_cycle_us"]["median"]
    assert "TSID 1.7.1" in out["what"]


def test_the_peer_on_talos_stands_on_the_controllers_model_and_carries_its_weight(tsid_installed: None) -> None:
    """`bench talos-level`'s peer: TSID built from the controller's own TALOS model (legs
    only, the upper body held). Standing, its contact forces carry the model's weight
    (885.6 N) to 1 %, and the solver succeeds; TaeMu's corners from its model are the constant."""
    from compliant_walk.robot.robot_names import RobotNames

    _standing_peer_carries_the_weight("talos-level")
    corners = tsid_peer._sole_corners_in_feet(load_robot_model(), RobotNames())
    np.testing.assert_allclose(corners["left"], tsid_peer.SOLE_CORNERS_M, atol=1e-12)


def test_the_peer_on_the_g1_reads_the_logs_joints_by_name(tsid_installed: None) -> None:
    """`bench g1-level`'s peer: pinocchio orders the G1's hip joints pitch, roll, yaw (its
    tree), the log yaw, roll, pitch (the robot's names). From a logged standing state the
    peer's feet are where the controller's own MjModel puts them with each logged angle written
    to its joint by name (to 1e-9 m), and its contact forces carry the weight to 1 %."""
    import pinocchio as pin

    from compliant_walk.robot.adapter import robot_names

    scenario, peer, states = _standing_peer_carries_the_weight("g1-level")
    model, rn = load_robot_model(scenario.robot), robot_names(scenario.robot)
    assert [peer.model.names[i] for i in range(2, 5)] != list(rn.joints[:3])  # the orders differ
    qpos = states[-1][0]
    data = mujoco.MjData(model)
    data.qpos[:7] = qpos[:7]
    for name, angle in zip(rn.joints, qpos[7:], strict=True):
        data.qpos[model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)]] = angle
    mujoco.mj_kinematics(model, data)
    q, _ = peer._to_pinocchio(qpos, states[-1][1])
    kin = peer.model.createData()
    pin.framesForwardKinematics(peer.model, kin, q)
    for side in ("left", "right"):
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, rn.foot_body[side])
        np.testing.assert_allclose(kin.oMf[peer.model.getFrameId(rn.foot_body[side])].translation,
                                   data.xpos[body], atol=1e-9)


def _standing_peer_carries_the_weight(name: str):
    """The peer built for scenario ``name``'s robot, stepped through three states of 0.3 s of its
    standing: the solver succeeds and the contact forces carry the model's weight to 1 %.
    Returns (the scenario, the peer, the states)."""
    from compliant_walk.scenarios import load_scenario
    from compliant_walk.sim.closed_loop import simulate

    scenario = load_scenario(name).with_steps(0)
    scenario = dataclasses.replace(scenario, sim=dataclasses.replace(scenario.sim, duration=0.3))
    log = simulate(scenario).log
    peer = tsid_peer.TsidBalancePeer(scenario.robot)
    states = list(tsid_peer.log_states(log, np.array([50, 100, 140])))
    peer.set_reference(states[0][0])
    for qpos, qvel, t in states:
        peer.step(qpos, qvel, t)
    model = load_robot_model(scenario.robot)
    weight = float(sum(model.body_mass)) * -model.opt.gravity[2]
    assert peer.status == 0
    assert sum(peer.normal_forces().values()) == pytest.approx(weight, rel=0.01)
    return scenario, peer, states
