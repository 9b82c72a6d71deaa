"""The trunk's orientation and rate from an IMU mounted rotated in the trunk, in two kernels.

The arithmetic is numpy's and MuJoCo's, term for term: the quaternion divided by its norm
(``sqrt(q.dot(q))``, the products summed in order), ``mju_quat2Mat``, the product
``R_imu @ R_mount^T``, ``mju_mat2Quat``, and ``R_mount @ gyro``. numpy's 3 x 3 products
go to OpenBLAS, whose kernels accumulate with fused multiply-adds in a fixed order; the
kernels below do the same (:func:`fma`), so their results carry the same bits as numpy's
(tests/test_kinematics.py checks both on random mounts and readings).
"""

from __future__ import annotations

import math
from fractions import Fraction

import mujoco
import numba
import numpy as np

from compliant_walk.controller.kernels.jit import kernel

if numba.config.DISABLE_JIT:
    def fma(a: float, b: float, c: float) -> float:
        """a * b + c rounded once (plain Python: exact rational arithmetic, then one rounding)."""
        if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(c)):
            return a * b + c
        return float(Fraction(a) * Fraction(b) + Fraction(c))
else:
    from llvmlite import ir
    from numba.core import types
    from numba.extending import intrinsic

    @intrinsic
    def fma(typingctx, a, b, c):
        """a * b + c rounded once (LLVM's fma intrinsic)."""
        def codegen(context, builder, signature, args):
            f8 = ir.DoubleType()
            fn = builder.module.declare_intrinsic("llvm.fma", [f8], ir.FunctionType(f8, [f8, f8, f8]))
            return builder.call(fn, args)
        return types.float64(types.float64, types.float64, types.float64), codegen


@kernel("void(f8[:], f8[:])", writes=("unit",))
def unit_quaternion(quat, unit):
    """``unit`` = ``quat`` / |quat| (numpy's ``q / sqrt(q.dot(q))``)."""
    norm = math.sqrt(quat[0] * quat[0] + quat[1] * quat[1] + quat[2] * quat[2] + quat[3] * quat[3])
    for i in range(4):
        unit[i] = quat[i] / norm


@kernel("void(f8[:], f8[:], f8[:, :], f8[:], f8[:])", writes=("r_trunk", "gyro_trunk"))
def to_trunk_frame(r_imu, gyro, mount, r_trunk, gyro_trunk):
    """``r_trunk`` = R_imu ``mount``^T (row-major 3 x 3, ``r_imu`` row-major too) and ``gyro_trunk``
    = ``mount`` ``gyro`` [rad/s], accumulated as OpenBLAS's dgemm and dgemv do."""
    for i in range(3):
        a0, a1, a2 = r_imu[3 * i], r_imu[3 * i + 1], r_imu[3 * i + 2]
        for j in range(3):
            r_trunk[3 * i + j] = fma(a2, mount[j, 2], fma(a1, mount[j, 1], a0 * mount[j, 0]))
    for i in range(3):
        gyro_trunk[i] = fma(mount[i, 2], gyro[2], fma(mount[i, 0], gyro[0], mount[i, 1] * gyro[1]))


class ImuMount:
    """The trunk's orientation and rate from a rotated IMU's: the arithmetic of
    :func:`trunk_quat_from_imu` and ``imu_rot_in_trunk @ gyro``, into buffers allocated once
    (the returned arrays are overwritten by the next call)."""

    def __init__(self, imu_rot_in_trunk: np.ndarray):
        self._rot = np.ascontiguousarray(imu_rot_in_trunk, dtype=float)
        self._quat_unit = np.zeros(4)
        self._r_imu = np.zeros(9)
        self._r_trunk = np.zeros(9)
        self._quat = np.zeros(4)
        self._gyro = np.zeros(3)

    def to_trunk(self, imu_quat: np.ndarray, imu_gyro: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(trunk quaternion wxyz, trunk-frame gyro [rad/s]) from the IMU's quaternion and gyro
        (float64 vectors, as a SensorReading holds them)."""
        unit_quaternion.unchecked(imu_quat, self._quat_unit)
        mujoco.mju_quat2Mat(self._r_imu, self._quat_unit)
        to_trunk_frame.unchecked(self._r_imu, imu_gyro, self._rot, self._r_trunk, self._gyro)
        mujoco.mju_mat2Quat(self._quat, self._r_trunk)
        return self._quat, self._gyro


def trunk_quat_from_imu(imu_quat: np.ndarray, imu_rot_in_trunk: np.ndarray) -> np.ndarray:
    """Trunk orientation from the IMU's, given how the IMU is mounted in the trunk (numpy)."""
    r_imu = np.zeros(9)
    mujoco.mju_quat2Mat(r_imu, np.asarray(imu_quat, dtype=float) / np.linalg.norm(imu_quat))
    r_trunk = r_imu.reshape(3, 3) @ imu_rot_in_trunk.T
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, r_trunk.ravel())
    return quat
