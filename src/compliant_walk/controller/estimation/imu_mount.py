"""The trunk's orientation and rate from an IMU mounted rotated in the trunk, in two kernels.

The arithmetic is numpy's and MuJoCo's, term for term, in one kernel call instead of seven
calls of about 1 us each: the quaternion divided by its norm (``sqrt(q.dot(q))``, the
products summed in order), ``mju_quat2Mat``, the product ``R_imu @ R_mount^T``,
``mju_mat2Quat``, and ``R_mount @ gyro``. numpy's 3 x 3 products go to OpenBLAS, whose
kernels accumulate with fused multiply-adds in a fixed order; the kernel does the same
(:func:`fma`), so its results carry the same bits as numpy's and MuJoCo's
(tests/test_kinematics.py checks it on random mounts and readings).
"""

from __future__ import annotations

import math
from fractions import Fraction

import mujoco
import numba
import numpy as np

from compliant_walk.controller.kernels.jit import kernel

MJ_MINVAL = mujoco.mjMINVAL  # MuJoCo's smallest denominator (mju_normalize4)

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


@kernel("void(f8[:], f8[:], f8[:, :], f8[:], f8[:])", writes=("quat", "gyro_trunk"))
def to_trunk_frame(imu_quat, gyro, mount, quat, gyro_trunk):
    """``quat`` (wxyz) of R_trunk = R_imu ``mount``^T, R_imu the orientation of ``imu_quat``
    (any norm), and ``gyro_trunk`` = ``mount`` ``gyro`` [rad/s]. The steps are numpy's and
    MuJoCo's: q / sqrt(q.dot(q)); mju_quat2Mat (its sums paired as MuJoCo 4 pairs them); the
    product and the rate accumulated as OpenBLAS's dgemm and dgemv do; mju_mat2Quat and its
    mju_normalize4."""
    norm = math.sqrt(imu_quat[0] * imu_quat[0] + imu_quat[1] * imu_quat[1] + imu_quat[2] * imu_quat[2]
                     + imu_quat[3] * imu_quat[3])
    w, x, y, z = imu_quat[0] / norm, imu_quat[1] / norm, imu_quat[2] / norm, imu_quat[3] / norm
    r = np.empty(9)  # R_imu, row-major (mju_quat2Mat)
    if w == 1 and x == 0 and y == 0 and z == 0:
        for i in range(9):
            r[i] = 1.0 if i % 4 == 0 else 0.0
    else:
        ww, wx, wy, wz, xx, xy, xz, yy, yz, zz = w * w, w * x, w * y, w * z, x * x, x * y, x * z, y * y, y * z, z * z
        r[0], r[4], r[8] = (ww - yy) + (xx - zz), (ww + yy) + (-xx - zz), (ww - yy) + (-xx + zz)
        r[1], r[2], r[3] = 2 * (xy - wz), 2 * (xz + wy), 2 * (xy + wz)
        r[5], r[6], r[7] = 2 * (yz - wx), 2 * (xz - wy), 2 * (yz + wx)
    m = np.empty(9)  # R_imu mount^T
    for i in range(3):
        a0, a1, a2 = r[3 * i], r[3 * i + 1], r[3 * i + 2]
        for j in range(3):
            m[3 * i + j] = fma(a2, mount[j, 2], fma(a1, mount[j, 1], a0 * mount[j, 0]))
    if m[0] + m[4] + m[8] > 0:  # mju_mat2Quat: the largest component first
        quat[0] = 0.5 * math.sqrt(1 + m[0] + m[4] + m[8])
        quat[1] = 0.25 * (m[7] - m[5]) / quat[0]
        quat[2] = 0.25 * (m[2] - m[6]) / quat[0]
        quat[3] = 0.25 * (m[3] - m[1]) / quat[0]
    elif m[0] > m[4] and m[0] > m[8]:
        quat[1] = 0.5 * math.sqrt(1 + m[0] - m[4] - m[8])
        quat[0] = 0.25 * (m[7] - m[5]) / quat[1]
        quat[2] = 0.25 * (m[1] + m[3]) / quat[1]
        quat[3] = 0.25 * (m[2] + m[6]) / quat[1]
    elif m[4] > m[8]:
        quat[2] = 0.5 * math.sqrt(1 - m[0] + m[4] - m[8])
        quat[0] = 0.25 * (m[2] - m[6]) / quat[2]
        quat[1] = 0.25 * (m[1] + m[3]) / quat[2]
        quat[3] = 0.25 * (m[5] + m[7]) / quat[2]
    else:
        quat[3] = 0.5 * math.sqrt(1 - m[0] - m[4] + m[8])
        quat[0] = 0.25 * (m[3] - m[1]) / quat[3]
        quat[1] = 0.25 * (m[2] + m[6]) / quat[3]
        quat[2] = 0.25 * (m[5] + m[7]) / quat[3]
    norm = math.sqrt((quat[0] * quat[0] + quat[1] * quat[1]) + (quat[2] * quat[2] + quat[3] * quat[3]))
    if norm < MJ_MINVAL:  # mju_normalize4
        quat[0], quat[1], quat[2], quat[3] = 1.0, 0.0, 0.0, 0.0
    elif abs(norm - 1) > MJ_MINVAL:
        inverse = 1 / norm
        for i in range(4):
            quat[i] *= inverse
    for i in range(3):
        gyro_trunk[i] = fma(mount[i, 2], gyro[2], fma(mount[i, 0], gyro[0], mount[i, 1] * gyro[1]))


@kernel("void(f8[:], f8[:], f8[:], b1, f8[:, :], f8[:], i8[:], f8[:])", writes=("qpos", "gyro_trunk"))
def pose_trunk_and_joints(imu_quat, imu_gyro, joint_pos, mounted, mount, qpos, qpos_adr, gyro_trunk):
    """The model's pose from a reading: qpos[3:7] the trunk's quaternion and ``gyro_trunk`` its
    rate [rad/s] (through :func:`to_trunk_frame` when the IMU is ``mounted`` rotated, else the
    IMU's own), ``joint_pos`` [rad] into qpos at ``qpos_adr``."""
    if mounted:
        to_trunk_frame(imu_quat, imu_gyro, mount, qpos[3:7], gyro_trunk)
    else:
        for i in range(4):
            qpos[3 + i] = imu_quat[i]
        for i in range(3):
            gyro_trunk[i] = imu_gyro[i]
    for j in range(joint_pos.shape[0]):
        qpos[qpos_adr[j]] = joint_pos[j]

