"""What the plant's sensors make of the true state: noise, quantisation, biases and delay.

:class:`SensorPath` takes the one gathered copy of the sensor values (joint angles,
velocities, torques, IMU quaternion, gyro; cut by ``sensor_map.READING_SLICES``) of each control
cycle and returns the copy the controller gets: with the scenario's encoder and gyro noise,
the encoder's quantisation, the gyro's bias and the IMU's tilt bias applied in that order
when the sample is taken, and then delayed by whole control cycles. With an ideal plant it
returns the copy untouched.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from compliant_walk.plant.build import PlantOptions

Q, GYRO, QUAT = slice(0, 12), slice(40, 43), slice(36, 40)


def tilt_quaternion(roll_deg: float, pitch_deg: float) -> tuple[float, float, float, float]:
    """(w, x, y, z) of Ry(pitch) Rx(roll): a rotation about world x by roll, then world y by pitch."""
    r, p = math.radians(roll_deg) / 2, math.radians(pitch_deg) / 2
    cr, sr, cp, sp = math.cos(r), math.sin(r), math.cos(p), math.sin(p)
    return cp * cr, cp * sr, sp * cr, -sp * sr


class SensorPath:
    """The plant's sensor models, applied to each cycle's gathered sensor values."""

    def __init__(self, options: PlantOptions, rng: np.random.Generator):
        self.rng = rng  # the plant's sensor-noise generator: drawn in this order, angles, then gyro
        p = options.plant
        self.joint_noise, self.gyro_noise = p.joint_noise, p.gyro_noise  # [rad], [rad/s]
        self.resolution = p.encoder_resolution  # [rad]
        self.gyro_bias = np.asarray(p.gyro_bias, dtype=float)  # [rad/s]
        self.biased = bool(np.any(self.gyro_bias))
        self.tilt = tilt_quaternion(*p.imu_tilt_bias_deg) if any(p.imu_tilt_bias_deg) else None
        self.delay = options.sensor_delay_cycles
        self.samples: deque[np.ndarray] = deque(maxlen=self.delay + 1)
        self.ideal = not (self.joint_noise > 0 or self.gyro_noise > 0 or self.resolution > 0 or self.biased
                          or self.tilt is not None or self.delay)

    def __call__(self, s: np.ndarray) -> np.ndarray:
        """The values the controller gets this cycle, from this cycle's sample ``s`` (changed in place)."""
        if self.ideal:
            return s
        if self.joint_noise > 0:
            s[Q] += self.rng.normal(0.0, self.joint_noise, 12)
        if self.gyro_noise > 0:
            s[GYRO] += self.rng.normal(0.0, self.gyro_noise, 3)
        if self.resolution > 0:
            s[Q] = np.round(s[Q] / self.resolution) * self.resolution
        if self.biased:
            s[GYRO] += self.gyro_bias
        if self.tilt is not None:
            s[QUAT] = _multiply(self.tilt, s[QUAT].tolist())
        if not self.delay:
            return s
        samples = self.samples
        samples.append(s)
        # until the delay has filled, the first sample stands in for the ones before it (a copy:
        # each reading owns its arrays)
        return samples[0] if len(samples) > self.delay else samples[0].copy()


def _multiply(a, b) -> tuple[float, float, float, float]:
    """Quaternion product a b, (w, x, y, z)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw)
