"""The differential swing IK's kernel (differential_ik.cycle_solve) and its BLAS helpers
(swing/native.py) give numpy's bits: exact equality, no tolerance."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from numpy.linalg import _umath_linalg

from compliant_walk.controller.kernels.rotations import rpy_to_matrix
from compliant_walk.controller.swing import native
from compliant_walk.controller.swing.differential_ik import DifferentialLegIK
from compliant_walk.robot import load_robot_model, names
from compliant_walk.scenarios import load_scenario_with_steps
from compliant_walk.sim.closed_loop import simulate
from robot_data import has_robot_data

pytestmark = pytest.mark.skipif(not native.AVAILABLE, reason="numpy's bundled OpenBLAS not found, or jit disabled")


def test_the_blas_helpers_give_the_bits_of_numpys_products_and_solve():
    rng = np.random.default_rng(0)
    for _ in range(200):
        rot, other, v = rng.standard_normal((3, 3)), rng.standard_normal((3, 3)), rng.standard_normal(3)
        jac, e = rng.standard_normal((6, 5)), rng.standard_normal(6)
        out3, out33, out5, out66, x = np.empty(3), np.empty((3, 3)), np.empty(5), np.empty((6, 6)), np.empty(6)
        native.matmat(rot.T, other, out33)
        assert np.array_equal(out33, rot.T @ other)
        for a in (rot, rot.T):
            native.matvec(a, v, out3)
            assert np.array_equal(out3, a @ v)
        native.matvec(jac.T, e, out5)
        assert np.array_equal(out5, jac.T @ e)
        rows = jac.copy()
        native.matmat(rot, jac[3:, :].copy(), rows[3:])
        assert np.array_equal(rows[3:], rot @ jac[3:])
        native.matmat(jac, jac.T, out66)
        assert np.array_equal(out66, jac @ jac.T)
        assert native.dot(e, e) == e @ e
        normal = out66 + 1e-3 * np.eye(6)
        assert native.solve(normal, e, x)
        assert np.array_equal(x, _umath_linalg.solve1(normal, e, signature="dd->d"))


@pytest.mark.parametrize("side", names.SIDES)
def test_the_compiled_swing_ik_gives_the_bits_of_its_numpy_form(side):
    """Along a wavy swing path with a tilting trunk, and through targets out of reach."""
    model = load_robot_model()
    compiled, plain = DifferentialLegIK(model, side), DifferentialLegIK(model, side)
    plain.compiled = False
    compiled.data.qpos[compiled.qpos_adr] = compiled.q
    mujoco.mj_kinematics(model, compiled.data)
    home = compiled.data.site_xpos[compiled.site].copy()
    rng = np.random.default_rng(1)
    q_compiled, q_plain = np.empty(5), np.empty(5)
    for i in range(400):
        yaw = 0.2 * rng.standard_normal()
        trunk = rpy_to_matrix(0.02 * rng.standard_normal(), 0.02 * rng.standard_normal(), yaw)
        sole = trunk @ home + 0.05 * np.array([np.sin(i / 40), np.cos(i / 33), np.sin(i / 20)])
        if i % 100 == 50:
            sole[2] -= 0.5  # out of reach: every iteration taken
        rpy = np.array([0.05 * np.sin(i / 50), 0.05 * np.cos(i / 70), yaw])
        compiled.solve_sole_in_g(sole, rpy, trunk, q_compiled)
        plain.solve_sole_in_g(sole, rpy, trunk, q_plain)
        assert np.array_equal(q_compiled, q_plain) and np.array_equal(compiled.q, plain.q), i


@pytest.mark.skipif(not has_robot_data(), reason="needs example-robot-data (extra 'robots')")
def test_a_g1_step_gives_the_same_torques_with_the_swing_cycle_compiled_or_in_numpy():
    """The G1's legs take the differential IK: one step walked with the whole swing cycle in one
    kernel (differential_ik.differential_cycle) and with its numpy form, torques equal bit for bit."""
    scenario = load_scenario_with_steps("g1-level", 1)

    def in_numpy(controller) -> None:
        for ik in controller.swing.ik:
            ik.compiled = False

    compiled, plain = simulate(scenario), simulate(scenario, on_controller=in_numpy)
    assert not compiled.fell and compiled.steps_completed >= 1
    assert np.array_equal(compiled.log["tau_desired"], plain.log["tau_desired"])
