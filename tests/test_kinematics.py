"""Kinematics the controller relies on: the CoM-relative contact Jacobian J_s of eq. (6),
the analytic swing-leg IK and the initial standing pose.

Tolerances (stated once, used below):
* J_s against central finite differences of (corner - CoM) with a 1e-6 rad step:
  1e-6 m/rad per entry (truncation ~1e-12, round-off ~1e-10).
* IK round trip: 1e-9 rad per joint (the IK is analytic).
* Standing pose: sole centres on z = 0 within 1e-6 m, CoM height within 1e-4 m.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from compliant_walk.controller.estimation.estimation import KinematicEstimator
from compliant_walk.controller.estimation.imu_mount import to_trunk_frame
from compliant_walk.controller.interface.types import SensorReading
from compliant_walk.controller.swing.swing_ik import LegIK
from compliant_walk.robot import load_robot_model, names, require_id
from compliant_walk.sim.standing_pose import standing_pose

FD_STEP_RAD = 1e-6
JAC_TOL_M_RAD = 1e-6
IK_TOL_RAD = 1e-9
SOLE_Z_TOL_M = 1e-6
COM_HEIGHT_TOL_M = 1e-4

# Bent-leg ranges (inside the MJCF joint limits) per joint kind, [rad]; hip yaw is locked
# in the walking scenarios but J_s must hold for any yaw, so it gets a small range too.
BENT_LEG_RANGES = {
    "hip_yaw": (-0.2, 0.2),
    "hip_roll": (-0.3, 0.3),
    "hip_pitch": (-0.9, 0.2),
    "knee": (0.2, 1.5),
    "ankle_pitch": (-0.6, 0.6),
    "ankle_roll": (-0.3, 0.3),
}


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return load_robot_model()


def joint_ids(model: mujoco.MjModel) -> list[int]:
    return [require_id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in names.JOINTS]


def random_bent_legs(rng: np.random.Generator, yaw: bool = True) -> np.ndarray:
    q = np.array([rng.uniform(*BENT_LEG_RANGES[j.split("_", 1)[1]]) for j in names.JOINTS])
    if not yaw:
        q[[0, 6]] = 0.0
    return q


def random_trunk_quat(rng: np.random.Generator, max_tilt_rad: float = 0.2) -> np.ndarray:
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    quat = np.zeros(4)
    mujoco.mju_axisAngle2Quat(quat, axis, rng.uniform(0.0, max_tilt_rad))
    return quat


def reading_for_pose(model: mujoco.MjModel, trunk_quat: np.ndarray, joints: np.ndarray) -> SensorReading:
    """The reading a still robot in this pose would give (IMU quaternion of the imu site)."""
    data = mujoco.MjData(model)
    data.qpos[3:7] = trunk_quat
    data.qpos[[model.jnt_qposadr[j] for j in joint_ids(model)]] = joints
    mujoco.mj_kinematics(model, data)
    imu_quat = np.zeros(4)
    mujoco.mju_mat2Quat(imu_quat, data.site_xmat[require_id(model, mujoco.mjtObj.mjOBJ_SITE, names.IMU_SITE)])
    return SensorReading(time_s=0.0, joint_pos_rad=joints.copy(), joint_vel_rad_s=np.zeros(12),
                         joint_torque_nm=np.zeros(12), imu_quat_wxyz=imu_quat, imu_gyro_rad_s=np.zeros(3))


class CornerMinusCom:
    """(corner - CoM) positions (8, 3) of a pose, computed on a scratch MjData (trunk at the origin)."""

    def __init__(self, model: mujoco.MjModel):
        self.model = model
        self.data = mujoco.MjData(model)
        self.qpos_adr = np.array([model.jnt_qposadr[j] for j in joint_ids(model)])
        self.corners = [require_id(model, mujoco.mjtObj.mjOBJ_SITE, s) for s in names.CORNER_SITES]
        self.trunk = require_id(model, mujoco.mjtObj.mjOBJ_BODY, names.TRUNK_BODY)

    def __call__(self, trunk_quat: np.ndarray, joints: np.ndarray) -> np.ndarray:
        d = self.data
        d.qpos[:] = 0.0
        d.qpos[3:7] = trunk_quat
        d.qpos[self.qpos_adr] = joints
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_comPos(self.model, d)
        return d.site_xpos[self.corners] - d.subtree_com[self.trunk]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_corner_minus_com_jacobian_joint_columns_match_finite_differences(model, seed):
    rng = np.random.default_rng(seed)
    joints, quat = random_bent_legs(rng), random_trunk_quat(rng)
    estimator = KinematicEstimator(load_robot_model())
    state = estimator.update(reading_for_pose(model, quat, joints))
    jac = state.corner_minus_com_jac
    assert jac.shape == (8, 3, model.nv)
    positions = CornerMinusCom(model)
    np.testing.assert_allclose(positions(quat, joints), state.corners - state.com, atol=1e-12,
                               err_msg="estimator's corners - CoM differ from MuJoCo's (1e-12 m)")
    for k, dof in enumerate(estimator.dof_adr):
        step = np.zeros(12)
        step[k] = FD_STEP_RAD
        fd = (positions(quat, joints + step) - positions(quat, joints - step)) / (2 * FD_STEP_RAD)
        np.testing.assert_allclose(jac[:, :, dof], fd, rtol=0, atol=JAC_TOL_M_RAD,
                                   err_msg=f"J_s column of {names.JOINTS[k]} (tolerance {JAC_TOL_M_RAD} m/rad)")


@pytest.mark.parametrize("seed", [3, 4])
def test_corner_minus_com_jacobian_trunk_columns_match_finite_differences(model, seed):
    """Translating the trunk moves corners and CoM alike (zero columns); rotating it about its
    own axes (MuJoCo's free-joint angular DOFs are body-frame) matches finite differences."""
    rng = np.random.default_rng(seed)
    joints, quat = random_bent_legs(rng), random_trunk_quat(rng)
    state = KinematicEstimator(load_robot_model()).update(reading_for_pose(model, quat, joints))
    jac = state.corner_minus_com_jac
    np.testing.assert_allclose(jac[:, :, 0:3], 0.0, atol=1e-12,
                               err_msg="trunk translation must not change corner - CoM (1e-12 m/m)")
    positions = CornerMinusCom(model)
    for axis in range(3):
        omega = np.zeros(3)
        omega[axis] = 1.0
        plus, minus = quat.copy(), quat.copy()
        mujoco.mju_quatIntegrate(plus, omega, FD_STEP_RAD)
        mujoco.mju_quatIntegrate(minus, omega, -FD_STEP_RAD)
        fd = (positions(plus, joints) - positions(minus, joints)) / (2 * FD_STEP_RAD)
        np.testing.assert_allclose(jac[:, :, 3 + axis], fd, rtol=0, atol=JAC_TOL_M_RAD,
                                   err_msg=f"J_s column of trunk rotation axis {axis} (tolerance {JAC_TOL_M_RAD} m/rad)")


@pytest.mark.parametrize("side", names.SIDES)
def test_leg_ik_recovers_random_joint_angles_from_forward_kinematics(model, side):
    rng = np.random.default_rng(10 + names.SIDES.index(side))
    ik = LegIK(model, side)
    positions = CornerMinusCom(model)  # reused for its scratch MjData and addresses
    data = positions.data
    obj = mujoco.mjtObj
    sole = require_id(model, obj.mjOBJ_SITE, names.SOLE_CENTRE_SITES[side])
    ankle = require_id(model, obj.mjOBJ_SITE, names.ANKLE_SITES[side])
    foot = require_id(model, obj.mjOBJ_BODY, names.FOOT_BODIES[side])
    lo, hi = model.jnt_range[joint_ids(model)].T
    leg = slice(6 * names.SIDES.index(side) + 1, 6 * names.SIDES.index(side) + 6)
    for _ in range(20):
        joints = random_bent_legs(rng, yaw=False)
        assert np.all(joints >= lo) and np.all(joints <= hi), "draws must stay inside the joint limits"
        data.qpos[:] = 0.0
        data.qpos[3] = 1.0  # trunk at the origin, upright: world = trunk frame
        data.qpos[positions.qpos_adr] = joints
        mujoco.mj_kinematics(model, data)
        foot_rot = data.xmat[foot].reshape(3, 3).copy()
        ankle_from_sole = ik.ankle_from_sole(data.site_xpos[sole].copy(), foot_rot)
        np.testing.assert_allclose(ankle_from_sole, data.site_xpos[ankle], atol=IK_TOL_RAD,
                                   err_msg="ankle point from the sole centre (1e-9 m)")
        solved = ik.solve(ankle_from_sole, foot_rot)
        np.testing.assert_allclose(solved, joints[leg], rtol=0, atol=IK_TOL_RAD,
                                   err_msg=f"{side} leg IK round trip (tolerance {IK_TOL_RAD} rad)")


@pytest.mark.parametrize(("width_m", "height_m"), [(0.30, 0.76), (0.25, 0.70)])
def test_standing_pose_puts_soles_on_the_ground_and_com_at_the_requested_height(model, width_m, height_m):
    joints, base, quat = standing_pose(model, width_m, height_m)
    data = mujoco.MjData(model)
    data.qpos[:3], data.qpos[3:7] = base, quat
    data.qpos[[model.jnt_qposadr[j] for j in joint_ids(model)]] = joints
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    obj = mujoco.mjtObj
    soles = data.site_xpos[[require_id(model, obj.mjOBJ_SITE, names.SOLE_CENTRE_SITES[s]) for s in names.SIDES]]
    com = data.subtree_com[require_id(model, obj.mjOBJ_BODY, names.TRUNK_BODY)]
    np.testing.assert_allclose(soles[:, 2], 0.0, atol=SOLE_Z_TOL_M, err_msg="sole centres on z = 0 (1e-6 m)")
    assert abs(com[2] - height_m) < COM_HEIGHT_TOL_M, f"CoM height {com[2]:.6f} m, wanted {height_m} (1e-4 m)"
    # the docstring's placement: soles at x = 0, y = +-width/2; CoM straight above them (1e-4 m)
    np.testing.assert_allclose(soles[:, :2], [[0.0, width_m / 2], [0.0, -width_m / 2]], atol=COM_HEIGHT_TOL_M)
    np.testing.assert_allclose(com[:2], 0.0, atol=COM_HEIGHT_TOL_M, err_msg="CoM above the sole centres (1e-4 m)")
    # feet flat: each foot frame level with the ground (1e-6 rad, read as the z axis tilt)
    for side in names.SIDES:
        z_axis = data.xmat[require_id(model, obj.mjOBJ_BODY, names.FOOT_BODIES[side])].reshape(3, 3)[:, 2]
        assert np.linalg.norm(z_axis - [0.0, 0.0, 1.0]) < 1e-6, f"{side} foot not flat"


def test_standing_keyframe_matches_the_computed_standing_pose():
    """The MJCF's 'stand' keyframe: soles flat on z = 0, 0.30 m apart, CoM 0.76 m up (1e-5 m)."""
    model = load_robot_model()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(names.STAND_KEYFRAME).id)
    mujoco.mj_forward(model, data)
    left = data.site_xpos[model.site(names.SOLE_CENTRE_SITES["left"]).id]
    right = data.site_xpos[model.site(names.SOLE_CENTRE_SITES["right"]).id]
    np.testing.assert_allclose([left[2], right[2]], 0.0, atol=1e-5)
    assert left[1] - right[1] == pytest.approx(0.30, abs=1e-5)
    com = data.subtree_com[model.body(names.TRUNK_BODY).id]
    assert com[2] == pytest.approx(0.76, abs=1e-5)
    assert com[0] == pytest.approx(0.5 * (left[0] + right[0]), abs=1e-5)


@pytest.mark.parametrize("seed", [5, 6])
def test_estimated_velocities_and_trunk_attitude_match_mujocos_own_jacobians(model, seed):
    """The estimator's kernel builds the corner Jacobians from the feet's; here corner and CoM
    velocities are recomputed with mj_jacSite and mj_jacSubtreeCom on a separate MjData,
    the trunk rate as R gyro and the attitude with matrix_to_rpy (1e-9 per entry)."""
    from compliant_walk.controller.kernels.rotations import matrix_to_rpy

    rng = np.random.default_rng(seed)
    joints, quat = random_bent_legs(rng), random_trunk_quat(rng)
    joint_vel, gyro = rng.normal(0.0, 1.0, 12), rng.normal(0.0, 0.5, 3)
    reading = reading_for_pose(model, quat, joints)
    reading = SensorReading(time_s=0.0, joint_pos_rad=reading.joint_pos_rad, joint_vel_rad_s=joint_vel,
                            joint_torque_nm=np.zeros(12), imu_quat_wxyz=reading.imu_quat_wxyz, imu_gyro_rad_s=gyro)
    estimator = KinematicEstimator(load_robot_model())
    state = estimator.update(reading)
    data = mujoco.MjData(model)
    data.qpos[3:7] = estimator.data.qpos[3:7]
    data.qpos[estimator.qpos_adr] = joints
    data.qvel[3:6] = gyro
    data.qvel[estimator.dof_adr] = joint_vel
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    jac = np.zeros((3, model.nv))
    for k, site in enumerate(names.CORNER_SITES):
        mujoco.mj_jacSite(model, data, jac, None, require_id(model, mujoco.mjtObj.mjOBJ_SITE, site))
        np.testing.assert_allclose(state.corner_vel[k], jac @ data.qvel, rtol=0, atol=1e-9, err_msg=site)
    trunk = require_id(model, mujoco.mjtObj.mjOBJ_BODY, names.TRUNK_BODY)
    mujoco.mj_jacSubtreeCom(model, data, jac, trunk)
    np.testing.assert_allclose(state.com_vel, jac @ data.qvel, rtol=0, atol=1e-9)
    rot = data.xmat[trunk].reshape(3, 3)
    np.testing.assert_allclose(state.trunk_rate, rot @ gyro, rtol=0, atol=1e-9)
    np.testing.assert_allclose(state.trunk_rpy, matrix_to_rpy(rot), rtol=0, atol=1e-9)


@pytest.mark.parametrize("robot", ["taemu", "g1"])
def test_the_swing_legs_momentum_rows_are_mujocos_mass_matrix_times_qvel(model, robot):
    """The touchdown observer's generalised momentum M[dofs, :] qvel comes from a kernel that
    multiplies only the rows asked for out of MuJoCo's sparse mass matrix (kernels/linalg.py);
    at random poses and velocities every row equals mj_mulM's (1e-9 relative), on TaeMu (also
    through the estimator, both legs' rows; columns outside the model or not int64 are refused)
    and on the G1, whose tree has other dofs too."""
    from compliant_walk.controller.kernels.linalg import symmetric_rows_times
    from compliant_walk.robot.description import load_robot

    robot_model = model if robot == "taemu" else load_robot_model(load_robot("g1"))
    rng = np.random.default_rng(3)
    data = mujoco.MjData(robot_model)
    layout = [np.asarray(a, dtype=np.int64) for a in (robot_model.M_rowadr, robot_model.M_rownnz, robot_model.M_colind)]
    rows, full, out = np.arange(robot_model.nv, dtype=np.int64), np.zeros(robot_model.nv), np.zeros(robot_model.nv)
    for _ in range(5):
        data.qpos[7:] = rng.uniform(-0.5, 0.5, robot_model.nq - 7)
        data.qpos[3:7] = random_trunk_quat(rng)
        data.qvel[:] = rng.normal(0.0, 1.0, robot_model.nv)
        mujoco.mj_kinematics(robot_model, data)
        mujoco.mj_comPos(robot_model, data)
        mujoco.mj_crb(robot_model, data)
        mujoco.mj_mulM(robot_model, data, full, data.qvel)
        symmetric_rows_times(data.M, *layout, data.qvel, rows, out)
        np.testing.assert_allclose(out, full, rtol=1e-9, atol=1e-12)
    if robot == "taemu":
        rng = np.random.default_rng(4)
        joints, quat = random_bent_legs(rng), random_trunk_quat(rng)
        pose = reading_for_pose(model, quat, joints)
        reading = SensorReading(time_s=0.0, joint_pos_rad=pose.joint_pos_rad, joint_vel_rad_s=rng.normal(0.0, 1.0, 12),
                                joint_torque_nm=np.zeros(12), imu_quat_wxyz=pose.imu_quat_wxyz,
                                imu_gyro_rad_s=rng.normal(0.0, 0.5, 3))
        estimator = KinematicEstimator(load_robot_model())
        estimator.update(reading)
        mujoco.mj_crb(estimator.model, estimator.data)
        mujoco.mj_mulM(estimator.model, estimator.data, full, estimator.data.qvel)
        for leg in (estimator.dof_adr[:6], estimator.dof_adr[6:]):
            np.testing.assert_allclose(estimator.momentum(leg), full[leg], rtol=1e-9, atol=1e-12)
        for bad in (np.array([0, model.nv], dtype=np.int64), estimator.dof_adr[:6].astype(np.int32)):
            with pytest.raises(ValueError, match="int64 dof columns"):  # the kernel reads by index, unchecked
                estimator.momentum(bad)


@pytest.mark.parametrize("seed", [7, 8])
def test_the_estimators_jacobians_are_mujocos(model, seed):
    """The estimator computes the CoM and foot Jacobians in its kernel from cdof (three MuJoCo
    calls fewer a cycle); they must be mj_jacSubtreeCom's and, through the feet's, the corner
    Jacobians mj_jacSite's, to 1e-12 per entry (the replayed walks gave identical bits)."""
    rng = np.random.default_rng(seed)
    reading = reading_for_pose(model, random_trunk_quat(rng), random_bent_legs(rng))
    estimator = KinematicEstimator(load_robot_model())
    state = estimator.update(reading)
    m, d = estimator.model, estimator.data
    com_jac, jac = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    mujoco.mj_jacSubtreeCom(m, d, com_jac, estimator.trunk_id)
    np.testing.assert_allclose(state.com_jac, com_jac, rtol=0, atol=1e-12)
    for k, site in enumerate(names.CORNER_SITES):
        mujoco.mj_jacSite(m, d, jac, None, require_id(m, mujoco.mjtObj.mjOBJ_SITE, site))
        np.testing.assert_allclose(state.corner_minus_com_jac[k], jac - com_jac, rtol=0, atol=1e-12, err_msg=site)


@pytest.mark.parametrize("side", names.SIDES)
def test_leg_ik_from_a_sole_target_in_g_equals_the_trunk_frame_ik(model, side):
    """solve_sole_in_g (the swing leg's kernel) against LegIK.solve on the same target moved
    into the trunk frame by hand (1e-12 rad)."""
    from compliant_walk.controller.kernels.rotations import rpy_to_matrix

    rng = np.random.default_rng(20 + names.SIDES.index(side))
    ik = LegIK(model, side)
    for _ in range(20):
        trunk_rot = rpy_to_matrix(*rng.uniform(-0.2, 0.2, 3))
        rpy = np.array([*rng.uniform(-0.2, 0.2, 2), rng.uniform(-0.3, 0.3)])
        sole_g = trunk_rot @ (ik.hip_in_trunk_m + np.array([rng.uniform(-0.2, 0.2), rng.uniform(-0.1, 0.1), -0.7]))
        foot_t = trunk_rot.T @ rpy_to_matrix(*rpy)
        expected = ik.solve(ik.ankle_from_sole(trunk_rot.T @ sole_g, foot_t), foot_t)
        q = np.empty(5)
        ik.solve_sole_in_g(sole_g, rpy, trunk_rot, q)
        np.testing.assert_allclose(q, expected, rtol=0, atol=1e-12)


def to_trunk(imu_quat: np.ndarray, imu_gyro: np.ndarray, rot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The estimator's kernel on one reading: (trunk quaternion wxyz, trunk-frame gyro [rad/s])."""
    quat, gyro = np.zeros(4), np.zeros(3)
    to_trunk_frame(np.asarray(imu_quat, dtype=float), np.asarray(imu_gyro, dtype=float),
                   np.ascontiguousarray(rot, dtype=float), quat, gyro)
    return quat, gyro


def trunk_quat_from_imu(imu_quat: np.ndarray, imu_rot_in_trunk: np.ndarray) -> np.ndarray:
    """The oracle: the trunk's orientation from the IMU's and its mount, in numpy and MuJoCo calls."""
    r_imu = np.zeros(9)
    mujoco.mju_quat2Mat(r_imu, np.asarray(imu_quat, dtype=float) / np.linalg.norm(imu_quat))
    r_trunk = r_imu.reshape(3, 3) @ imu_rot_in_trunk.T
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, r_trunk.ravel())
    return quat


def test_the_imu_mount_matches_numpy_and_mujoco_to_1e_14():
    """imu_mount.to_trunk_frame (one kernel: numpy's and MuJoCo's steps) equals the numpy arithmetic
    of trunk_quat_from_imu and rot @ gyro within 1e-14 (bit for bit where numpy's BLAS picks
    the same 3 x 3 kernel, as on the machines measured): 20 random mounts and one a
    hair off a 90-degree turn and a flip (as a URDF's rounded rpy gives), 300 readings each,
    half of them random, half near the trunk upright (the mount's inverse, perturbed)."""
    rng = np.random.default_rng(3)
    mounts = []
    for _ in range(20):
        mount_quat = rng.normal(size=4)
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, mount_quat / np.linalg.norm(mount_quat))
        mounts.append(rot.reshape(3, 3))
    rot = np.zeros(9)
    mujoco.mju_euler2Quat(quat := np.zeros(4), np.array([np.pi - 2e-13, 5e-12, np.pi / 2]), "xyz")
    mujoco.mju_quat2Mat(rot, quat)
    mounts.append(rot.reshape(3, 3))
    for rot in mounts:
        upright = np.zeros(4)
        mujoco.mju_mat2Quat(upright, rot.T.ravel())
        for k in range(300):
            quat = (rng.normal(size=4) * rng.uniform(0.5, 1.5) if k % 2
                    else upright + rng.normal(scale=10.0 ** rng.uniform(-8, -1), size=4))
            gyro = rng.normal(size=3)
            got_quat, got_gyro = to_trunk(quat, gyro, rot)
            np.testing.assert_allclose(got_quat, trunk_quat_from_imu(quat, rot), rtol=0.0, atol=1e-14)
            np.testing.assert_allclose(got_gyro, rot @ gyro, rtol=0.0, atol=1e-14)
