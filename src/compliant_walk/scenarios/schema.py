"""What a scenario is: gait, terrain, plant deviations, pushes, simulation settings, gains.

Every parameter is a frozen-dataclass field with a unit, a valid range and a default (the
paper's values, flat ground, a perfect plant), so a scenario file states only what differs.
Instances validate themselves; :mod:`compliant_walk.scenarios.loader` builds them from TOML.

The TOML ``[gait]`` keys are shorter than the :class:`GaitParams` field names (no unit
suffix); :data:`GAIT_KEYS` maps one onto the other.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass

from compliant_walk.controller.params.config import ControllerConfig, GaitParams
from compliant_walk.controller.params.gait_region import check_fast_controller
from compliant_walk.controller.params.modes import GaitMode
from compliant_walk.controller.params.presets import MODE_GAIT
from compliant_walk.controller.params.robot_defaults import robot_defaults
from compliant_walk.controller.params.robot_size import com_height_range_m
from compliant_walk.errors import ConfigError
from compliant_walk.params import describe_range, param
from compliant_walk.robot.description import TAEMU, RobotDescription
from compliant_walk.scenarios.terrain import TerrainSpec, validate_fields

#: TOML key of ``[gait]`` -> field of :class:`GaitParams`.
GAIT_KEYS: dict[str, str] = {
    "mode": "mode",
    "steps": "steps",
    "step_length": "step_length_m",
    "step_width": "step_width_m",
    "lift_height": "lift_height_m",
    "double_support": "double_support_s",
    "single_support": "single_support_s",
    "goal": "goal",
    "turn_step": "turn_step_deg",
}

#: The step values of each mode that differ from the static gait's, by TOML key (declared in
#: controller/params/presets.py; values a file sets explicitly win).
MODE_DEFAULTS: dict[GaitMode, dict[str, float]] = {
    mode: {key: values[field] for key, field in GAIT_KEYS.items() if field in values}
    for mode, values in MODE_GAIT.items() if values}
QUASI_DYNAMIC_DEFAULTS = MODE_DEFAULTS[GaitMode.QUASI_DYNAMIC]
DYNAMIC_DEFAULTS = MODE_DEFAULTS[GaitMode.DYNAMIC]

#: Top-level keys of a scenario file.
TOP_LEVEL_KEYS = ("name", "description", "gait", "terrain", "plant", "push", "command", "sim", "controller", "robot")

NAME_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")
#: Longest simulated time of a run [s], set by sim.duration or by the gait plan (10 h).
MAX_RUN_S = 36000.0


@dataclass(frozen=True)
class PlantSpec:
    """Differences of the simulated robot from the controller's model; the controller is not told."""

    mass_scale: float = param(1.0, lo=0.5, hi=2.0, doc="multiplies every link mass of the plant")
    com_offset: tuple = param((0.0, 0.0, 0.0), lo=-0.1, hi=0.1, length=3, unit="m",
                              doc="shift of the trunk's centre of mass, trunk frame x, y, z")
    friction: float = param(1.0, lo=0.0, lo_open=True, hi=3.0,
                            doc="sliding friction coefficient of the sole on the ground (and of every other "
                                "contact: each geom's sliding friction is set to it, not multiplied)")
    joint_noise: float = param(0.0, lo=0.0, hi=0.05, unit="rad", doc="std of the encoder noise")
    gyro_noise: float = param(0.0, lo=0.0, hi=1.0, unit="rad/s", doc="std of the gyro noise")
    lock_hip_yaw: bool = param(True, doc="lock both hip-yaw joints, as in the paper's walking experiments")
    torque_bandwidth_hz: float = param(0.0, lo=0.0, hi=1000.0, unit="Hz",
                                       doc="first-order lag of every delivered torque, as a hydraulic servo "
                                           "(time constant 1/(2 pi f), per physics step); 0: none")
    torque_delay_s: float = param(0.0, lo=0.0, hi=0.1, unit="s",
                                  doc="transport delay of the torque command, rounded up to whole sim.physics_dt")
    torque_noise: float = param(0.0, lo=0.0, hi=50.0, unit="N m",
                                doc="std of noise on each torque command, drawn once per control cycle")
    sensor_delay_s: float = param(0.0, lo=0.0, hi=0.1, unit="s",
                                  doc="age of every reading the controller gets, rounded up to whole "
                                      "sim.control_period (0.002 s: one cycle)")
    encoder_resolution: float = param(0.0, lo=0.0, hi=0.01, unit="rad",
                                      doc="quantisation step of the joint angles; 0: none")
    gyro_bias: tuple = param((0.0, 0.0, 0.0), lo=-0.5, hi=0.5, length=3, unit="rad/s",
                             doc="constant gyro bias, trunk frame x, y, z (one number: the same on all three)")
    imu_tilt_bias_deg: tuple = param((0.0, 0.0), lo=-10.0, hi=10.0, length=2, unit="deg",
                                     doc="roll, pitch error of the IMU orientation, about world x then y")
    joint_friction: float = param(0.0, lo=0.0, hi=50.0, unit="N m",
                                  doc="Coulomb friction on each of the 12 leg joints (MuJoCo frictionloss)")
    link_mass_noise: float = param(0.0, lo=0.0, hi=0.3,
                                   doc="relative std of a random factor on each link's mass and inertia, "
                                       "seeded by sim.seed, clipped to 3 std")
    ground_stiffness: float | None = param(None, lo=0.002, hi=0.2, unit="s",
                                           doc="MuJoCo solref time constant of the sole/ground contacts, "
                                               "at least 2 sim.physics_dt (smaller: stiffer); unset: 0.02")

    def __post_init__(self) -> None:
        if isinstance(self.gyro_bias, int | float) and not isinstance(self.gyro_bias, bool):
            object.__setattr__(self, "gyro_bias", (self.gyro_bias,) * 3)
        validate_fields(self, "plant.")


@dataclass(frozen=True)
class PushSpec:
    """A constant external force on the trunk over a time window (TOML ``[[push]]``, zero or more)."""

    start: float = param(0.0, lo=0.0, hi=1e6, unit="s", doc="time the push begins (required in a file)")
    duration: float = param(0.1, lo=0.0, lo_open=True, hi=5.0, unit="s", doc="how long the push lasts")
    force: tuple = param((0.0, 0.0, 0.0), lo=-2000.0, hi=2000.0, length=3, unit="N",
                         doc="force on the trunk, world frame x, y, z (required in a file)")
    known: bool = param(False, doc="tell the dynamic gait's controller the force while it lasts "
                                   "(known_external_force): an oracle, the upper bound of a push observer")

    def __post_init__(self) -> None:
        validate_fields(self, "push.")

    @property
    def end(self) -> float:
        """Time the push ends [s]."""
        return self.start + self.duration


#: Keys a ``[[push]]`` table must state (a push without them would silently do nothing).
PUSH_REQUIRED = ("start", "force")


@dataclass(frozen=True)
class CommandSpec:
    """A velocity command to the dynamic gait from ``time`` on (TOML ``[[command]]``, zero or
    more, in time order; the controller's ``command(vx_m_s, vy_m_s, yaw_rate_deg_s)``)."""

    time: float = param(0.0, lo=0.0, hi=MAX_RUN_S, unit="s", doc="time the command is given (required in a file)")
    velocity: tuple = param((0.0, 0.0, 0.0), lo=-180.0, hi=180.0, length=3, unit="m/s, m/s, deg/s",
                            doc="vx forward, vy left [m/s] and the yaw rate [deg/s, counter-clockwise], in the "
                                "robot's heading frame; all 0: stop, standing on both feet (required in a file; the "
                                "gait's limits: docs/design.md, 'Velocity commands')")

    def __post_init__(self) -> None:
        validate_fields(self, "command.")


#: Keys a ``[[command]]`` table must state.
COMMAND_REQUIRED = ("time", "velocity")

CONTROL_PERIOD_TOL_S = 1e-9


@dataclass(frozen=True)
class SimSpec:
    """Integration and timing settings."""

    physics_dt: float = param(0.001, lo=0.0, lo_open=True, hi=0.002, unit="s", doc="MuJoCo time step")
    control_period: float = param(0.002, lo=0.001, hi=0.01, unit="s",
                                  doc="controller cycle; an integer multiple of physics_dt")
    seed: int = param(0, lo=0, hi=2**32 - 1, doc="seed of the sensor-noise generator")
    duration: float | None = param(None, lo=0.0, lo_open=True, hi=MAX_RUN_S, unit="s",
                                   doc="simulated time; unset: the length of the gait plan (which must "
                                       "also end within this range)")

    def __post_init__(self) -> None:
        validate_fields(self, "sim.")
        ratio = self.control_period / self.physics_dt
        n = round(ratio)
        if n < 1 or abs(self.control_period - n * self.physics_dt) > CONTROL_PERIOD_TOL_S:
            raise ConfigError(f"{self.control_period!r} is not an integer multiple of sim.physics_dt = "
                              f"{self.physics_dt!r} (within {CONTROL_PERIOD_TOL_S:g} s); valid range "
                              f"{describe_range(_field(SimSpec, 'control_period').metadata)}, a multiple of physics_dt",
                              key="sim.control_period")

    @property
    def substeps(self) -> int:
        """Physics steps per control cycle."""
        return round(self.control_period / self.physics_dt)


@dataclass(frozen=True)
class Scenario:
    """One complete, validated experiment description.

    Attributes:
        name: short identifier, used in output directory names.
        description: one line for humans.
        gait: the offline walking pattern; unset: the static gait's defaults on ``robot``.
        terrain: the ground (plant only).
        plant: plant deviations from the controller's model (plant only).
        pushes: external pushes on the trunk, in file order.
        commands: velocity commands to the dynamic gait, in time order (the walk then lasts
            ``sim.duration``; the loader checks them against the gait's limits).
        sim: integration and timing settings.
        controller: gains and shaping constants; unset: the defaults of the gait's mode on
            ``robot`` (controller/params/robot_defaults.py), as a scenario file without a
            ``[controller]`` table gets.
        robot: the robot's description (``[robot] model``; the shipped TaeMu by default).
        source: the TOML file it came from, or None when built in Python.
    """

    name: str
    description: str = ""
    gait: GaitParams | None = None
    terrain: TerrainSpec = dataclasses.field(default_factory=TerrainSpec)
    plant: PlantSpec = dataclasses.field(default_factory=PlantSpec)
    pushes: tuple[PushSpec, ...] = ()
    commands: tuple[CommandSpec, ...] = ()
    sim: SimSpec = dataclasses.field(default_factory=SimSpec)
    controller: ControllerConfig | None = None
    source: str | None = None
    robot: RobotDescription = TAEMU

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not NAME_PATTERN.match(self.name):
            raise ConfigError(f"{self.name!r} is not a valid name; use letters, digits, '.', '_' and '-', "
                              "starting with a letter or digit", key="name", source=self.source)
        if not isinstance(self.description, str):
            raise ConfigError(f"expected a string, got {self.description!r}", key="description", source=self.source)
        object.__setattr__(self, "pushes", tuple(self.pushes))
        object.__setattr__(self, "commands", tuple(self.commands))
        if not isinstance(self.robot, RobotDescription):
            raise TypeError(f"Scenario.robot must be a RobotDescription, got {type(self.robot).__name__}")
        if self.gait is None:
            defaults = robot_defaults(self.robot)
            object.__setattr__(self, "gait", GaitParams(**defaults.gait, region=defaults.region))
        if self.controller is None and isinstance(self.gait, GaitParams):
            defaults = robot_defaults(self.robot, self.gait.mode).controller
            object.__setattr__(self, "controller", ControllerConfig.from_flat(defaults))
        for key, value, cls in (("gait", self.gait, GaitParams), ("terrain", self.terrain, TerrainSpec),
                                ("plant", self.plant, PlantSpec), ("sim", self.sim, SimSpec),
                                ("controller", self.controller, ControllerConfig)):
            if not isinstance(value, cls):
                raise TypeError(f"Scenario.{key} must be a {cls.__name__}, got {type(value).__name__}")
        for push in self.pushes:
            if not isinstance(push, PushSpec):
                raise TypeError(f"Scenario.pushes must hold PushSpec, got {type(push).__name__}")
            if push.known and self.gait.mode is not GaitMode.DYNAMIC:
                raise ConfigError(f"a known push is told to the dynamic gait's DCM law; this scenario walks the "
                                  f"{self.gait.mode} gait (valid here: false)", key="push.known", source=self.source)
        self.controller.check_mode(self.gait.mode, source=self.source)
        check_fast_controller(self.gait, self.controller, source=self.source)
        self._check_commands()
        self._check_turning()
        lo, hi = com_height_range_m(self.robot)
        if not lo <= self.controller.com_plan.height_m <= hi:
            raise ConfigError(f"{self.controller.com_plan.height_m!r} is out of range for the robot {self.robot.name}; "
                              f"valid range [{lo:g}, {hi:g}] m", key="controller.com_height_m", source=self.source)
        stiffness = self.plant.ground_stiffness
        if stiffness is not None and stiffness < 2.0 * self.sim.physics_dt - 1e-12:
            raise ConfigError(f"{stiffness!r} is below 2 sim.physics_dt = {2.0 * self.sim.physics_dt!r} s "
                              "(MuJoCo would clamp it); valid range "
                              f"{describe_range(_field(PlantSpec, 'ground_stiffness').metadata)}, at least "
                              "2 sim.physics_dt", key="plant.ground_stiffness", source=self.source)

    def _check_turning(self) -> None:
        """The controller drives the hip yaws where the plant leaves them free (TaeMu's legs:
        the closed-form swing IK with the hip yaw; docs/design.md, "Turning"); a goal's yaw
        needs them free."""
        drive = not self.plant.lock_hip_yaw and self.robot == TAEMU
        if self.controller.torques.drive_hip_yaw != drive:
            torques = dataclasses.replace(self.controller.torques, drive_hip_yaw=drive)
            object.__setattr__(self, "controller", dataclasses.replace(self.controller, torques=torques))
        if not self.gait.turns:
            return
        yaws = ", ".join(f"{w[2]:g}" for w in self.gait.route)
        if self.plant.lock_hip_yaw:
            raise ConfigError(f"yaw {yaws} deg: turning needs the hip-yaw joints, and plant.lock_hip_yaw = true "
                              "locks them; set [plant] lock_hip_yaw = false to turn, or valid yaw here: 0",
                              key="gait.goal", source=self.source)
        if self.robot != TAEMU:
            raise ConfigError(f"yaw {yaws} deg: turning is driven on the shipped TaeMu model only, not on "
                              f"{self.robot.name!r} (its swing IK does not drive the hip yaw); valid yaw here: 0",
                              key="gait.goal", source=self.source)

    def _check_commands(self) -> None:
        """A schedule of commands: the dynamic gait, no plan of its own (no steps, no goal), a
        ``sim.duration``, times in order within it, a yaw rate only with the hip yaws free."""
        if not self.commands:
            return
        for spec in self.commands:
            if not isinstance(spec, CommandSpec):
                raise TypeError(f"Scenario.commands must hold CommandSpec, got {type(spec).__name__}")
        src = self.source
        if self.gait.mode is not GaitMode.DYNAMIC:
            raise ConfigError(f'the {self.gait.mode} gait walks its offline plan; velocity commands steer the dynamic '
                              'gait: valid with [[command]]: mode = "dynamic"', key="gait.mode", source=src)
        if self.gait.steps != 0 or self.gait.goal is not None:
            raise ConfigError(f"steps = {self.gait.steps}{' and a goal' if self.gait.goal is not None else ''} with a "
                              "[[command]] schedule: the commands plan the steps; leave steps and goal out",
                              key="gait.steps" if self.gait.goal is None else "gait.goal", source=src)
        if not self.sim.duration:
            raise ConfigError("required with a [[command]] schedule: the walk lasts until sim.duration [s]; valid "
                              f"range {describe_range(_field(SimSpec, 'duration').metadata)}", key="sim.duration",
                              source=src)
        last = -1.0
        for i, spec in enumerate(self.commands):
            if spec.time <= last or spec.time >= self.sim.duration:
                raise ConfigError(f"{spec.time!r} s: the commands' times increase and lie within the run; valid: "
                                  f"({last:g}, {self.sim.duration:g}) s", key=f"command[{i}].time", source=src)
            last = spec.time
            if spec.velocity[2] != 0.0 and self.plant.lock_hip_yaw:
                raise ConfigError(f"yaw rate {spec.velocity[2]!r} deg/s: turning needs the hip-yaw joints, and "
                                  "plant.lock_hip_yaw = true locks them; set [plant] lock_hip_yaw = false, or valid "
                                  "yaw rate here: 0", key=f"command[{i}].velocity", source=src)

    def with_steps(self, steps: int) -> Scenario:
        """A copy with ``gait.steps`` replaced.

        Raises:
            ConfigError: ``steps`` is not an integer in the valid range (key ``gait.steps``).
        """
        return dataclasses.replace(self, gait=dataclasses.replace(self.gait, steps=steps))


def _field(cls: type, name: str) -> dataclasses.Field:
    return next(f for f in dataclasses.fields(cls) if f.name == name)


def gait_field(toml_key: str) -> dataclasses.Field:
    """The :class:`GaitParams` field behind a TOML ``[gait]`` key."""
    return _field(GaitParams, GAIT_KEYS[toml_key])
