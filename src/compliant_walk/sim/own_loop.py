"""The controller in a loop of your own: the plant side of ``simulate()``, as functions on
any MjModel and MjData of the robot (README, "Your own loop").

:func:`read_sensors` is the plant's own sensor mapping (``plant/sensor_map.py``) without its
noise models, and :func:`standing_pose` the pose ``simulate()`` starts a walk from
(``sim/standing_pose.py``, ``plant.put_at_rest``): a loop that uses both, steps MuJoCo one
control period per cycle and writes the torques to the motors in the order of
``RobotNames.joints`` commands the same torques as ``simulate()``, bit for bit
(``tests/test_own_loop.py``).
"""

from __future__ import annotations

import weakref

import mujoco
import numpy as np

from compliant_walk.controller.interface.types import SensorReading
from compliant_walk.controller.params.config import ControllerConfig, GaitParams, default_config
from compliant_walk.plant.plant import put_at_rest
from compliant_walk.plant.sensor_map import reading_addresses, reading_of
from compliant_walk.robot import require_id
from compliant_walk.robot.adapter import robot_names
from compliant_walk.robot.description import RobotDescription
from compliant_walk.robot.robot_names import TAEMU_NAMES, RobotNames
from compliant_walk.sim.standing_pose import start_pose

Robot = RobotNames | RobotDescription | None

# each model's sensordata addresses, per robot names: found once, dropped with the model
_ADDRESSES: weakref.WeakKeyDictionary[mujoco.MjModel, dict[RobotNames, np.ndarray]] = weakref.WeakKeyDictionary()


def names_of(robot: Robot) -> RobotNames:
    """The names of ``robot``: the shipped TaeMu's for None, a description's (``load_robot``)
    compiled by the adapter, or ``RobotNames`` as given."""
    if robot is None:
        return TAEMU_NAMES
    return robot_names(robot) if isinstance(robot, RobotDescription) else robot


def read_sensors(model: mujoco.MjModel, data: mujoco.MjData, time_s: float, robot: Robot = None) -> SensorReading:
    """The robot's sensors in ``data`` as a :class:`SensorReading` stamped ``time_s`` [s]
    (usually ``data.time``): joint angles, velocities and torques in the order of
    ``robot.joints``, the IMU quaternion and gyro. Its arrays are copies (views of one fresh
    array), never views of ``data.sensordata``, which the next ``mj_step`` overwrites.

    ``robot``: None for the shipped TaeMu (``robot_xml_path()``), a ``RobotDescription``
    (``load_robot("talos")``) or its ``RobotNames``. Raises ModelError naming a sensor the
    model lacks (the first call on a model looks the sensors up; later calls reuse them).
    """
    names = names_of(robot)
    per_model = _ADDRESSES.setdefault(model, {})
    adr = per_model.get(names)
    if adr is None:
        adr = per_model[names] = reading_addresses(model, names)
    return reading_of(float(time_s), data.sensordata[adr])  # fancy indexing copies


def standing_pose(model: mujoco.MjModel, data: mujoco.MjData, robot: Robot = None, *,
                  gait: GaitParams | None = None, config: ControllerConfig | None = None) -> None:
    """Reset ``data`` to the pose ``simulate()`` starts a walk from: at rest, the soles flat
    on z = 0 at the gait's step width, the CoM at the config's walking height above their
    centres, then ``mj_forward``. ``gait`` and ``config``: the ones the controller was given
    (defaults ``GaitParams()`` and, as the controller's, ``default_config(gait.mode)``);
    ``robot`` as in :func:`read_sensors`.
    """
    names = names_of(robot)
    joints = [require_id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in names.joints]
    qpos_adr = np.array([model.jnt_qposadr[j] for j in joints])
    gait = gait or GaitParams()
    pose = start_pose(model, gait, config or default_config(gait.mode), robot=names)
    put_at_rest(model, data, qpos_adr, *pose)
