"""Build the plant's MjModel: the robot as shipped, changed only as the scenario's
``[plant]`` section says, plus the terrain. The controller never sees this model.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from compliant_walk.robot import names, require_id, robot_xml_path

TerrainBuilder = Callable[[mujoco.MjSpec], None]


@dataclass(frozen=True)
class PlantOptions:
    """How the simulated robot differs from the shipped model (the controller is not told).

    Attributes:
        mass_scale: multiplies every robot link's mass and inertia.
        com_offset_m: (3,) shift of the trunk's centre of mass [m].
        friction: multiplies the sliding friction of every geom.
        joint_noise_rad: std of encoder noise [rad].
        gyro_noise_rad_s: std of gyro noise [rad/s].
        lock_hip_yaw: lock both hip-yaw joints (the paper's walking set-up).
        physics_dt_s: physics time step [s].
        seed: seed of the sensor-noise generator.
    """

    mass_scale: float = 1.0
    com_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    friction: float = 1.0
    joint_noise_rad: float = 0.0
    gyro_noise_rad_s: float = 0.0
    lock_hip_yaw: bool = True
    physics_dt_s: float = 0.001
    seed: int = 0


def build_plant_model(options: PlantOptions, terrain: TerrainBuilder | None = None) -> mujoco.MjModel:
    """Compile robot + terrain and apply the plant changes."""
    spec = mujoco.MjSpec.from_file(str(robot_xml_path()))
    add_truth_sensors(spec)
    if terrain is not None:
        terrain(spec)
    model = spec.compile()
    model.opt.timestep = options.physics_dt_s
    robot_bodies = _robot_bodies(model)
    model.body_mass[robot_bodies] *= options.mass_scale
    model.body_inertia[robot_bodies] *= options.mass_scale
    trunk = require_id(model, mujoco.mjtObj.mjOBJ_BODY, names.TRUNK_BODY)
    model.body_ipos[trunk] += np.asarray(options.com_offset_m)
    model.geom_friction[:, 0] *= options.friction
    for i in range(model.neq):
        if mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_EQUALITY, i).startswith("lock_"):
            model.eq_active0[i] = options.lock_hip_yaw
    return model


TRUTH_TOUCH_SUFFIX = "_truth_touch"
TRUTH_COM_SENSOR = "truth_com"
TRUTH_POS_SUFFIX = "_truth_pos"
TOUCH_RADIUS_M = 0.02  # around each corner sphere (radius 0.01 m): takes in its contacts


def add_truth_sensors(spec: mujoco.MjSpec) -> None:
    """Ground-truth sensors of the plant only (the robot has no sole sensors): a touch
    sensor around each sole corner (normal contact force), the true whole-body CoM, and the
    position of each sole corner site (a copy of its ``site_xpos``), in this order, so they
    lie side by side in ``sensordata``.

    MuJoCo computes them in C inside mj_step, which keeps the per-cycle ground truth cheap:
    one slice of ``sensordata`` holds all of it.
    """
    geoms = {g.name: g for g in spec.geoms}
    for corner, site_name in zip(names.CORNER_GEOMS, names.CORNER_SITES, strict=True):
        geom = geoms[corner]
        site = geom.parent.add_site(name=site_name + TRUTH_TOUCH_SUFFIX, pos=list(geom.pos),
                                    size=[TOUCH_RADIUS_M, 0, 0], group=5)
        spec.add_sensor(name=site.name, type=mujoco.mjtSensor.mjSENS_TOUCH, objtype=mujoco.mjtObj.mjOBJ_SITE,
                        objname=site.name)
    spec.add_sensor(name=TRUTH_COM_SENSOR, type=mujoco.mjtSensor.mjSENS_SUBTREECOM, objtype=mujoco.mjtObj.mjOBJ_BODY,
                    objname=names.TRUNK_BODY)
    for site_name in names.CORNER_SITES:
        spec.add_sensor(name=site_name + TRUTH_POS_SUFFIX, type=mujoco.mjtSensor.mjSENS_FRAMEPOS,
                        objtype=mujoco.mjtObj.mjOBJ_SITE, objname=site_name)


def _robot_bodies(model: mujoco.MjModel) -> np.ndarray:
    """Ids of the trunk and every body below it."""
    trunk = require_id(model, mujoco.mjtObj.mjOBJ_BODY, names.TRUNK_BODY)
    ids = [b for b in range(model.nbody) if _has_ancestor(model, b, trunk)]
    return np.array(ids)


def _has_ancestor(model: mujoco.MjModel, body: int, ancestor: int) -> bool:
    while body > 0:
        if body == ancestor:
            return True
        body = model.body_parentid[body]
    return False
