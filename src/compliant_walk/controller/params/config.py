"""Parameters of the controller: the gait plan (offline, flat ground) and the gains.

Defaults are the paper's walking parameters (section III) and gains tuned on the shipped
model. Every field states its unit and valid range; instances validate themselves.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from compliant_walk.controller.params.actuator_params import ActuatorParams
from compliant_walk.controller.params.com_params import ComPlanParams, ComRegulatorParams, ModelErrorParams
from compliant_walk.controller.params.contact_params import FloorReliefParams, ForceParams, LiftOffParams, TouchdownParams
from compliant_walk.controller.params.dcm_params import DcmParams, StepRecoveryParams
from compliant_walk.controller.params.flat_keys import FLAT_KEYS
from compliant_walk.controller.params.footsteps import swings_to_waypoints
from compliant_walk.controller.params.gait_region import GaitRegion, check_gait_region
from compliant_walk.controller.params.leg_params import EstimationParams, SwingParams, TorqueParams
from compliant_walk.controller.params.modes import GaitMode, choice
from compliant_walk.controller.params.presets import GAIT_MODES, controller_defaults, gait_defaults
from compliant_walk.errors import ConfigError
from compliant_walk.params import check_fields, check_value, describe_range, param

TURN_STEP_DEFAULT_DEG = 15.0  # the turn per swing toward a goal's yaw [deg] (docs/design.md, "Turning")
# the sharpest turn per swing accepted [deg]: 45 turns 90 and 180 deg in every mode (feet within 2.3 deg of the
# goal); 60 puts the swing foot 30 deg from the trunk, past the hip yaw's 28.6 deg: feet 8-22 deg off at 180 deg
TURN_STEP_MAX_DEG = 45.0


@dataclass(frozen=True)
class GaitParams:
    """The offline walking pattern, set as if the ground were flat (paper III).

    A step value left out (None) is the mode's default (controller/params/presets.py), so
    ``GaitParams(mode="dynamic")`` is the gait a scenario file's ``mode = "dynamic"`` gives.
    ``dataclasses.replace(gait, mode=...)`` keeps the values ``gait`` already has; a new
    ``GaitParams(mode=...)`` takes the other mode's.
    """

    mode: GaitMode = param(GaitMode.STATIC, choices=GAIT_MODES,
                      doc="static: CoM held over the stance foot; quasi-dynamic: III-C; dynamic: a DCM "
                          "reference tracked by a DCM law (docs/design.md, 'Dynamic walking (DCM)')")
    steps: int = param(10, lo=0, hi=10000, doc="number of swing steps; 0 stands in double support")
    # the ranges are the union over the modes of what walks; check_gait_region narrows them per mode.
    # Unset (None): the mode's default (controller/params/presets.py).
    step_length_m: float = param(None, lo=-0.2, hi=0.52, unit="m", doc="forward distance between successive footholds")
    step_width_m: float = param(None, lo=0.125, hi=0.45, unit="m", doc="lateral distance between the feet")
    lift_height_m: float = param(None, lo=0.03, hi=0.3, unit="m", doc="swing-foot lift above the planned ground")
    double_support_s: float = param(None, lo=0.1, hi=5.0, unit="s", doc="double support / CoM transfer time")
    single_support_s: float = param(None, lo=0.4, hi=5.0, unit="s", doc="single support / swing time")
    goal: tuple | None = param(None, lo=-180.0, hi=180.0, length=3, unit="m, m, deg",
                               doc="walk to x, y [m] (|x|, |y| <= 20) and turn to yaw [deg] (yaw != 0 needs "
                                   "[plant] lock_hip_yaw = false), in the start frame; or a list of such waypoints, "
                                   "reached in turn; footholds from the robot's own odometry; steps follow from it")
    turn_step_deg: float = param(TURN_STEP_DEFAULT_DEG, lo=1.0, hi=TURN_STEP_MAX_DEG, unit="deg",
                                 doc="the most a swing turns a foot in yaw past the other, turning toward a goal's yaw")
    #: the waypoints of ``goal = [[x, y, yaw], ...]`` (``goal`` is then the last); None: the goal alone
    waypoints: tuple | None = None
    #: the region of gait values checked (params/gait_region.py): the robot's; None: TaeMu's measured one
    region: GaitRegion | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "mode", choice(GaitMode, self.mode, "gait.mode"))  # "dynamic": GaitMode.DYNAMIC
        for name, value in gait_defaults(self.mode).items():  # the values left out: the mode's
            if getattr(self, name) is None:
                object.__setattr__(self, name, value)
        check_fields(self, "gait.")
        if self.goal is not None:
            check_goal(self)
        check_gait_region(self)  # per mode, and the combinations (controller/params/gait_region.py)

    @property
    def route(self) -> tuple[tuple[float, float, float], ...]:
        """The poses the walk goes through, in turn (x [m], y [m], yaw [deg]); empty without a goal."""
        if self.waypoints is not None:
            return tuple(self.waypoints)
        return () if self.goal is None else (tuple(self.goal),)

    @property
    def turns(self) -> bool:
        """Whether the walk turns (a waypoint's yaw is not 0)."""
        return any(w[2] != 0.0 for w in self.route)

    @property
    def cycle_s(self) -> float:
        """One step: a transfer and a swing [s]."""
        return self.double_support_s + self.single_support_s


GOAL_MAX_M = 20.0  # |x| and |y| of a goal [m]
MAX_WAYPOINTS = 50


def check_goal(gait: GaitParams) -> None:
    """A goal (or waypoints) the plan can walk to: within GOAL_MAX_M, and ``steps`` the swings
    it takes. A leg the mode walks only in shorter steps or in pieces is planned so
    (params/footsteps.py, ``leg_pieces`` and ``step_for``). Whether the hip yaw is free to turn
    is the scenario's check (scenarios/schema.py)."""
    route = gait.route
    if gait.waypoints is not None:
        if not 1 <= len(route) <= MAX_WAYPOINTS:
            raise ConfigError(f"{len(route)} waypoints; valid: 1 to {MAX_WAYPOINTS}", key="gait.goal")
        if tuple(route[-1]) != tuple(gait.goal):
            raise ValueError("GaitParams.goal must be the last of its waypoints")
    for i, (x, y, _) in enumerate(route):
        key = "gait.goal" if gait.waypoints is None else f"gait.goal[{i}]"
        if abs(x) > GOAL_MAX_M or abs(y) > GOAL_MAX_M:
            raise ConfigError(f"[{x!r}, {y!r}] m is farther than {GOAL_MAX_M} m in x or y; valid: each in "
                              f"[-{GOAL_MAX_M}, {GOAL_MAX_M}] m", key=key)
    x, y, _ = gait.goal
    need = swings_to_waypoints(route, gait.step_length_m, gait.step_width_m, gait.turn_step_deg, gait.mode)
    if gait.steps != need:
        where = f"[{x!r}, {y!r}] m" if gait.waypoints is None else f"{len(route)} waypoints"
        raise ConfigError(f"the walk to {where} takes {need} steps (step_length {gait.step_length_m!r} m, turn_step "
                          f"{gait.turn_step_deg!r} deg); got steps = {gait.steps}: leave steps out or set it to {need}",
                          key="gait.steps")


@dataclass(frozen=True)
class ControllerConfig:
    """Gains and shaping constants: each block's own parameters (``cfg.com_regulator.kp_xy``).

    A scenario's ``[controller]`` table sets them by their flat keys (``com_kp_xy``), which
    :data:`~compliant_walk.controller.params.flat_keys.FLAT_KEYS` maps onto the blocks'
    fields: build from flat keys with :meth:`from_flat`, change some with :meth:`with_flat`,
    read them all with :meth:`flat` (``cfg.flat()["com_kp_xy"]``).
    """

    com_plan: ComPlanParams = field(default_factory=ComPlanParams)
    com_regulator: ComRegulatorParams = field(default_factory=ComRegulatorParams)
    model_error: ModelErrorParams = field(default_factory=ModelErrorParams)
    forces: ForceParams = field(default_factory=ForceParams)
    floor_relief: FloorReliefParams = field(default_factory=FloorReliefParams)
    torques: TorqueParams = field(default_factory=TorqueParams)
    swing: SwingParams = field(default_factory=SwingParams)
    touchdown: TouchdownParams = field(default_factory=TouchdownParams)
    lift_off: LiftOffParams = field(default_factory=LiftOffParams)
    estimation: EstimationParams = field(default_factory=EstimationParams)
    dcm: DcmParams = field(default_factory=DcmParams)
    recovery: StepRecoveryParams = field(default_factory=StepRecoveryParams)
    actuator: ActuatorParams = field(default_factory=ActuatorParams)

    def __post_init__(self) -> None:
        for block, cls in _BLOCK_TYPES.items():
            if not isinstance(getattr(self, block), cls):
                raise TypeError(f"ControllerConfig.{block} must be a {cls.__name__}, got {type(getattr(self, block)).__name__}")

    @classmethod
    def from_flat(cls, values: Mapping[str, Any] | None = None, *, prefix: str = "controller.",
                  source: str | None = None) -> ControllerConfig:
        """The config that ``values`` (flat key -> value) sets, the rest at the defaults.

        Raises:
            ConfigError: an unknown key, a wrong type or a value out of range, naming
                ``source``, the flat key (``prefix`` + key) and the valid range.
        """
        blocks: dict[str, dict[str, Any]] = {block.name: {} for block in dataclasses.fields(cls)}
        for key, value in dict(values or {}).items():
            if key not in FLAT_KEYS:
                raise ConfigError(f"unknown key. Valid keys here: {', '.join(sorted(FLAT_KEYS))}", key=prefix + key,
                                  source=source)
            block, name = FLAT_KEYS[key]
            blocks[block][name] = check_value(flat_field(key), value, prefix + key, source)
        try:
            return cls(**{block: _BLOCK_TYPES[block](**kwargs) for block, kwargs in blocks.items()})
        except ConfigError as err:  # a check across fields: name the flat key
            block, _, name = (err.key or "").removeprefix("controller.").partition(".")
            key = _FLAT_OF.get((block, name))
            raise ConfigError(err.detail, key=prefix + key if key else err.key, source=source) from None

    def flat(self) -> dict[str, Any]:
        """Every value by its flat key, in the order of FLAT_KEYS."""
        return {key: getattr(getattr(self, block), name) for key, (block, name) in FLAT_KEYS.items()}

    def with_flat(self, **values: Any) -> ControllerConfig:
        """A copy with the values of these flat keys replaced (validated as :meth:`from_flat`)."""
        return ControllerConfig.from_flat({**self.flat(), **values})

    def check_mode(self, mode: GaitMode | str, *, prefix: str = "controller.", source: str | None = None) -> None:
        """Keys that act in some gaits only, set where the gait ``mode`` would ignore them.

        Raises:
            ConfigError: ``reach_down_m`` > 0 with the dynamic gait, whose late touchdown waits
                (at most 0.15 s, dcm_gait.LATE_TOUCHDOWN_MAX_S) with the swing at its goal.
        """
        reach_m = self.touchdown.reach_down_m
        if choice(GaitMode, mode, "gait.mode") is GaitMode.DYNAMIC and reach_m > 0.0:
            key = prefix + _FLAT_OF[("touchdown", "reach_down_m")]
            raise ConfigError(f"{reach_m!r} m: reaching down for a late touchdown is the static and quasi-dynamic "
                              "gaits' (the dynamic gait's late touchdown waits with the swing at its goal); valid with "
                              "the dynamic gait: 0", key=key, source=source)


_BLOCK_TYPES: dict[str, type] = {"com_plan": ComPlanParams, "com_regulator": ComRegulatorParams,
                                 "model_error": ModelErrorParams, "forces": ForceParams,
                                 "floor_relief": FloorReliefParams, "torques": TorqueParams, "swing": SwingParams,
                                 "touchdown": TouchdownParams, "lift_off": LiftOffParams,
                                 "estimation": EstimationParams, "dcm": DcmParams, "recovery": StepRecoveryParams,
                                 "actuator": ActuatorParams}
_FLAT_OF = {where: key for key, where in FLAT_KEYS.items()}


def flat_field(key: str) -> dataclasses.Field:
    """The block field behind a flat ``[controller]`` key (its unit, range and description)."""
    block, name = FLAT_KEYS[key]
    return next(f for f in dataclasses.fields(_BLOCK_TYPES[block]) if f.name == name)


def controller_key_docs() -> list[tuple[str, Any, str, str]]:
    """(flat key, default, valid range, description) of every ``[controller]`` key."""
    return [(key, flat_field(key).default, describe_range(flat_field(key).metadata), flat_field(key).metadata["doc"])
            for key in FLAT_KEYS]


def default_config(mode: GaitMode | str = GaitMode.STATIC) -> ControllerConfig:
    """The gains of the gait ``mode`` on the shipped TaeMu: the field defaults, with the mode's
    own (controller/params/presets.py) in their place."""
    return ControllerConfig.from_flat(controller_defaults(mode))
