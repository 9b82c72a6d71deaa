"""Where the values of a :class:`SensorReading` lie in a model's ``MjData.sensordata``.

One mapping for the plant (``MujocoPlant.read_sensors``) and for a loop of your own
(``compliant_walk.read_sensors``): the robot's joint angle, velocity and torque sensors
(``<joint>_pos``, ``<joint>_vel``, ``<joint>_torque``, in the order of ``RobotNames.joints``),
then the IMU's quaternion and gyro. One gather of ``sensordata`` per reading copies them;
``READING_SLICES`` cut that copy into the reading's arrays.
"""

from __future__ import annotations

import mujoco
import numpy as np

from compliant_walk.controller.interface.types import SensorReading
from compliant_walk.robot import require_id
from compliant_walk.robot.robot_names import TAEMU_NAMES, RobotNames

# joint angles, velocities, torques (12 each), IMU quaternion (4), gyro (3) in one gathered copy
READING_SLICES = (slice(0, 12), slice(12, 24), slice(24, 36), slice(36, 40), slice(40, 43))
READING_SIZE = READING_SLICES[-1].stop


def reading_addresses(model: mujoco.MjModel, robot: RobotNames = TAEMU_NAMES) -> np.ndarray:
    """(43,) the ``sensordata`` addresses of one reading's values, in ``READING_SLICES``'
    order. Raises ModelError naming a sensor the model lacks."""
    def adr(name: str) -> int:
        return int(model.sensor_adr[require_id(model, mujoco.mjtObj.mjOBJ_SENSOR, name)])

    return np.concatenate([[adr(s) for s in robot.joint_pos_sensors], [adr(s) for s in robot.joint_vel_sensors],
                           [adr(s) for s in robot.joint_torque_sensors], adr(robot.imu_quat_sensor) + np.arange(4),
                           adr(robot.imu_gyro_sensor) + np.arange(3)])


def reading_of(time_s: float, values: np.ndarray) -> SensorReading:
    """The reading of one gathered copy ``values`` (43,): its arrays are views of ``values``,
    which the caller hands over (nothing else may write to it)."""
    sl = READING_SLICES
    return SensorReading(time_s, values[sl[0]], values[sl[1]], values[sl[2]], values[sl[3]], values[sl[4]])
