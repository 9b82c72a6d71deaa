"""Build the plant's MjModel: the robot of the scenario's description (TaeMu as shipped by
default), changed only as the scenario's ``[plant]`` section says, plus the terrain. The
controller never sees this model.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import mujoco
import numpy as np

from compliant_walk.plant.ground import OwnContact
from compliant_walk.robot import require_id
from compliant_walk.robot.adapter import robot_names, robot_spec
from compliant_walk.robot.description import TAEMU, RobotDescription
from compliant_walk.robot.robot_names import RobotNames
from compliant_walk.scenarios.schema import PlantSpec, SimSpec

TerrainBuilder = Callable[[mujoco.MjSpec], None]


@dataclass(frozen=True)
class PlantOptions:
    """How the simulated robot differs from the shipped model (the controller is not told),
    and its timing: the scenario's ``[plant]`` and ``[sim]`` tables as they are, so every
    value, its unit, range and validation are declared once (scenarios/schema.py).

    Attributes:
        plant: mass, CoM, friction coefficient, noise, biases, delays, actuator lag, joint
            friction, link masses and contact stiffness (:class:`PlantSpec`).
        sim: the physics step, the control period (one :meth:`MujocoPlant.read_sensors`
            and :meth:`MujocoPlant.step` per period; the unit of ``sensor_delay_s``) and the
            seed of the sensor noise (and, through streams of their own, of the torque noise
            and the link masses) (:class:`SimSpec`).
    """

    plant: PlantSpec = field(default_factory=PlantSpec)
    sim: SimSpec = field(default_factory=SimSpec)

    def __post_init__(self) -> None:
        for name, value, cls in (("plant", self.plant, PlantSpec), ("sim", self.sim, SimSpec)):
            if not isinstance(value, cls):
                raise TypeError(f"PlantOptions.{name} must be a {cls.__name__}, got {type(value).__name__}")

    @property
    def torque_delay_steps(self) -> int:
        """``plant.torque_delay_s`` in physics steps, rounded up."""
        return whole_periods(self.plant.torque_delay_s, self.sim.physics_dt)

    @property
    def sensor_delay_cycles(self) -> int:
        """``plant.sensor_delay_s`` in control periods, rounded up."""
        return whole_periods(self.plant.sensor_delay_s, self.sim.control_period)


ROUNDING_TOL = 1e-9  # a delay within this fraction of a whole number of periods is that number


def whole_periods(delay_s: float, period_s: float) -> int:
    """``delay_s`` in whole periods, rounded up (0.0021 s of 0.002 s periods: 2)."""
    return max(0, math.ceil(delay_s / period_s - ROUNDING_TOL))


#: Per-link mass factors are drawn within this many stds of 1 (so never below 0.1 at the largest std).
MASS_NOISE_CLIP_STD = 3.0
MASS_NOISE_STREAM = 1  # the stream of ``seed`` that draws the link masses (the sensor noise is seed alone)


def build_plant_model(options: PlantOptions, terrain: TerrainBuilder | None = None,
                      robot: RobotDescription = TAEMU) -> mujoco.MjModel:
    """Compile robot + terrain and apply the plant changes (``options.plant``)."""
    p = options.plant
    spec = robot_spec(robot)
    names = robot_names(robot)
    add_truth_sensors(spec, names)
    if p.torque_bandwidth_hz > 0:
        add_torque_lag(spec, p.torque_bandwidth_hz)
    if terrain is not None:
        terrain(spec)
    model = spec.compile()
    model.opt.timestep = options.sim.physics_dt
    robot_bodies = _robot_bodies(model, names)
    model.body_mass[robot_bodies] *= p.mass_scale
    model.body_inertia[robot_bodies] *= p.mass_scale
    trunk = require_id(model, mujoco.mjtObj.mjOBJ_BODY, names.trunk_body)
    model.body_ipos[trunk] += np.asarray(p.com_offset)
    own = OwnContact.of(model)  # the terrain's patches keep their own friction and stiffness
    model.geom_friction[:, 0] = p.friction  # the coefficient of every contact pair
    for i in range(model.neq):
        if mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_EQUALITY, i).startswith("lock_"):
            model.eq_active0[i] = p.lock_hip_yaw
    if p.link_mass_noise > 0:
        rng = np.random.default_rng((options.sim.seed, MASS_NOISE_STREAM))
        clip = MASS_NOISE_CLIP_STD * p.link_mass_noise
        factor = 1.0 + np.clip(rng.normal(0.0, p.link_mass_noise, len(robot_bodies)), -clip, clip)
        model.body_mass[robot_bodies] *= factor
        model.body_inertia[robot_bodies] *= factor[:, None]
    if p.joint_friction > 0:
        dofs = [model.jnt_dofadr[require_id(model, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in names.joints]
        model.dof_frictionloss[dofs] = p.joint_friction
    if p.ground_stiffness is not None:
        # both sides of every contact pair: MuJoCo mixes the two geoms' solref by solmix
        touching = (model.geom_contype != 0) | (model.geom_conaffinity != 0)
        model.geom_solref[touching, 0] = p.ground_stiffness
    own.restore(model)
    # derived constants (body_subtreemass, which mj_comPos's CoM and the subtreecom sensor
    # use, and the rest) are computed at compile time: recompute them for the changed masses
    mujoco.mj_setConst(model, mujoco.MjData(model))
    return model


def add_torque_lag(spec: mujoco.MjSpec, bandwidth_hz: float) -> None:
    """Every motor delivers its command through a first-order lag of time constant
    1 / (2 pi bandwidth): MuJoCo's exact filter dynamics (``act`` integrated in closed form
    each physics step), the force taken from the updated ``act`` (``actearly``), so the
    delivered torque after k steps of a constant command u from 0 is u (1 - exp(-k dt / tau))."""
    tau = 1.0 / (2.0 * math.pi * bandwidth_hz)
    for actuator in spec.actuators:
        actuator.dyntype = mujoco.mjtDyn.mjDYN_FILTEREXACT
        actuator.dynprm[0] = tau
        actuator.actearly = True


TRUTH_TOUCH_SUFFIX = "_truth_touch"
TRUTH_COM_SENSOR = "truth_com"
TRUTH_POS_SUFFIX = "_truth_pos"
TOUCH_RADIUS_M = 0.02  # around each corner sphere (radius 0.01 m): takes in its contacts


def add_truth_sensors(spec: mujoco.MjSpec, names: RobotNames) -> None:
    """Ground-truth sensors of the plant only (the robot has no sole sensors): a touch
    sensor around each sole corner (normal contact force), the true whole-body CoM, and the
    position of each sole corner site (a copy of its ``site_xpos``), in this order, so they
    lie side by side in ``sensordata``.

    MuJoCo computes them in C inside mj_step, which keeps the per-cycle ground truth cheap:
    one slice of ``sensordata`` holds all of it.
    """
    geoms = {g.name: g for g in spec.geoms}
    for corner, site_name in zip(names.corner_geoms, names.corner_sites, strict=True):
        geom = geoms[corner]
        site = geom.parent.add_site(name=site_name + TRUTH_TOUCH_SUFFIX, pos=list(geom.pos),
                                    size=[TOUCH_RADIUS_M, 0, 0], group=5)
        spec.add_sensor(name=site.name, type=mujoco.mjtSensor.mjSENS_TOUCH, objtype=mujoco.mjtObj.mjOBJ_SITE,
                        objname=site.name)
    spec.add_sensor(name=TRUTH_COM_SENSOR, type=mujoco.mjtSensor.mjSENS_SUBTREECOM, objtype=mujoco.mjtObj.mjOBJ_BODY,
                    objname=names.trunk_body)
    for site_name in names.corner_sites:
        spec.add_sensor(name=site_name + TRUTH_POS_SUFFIX, type=mujoco.mjtSensor.mjSENS_FRAMEPOS,
                        objtype=mujoco.mjtObj.mjOBJ_SITE, objname=site_name)


def _robot_bodies(model: mujoco.MjModel, names: RobotNames) -> np.ndarray:
    """Ids of the trunk and every body below it."""
    trunk = require_id(model, mujoco.mjtObj.mjOBJ_BODY, names.trunk_body)
    ids = [b for b in range(model.nbody) if _has_ancestor(model, b, trunk)]
    return np.array(ids)


def _has_ancestor(model: mujoco.MjModel, body: int, ancestor: int) -> bool:
    while body > 0:
        if body == ancestor:
            return True
        body = model.body_parentid[body]
    return False
