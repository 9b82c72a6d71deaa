"""The simulated robot: MuJoCo stepped at the physics rate, driven by joint torques only.

The plant hands out :class:`SensorReading` objects (what the real robot measured) and takes
torque commands, held between control cycles. Ground truth (base pose, true CoM, contact
forces at each sole corner) is available through :meth:`MujocoPlant.truth`, for analysis
only; the controller is never given it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from compliant_walk.controller.interface.types import SensorReading
from compliant_walk.plant.actuators import CommandPath
from compliant_walk.plant.build import (
    TRUTH_COM_SENSOR,
    TRUTH_POS_SUFFIX,
    TRUTH_TOUCH_SUFFIX,
    PlantOptions,
    TerrainBuilder,
    build_plant_model,
)
from compliant_walk.plant.sensor_map import reading_addresses, reading_of
from compliant_walk.plant.sensors import SensorPath
from compliant_walk.plant.terrain import BOARD_HINGE
from compliant_walk.robot import as_slice, require_id
from compliant_walk.robot.adapter import robot_names
from compliant_walk.robot.description import TAEMU, RobotDescription


@dataclass(frozen=True)
class Push:
    """A force on the trunk: ``force_n`` (world) from ``start_s`` for ``duration_s``."""

    start_s: float
    duration_s: float
    force_n: tuple[float, float, float]


def push_force(pushes: tuple[Push, ...], t: float) -> np.ndarray:
    """(3,) the sum of the ``pushes`` acting at time ``t`` [s] (from start_s, before its end) [N, world]."""
    force = np.zeros(3)
    for push in pushes:
        if push.start_s <= t < push.start_s + push.duration_s:
            force += push.force_n
    return force


@dataclass
class Truth:
    """Simulator state for analysis, world frame [m, N]."""

    com: np.ndarray
    base_pos: np.ndarray
    base_quat: np.ndarray
    corner_pos: np.ndarray       # (8, 3)
    corner_force_n: np.ndarray   # (8,) normal contact force at each sole corner [N]
    cop: np.ndarray              # (3,) centre of the corner forces, NaN without contact


_ONES8 = np.ones(8)
# ``sensordata[MujocoPlant.truth_at]``: normal force at each sole corner (8) [N], the true CoM (3)
# and the sole corners' positions (8 x 3) [m], world frame
TRUTH_FORCE, TRUTH_COM, TRUTH_CORNERS = slice(0, 8), slice(8, 11), slice(11, 35)
_NAN3 = np.full(3, np.nan)
_NAN3.flags.writeable = False
#: Called before every physics step with the model and data; adds external forces to
#: ``data.xfrc_applied`` (which the plant zeroes first), e.g. the viewer's mouse perturbation.
Disturbance = Callable[[mujoco.MjModel, mujoco.MjData], None]


def put_at_rest(model: mujoco.MjModel, data: mujoco.MjData, qpos_adr: np.ndarray, joint_pos_rad: np.ndarray,
                base_pos_m: np.ndarray, base_quat_wxyz: np.ndarray) -> None:
    """Reset ``data`` and place the robot at rest in the given pose: the joints at
    ``qpos_adr`` (in the robot's joint order), the free base, and a rocker board, if the
    model has one, on its near limit; then ``mj_forward``, so the sensors read the pose."""
    mujoco.mj_resetData(model, data)
    data.qpos[:3] = base_pos_m
    data.qpos[3:7] = base_quat_wxyz
    data.qpos[qpos_adr] = joint_pos_rad
    hinge = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, BOARD_HINGE)
    if hinge >= 0:
        data.qpos[model.jnt_qposadr[hinge]] = model.jnt_range[hinge][0]
    mujoco.mj_forward(model, data)


class MujocoPlant:
    """MuJoCo model + data of the robot on its terrain."""

    def __init__(self, options: PlantOptions | None = None, terrain: TerrainBuilder | None = None,
                 pushes: tuple[Push, ...] = (), robot: RobotDescription = TAEMU):
        """``robot``: the robot's description (the shipped TaeMu by default)."""
        options = options or PlantOptions()
        self.options = options
        self.model = build_plant_model(options, terrain, robot)
        self.names = names = robot_names(robot)
        self.data = mujoco.MjData(self.model)
        self.pushes = pushes
        self.rng = np.random.default_rng(options.sim.seed)
        m, obj = self.model, mujoco.mjtObj
        sensor = lambda n: m.sensor_adr[require_id(m, obj.mjOBJ_SENSOR, n)]  # noqa: E731
        self._reading_adr = reading_addresses(m, names)  # one gather of sensordata per reading
        self.trunk_id = require_id(m, obj.mjOBJ_BODY, names.trunk_body)
        self.corner_sites = np.array([require_id(m, obj.mjOBJ_SITE, s) for s in names.corner_sites])
        # the plant-only truth sensors, side by side in sensordata: TRUTH_* cut them apart
        truth = np.concatenate([[sensor(c + TRUTH_TOUCH_SUFFIX) for c in names.corner_sites],
                                sensor(TRUTH_COM_SENSOR) + np.arange(3),
                                *[sensor(c + TRUTH_POS_SUFFIX) + np.arange(3) for c in names.corner_sites]])
        self.truth_at = as_slice(truth)
        self.foot_ids = [require_id(m, obj.mjOBJ_BODY, names.foot_body[s]) for s in ('left', 'right')]
        joints = [require_id(m, obj.mjOBJ_JOINT, j) for j in names.joints]
        self.qpos_adr = np.array([m.jnt_qposadr[j] for j in joints])
        dofs = np.array([m.jnt_dofadr[j] for j in joints])
        # slices when contiguous (they are in the shipped model): cheaper to read every cycle
        self.joint_qpos = as_slice(self.qpos_adr)
        self.joint_dofs = as_slice(dofs)
        self.motor_ids = np.array([require_id(m, obj.mjOBJ_ACTUATOR, a) for a in names.motors])
        self.motors = as_slice(self.motor_ids)
        self.last_step_ns = 0
        self.sensors = SensorPath(options, self.rng)  # noise, quantisation, biases, delay
        self.commands = CommandPath(options, m, self.data, self.motors)  # torque noise, delay
        self._direct = self.commands.noise == 0 and not self.commands.delay_steps
        # views, read or written every cycle: MjData's buffers live as long as it does
        self._trunk_pose, self._ctrl = self.data.qpos[:7], self.data.ctrl
        hinge = mujoco.mj_name2id(m, obj.mjOBJ_JOINT, BOARD_HINGE)
        self.board_qpos_adr = int(m.jnt_qposadr[hinge]) if hinge >= 0 else None
        self.disturbance: Disturbance | None = None  # see step()

    @property
    def time_s(self) -> float:
        return float(self.data.time)

    def reset(self, joint_pos_rad: np.ndarray, base_pos_m: np.ndarray, base_quat_wxyz: np.ndarray) -> None:
        """Place the robot at rest in the given pose."""
        put_at_rest(self.model, self.data, self.qpos_adr, joint_pos_rad, base_pos_m, base_quat_wxyz)
        self.commands.reset()
        self.sensors.samples.clear()

    def board_angle_deg(self) -> float:
        """Rocker board tilt [deg] (NaN without a board): simulator state, for analysis only."""
        if self.board_qpos_adr is None:
            return float("nan")
        return math.degrees(float(self.data.qpos[self.board_qpos_adr]))

    def read_sensors(self) -> SensorReading:
        """The robot's own sensors, as ``plant/sensors.py`` models them (noise, quantisation,
        biases, a delay of whole cycles); stamped with the current time, so a delayed reading
        holds values ``sensor_delay_cycles`` cycles old. The reading owns its arrays (views of
        one fresh copy), so nothing in it aliases the plant's MjData."""
        # fancy indexing copies; plant/sensor_map.py cuts the copy into the reading's arrays
        return reading_of(float(self.data.time), self.sensors(self.data.sensordata[self._reading_adr]))

    def apply_torques(self, torque_nm: np.ndarray) -> None:
        """Command joint torques (held until the next call); clipped by the motors' limits,
        with the scenario's torque noise and delay (``plant/actuators.py``)."""
        if self._direct:
            self._ctrl[self.motors] = torque_nm
        else:
            self.commands.command(torque_nm)

    def step(self, n_steps: int = 1) -> None:
        """Advance the physics ``n_steps`` steps (one control period), applying any push.

        Pushes are applied at the resolution of a call (the control period, 2 ms).
        ``last_step_ns`` keeps the wall time of the physics alone. With a ``disturbance``
        set, the physics runs one step at a time: before each, ``xfrc_applied`` is zeroed,
        the push (if any) put back on the trunk and the disturbance called.
        """
        if self.disturbance is not None:
            self._step_disturbed(n_steps, self.disturbance)
            return
        if self.pushes:
            self._apply_pushes()
        t0 = time.perf_counter_ns()
        if self._direct:
            mujoco.mj_step(self.model, self.data, n_steps)
        else:
            self.commands.advance(n_steps)
        self.last_step_ns = time.perf_counter_ns() - t0

    def _step_disturbed(self, n_steps: int, disturbance: Disturbance) -> None:
        m, d = self.model, self.data
        push = self._push_force(d.time) if self.pushes else None
        t0 = time.perf_counter_ns()
        for _ in range(n_steps):
            d.xfrc_applied[:] = 0.0
            if push is not None:
                d.xfrc_applied[self.trunk_id, :3] = push
            disturbance(m, d)
            if self._direct:
                mujoco.mj_step(m, d)
            else:
                self.commands.advance(1)
        self.last_step_ns = time.perf_counter_ns() - t0

    def applied_torques(self) -> np.ndarray:
        """Torques the actuators delivered last physics step [N m] (after noise, delay and lag)."""
        return self.data.actuator_force[self.motor_ids]  # fancy indexing copies

    def _push_force(self, t: float) -> np.ndarray:
        return push_force(self.pushes, t)

    def _apply_pushes(self) -> None:
        self.data.xfrc_applied[self.trunk_id, :3] = self._push_force(self.data.time)

    def trunk_pose(self) -> list[float]:
        """True trunk position and orientation (quaternion wxyz), as floats: simulator
        state, for analysis and the fall check only."""
        return self._trunk_pose.tolist()

    def foot_rotations(self) -> np.ndarray:
        """(2, 3, 3) true orientation of the left and right foot (analysis only)."""
        return self.data.xmat[self.foot_ids].reshape(2, 3, 3)

    def truth(self) -> Truth:
        """Ground truth for analysis (never for the controller), from the plant-only truth
        sensors that MuJoCo evaluates inside mj_step (see ``build.add_truth_sensors``)."""
        d = self.data
        sensed = d.sensordata[self.truth_at].copy()
        force, corners = sensed[TRUTH_FORCE], sensed[TRUTH_CORNERS].reshape(8, 3)
        total = float(force @ _ONES8)
        cop = force @ corners / total if total > 1e-6 else _NAN3
        base = d.qpos[:7].copy()
        return Truth(com=sensed[TRUTH_COM], base_pos=base[:3], base_quat=base[3:], corner_pos=corners,
                     corner_force_n=force, cop=cop)
