"""What crosses the boundary between the robot (or simulator) and the controller.

The controller receives a :class:`SensorReading` (what TaeMu measured) and returns joint
torques. It is never handed simulator state: no base position, no contact forces, no
terrain. The joint arrays are in the order of the robot's ``RobotNames.joints`` (the
shipped robot's: ``compliant_walk.robot.names.JOINTS``), as are the torques returned.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SensorReading:
    """One sample of the robot's own sensors.

    Every array is a float64 numpy array of the shape given; anything else raises a
    ValueError naming the field. The reading does not copy them: hand it arrays of its own
    (``compliant_walk.read_sensors`` does), not views of a buffer that is written later.

    Attributes:
        time_s: time of the sample [s].
        joint_pos_rad: (12,) encoder angles of the 12 leg joints [rad].
        joint_vel_rad_s: (12,) joint velocities [rad/s].
        joint_torque_nm: (12,) measured joint torques (load cells) [N m].
        imu_quat_wxyz: (4,) trunk orientation, unit quaternion (w, x, y, z), trunk to a
            gravity-aligned frame (z up).
        imu_gyro_rad_s: (3,) trunk angular velocity in the trunk frame [rad/s].
    """

    time_s: float
    joint_pos_rad: np.ndarray
    joint_vel_rad_s: np.ndarray
    joint_torque_nm: np.ndarray
    imu_quat_wxyz: np.ndarray
    imu_gyro_rad_s: np.ndarray

    def __post_init__(self) -> None:
        # one comparison in the common case (this runs every 2 ms); the loop below names the culprit
        try:
            layout = ((self.joint_pos_rad.shape, self.joint_vel_rad_s.shape, self.joint_torque_nm.shape,
                       self.imu_quat_wxyz.shape, self.imu_gyro_rad_s.shape),
                      (self.joint_pos_rad.dtype, self.joint_vel_rad_s.dtype, self.joint_torque_nm.dtype,
                       self.imu_quat_wxyz.dtype, self.imu_gyro_rad_s.dtype))
        except AttributeError:
            layout = None
        if layout == _LAYOUT:
            return
        for name, size in _FIELDS:
            value = getattr(self, name)
            shape, dtype = getattr(value, "shape", None), getattr(value, "dtype", None)
            if shape != (size,) or dtype != np.float64:
                raise ValueError(f"SensorReading.{name} must be a float64 numpy array of shape ({size},), "
                                 f"got shape {shape} and dtype {dtype}")


_FIELDS = (("joint_pos_rad", 12), ("joint_vel_rad_s", 12), ("joint_torque_nm", 12), ("imu_quat_wxyz", 4),
           ("imu_gyro_rad_s", 3))
_LAYOUT = (tuple((size,) for _, size in _FIELDS), (np.dtype(np.float64),) * len(_FIELDS))
