"""Rotations: roll-pitch-yaw = Rz Ry Rx and back, the project's one place for both (kernels)."""

from __future__ import annotations

import math

import numpy as np

from compliant_walk.controller.kernels.jit import kernel


@kernel("f8[:, :](f8, f8, f8)")
def rpy_to_matrix(roll, pitch, yaw):
    """Rz(yaw) Ry(pitch) Rx(roll), written out."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rot = np.empty((3, 3))
    rot[0, 0], rot[0, 1], rot[0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
    rot[1, 0], rot[1, 1], rot[1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
    rot[2, 0], rot[2, 1], rot[2, 2] = -sp, cp * sr, cp * cr
    return rot


@kernel("UniTuple(f8, 3)(f8[:, :])")
def matrix_to_rpy(rot):
    """Inverse of :func:`rpy_to_matrix`: (roll, pitch, yaw) [rad] of a 3x3 float64 rotation
    matrix, pitch in [-pi/2, pi/2]."""
    pitch = math.asin(max(-1.0, min(1.0, -rot[2, 0])))
    roll = math.atan2(rot[2, 1], rot[2, 2])
    yaw = math.atan2(rot[1, 0], rot[0, 0])
    return roll, pitch, yaw
