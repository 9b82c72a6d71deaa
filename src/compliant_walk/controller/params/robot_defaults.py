"""Gait and gains that follow the robot and the gait mode (docs/design.md, "Gains that follow
the robot"): :func:`robot_defaults` is the one source of them.

The shipped defaults (the paper's gait, gains tuned on TaeMu) are scaled to another robot
by the ratio of its numbers to TaeMu's, measured on the model at its zero pose (legs
straight): leg length s (hip-pitch axis to sole plane), mass mu, walking CoM height eta
and the leg's moment of inertia about the hip-pitch axis iota, with the time scale
tau = sqrt(s) of a pendulum of that length. Lengths of the gait scale with s (the step
width: hip spacing + 0.1 m s), its durations with tau; the CoM gains (per kg) with
1/eta (P) and 1/sqrt(eta) (D); the trunk stiffness with mu eta (the pendulum's own
gravity stiffness m g h), its damping with mu eta^1.5; the swing and joint gains with
iota / tau^2 (P) and iota / tau (D); forces with mu. A mode's own gait values
(controller/params/presets.py) scale as the static ones do. Values a scenario file sets
win. The TaeMu scenarios use the shipped defaults as they are.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from functools import lru_cache

from compliant_walk.controller.params.config import ControllerConfig, GaitParams
from compliant_walk.controller.params.flat_keys import FLAT_KEYS
from compliant_walk.controller.params.gait_region import KEYS as REGION_KEYS
from compliant_walk.controller.params.gait_region import TAEMU_REGION, GaitRegion
from compliant_walk.controller.params.modes import GaitMode
from compliant_walk.controller.params.presets import MODE_GAIT, STATIC_GAIT, controller_defaults, gait_defaults
from compliant_walk.controller.params.robot_ranges import lowest_com_height_m, most_used
from compliant_walk.controller.params.robot_size import (
    TAEMU_COM_HEIGHT_M,
    com_height_default_m,
    com_height_range_m,
    robot_size,
)
from compliant_walk.controller.params.robot_torques import TorqueCheck, torque_check
from compliant_walk.robot import load_robot_model
from compliant_walk.robot.adapter import robot_names
from compliant_walk.robot.description import TAEMU, RobotDescription

STEP_WIDTH_MARGIN_M = 0.1         # TaeMu: hips 0.20 m apart, feet 0.30 m


@dataclass(frozen=True)
class RobotDefaults:
    """The defaults of one robot and gait mode: ``gait`` by GaitParams field (every step
    value), ``controller`` by flat key (controller/params/flat_keys.py; those that differ from
    the defaults), ``region`` the one its gaits are checked against."""

    gait: dict[str, float]
    controller: dict[str, object]
    region: GaitRegion | None = None  # the robot's gait region (GaitParams.region); None: the shipped TaeMu's


def robot_defaults(desc: RobotDescription = TAEMU, mode: GaitMode | str = GaitMode.STATIC) -> RobotDefaults:
    """The gait and gains ``mode`` walks with on the robot ``desc``: the mode's values
    (presets.py), scaled to the robot (module docstring; the shipped TaeMu's are the presets
    as they are). The robot's own scaled gains win over the mode's."""
    scaled_gait, scaled_controller = scaled_defaults(desc)
    gait = {**gait_defaults(mode), **scaled_gait}
    for name, value in MODE_GAIT[mode].items():  # scaled as the robot's static default is
        ratio = scaled_gait[name] / STATIC_GAIT[name] if name in scaled_gait else 1.0
        gait[name] = round(value * ratio, 3)
    region = gait_region(desc)
    controller = {**scaled_controller, **scaled_mode_controller(mode, scaled_controller)}
    if not desc.prepared:
        gait = into_region(gait, mode, region)
        if GaitMode(mode) == GaitMode.DYNAMIC:
            controller["com_height_m"] = dynamic_com_height_m(desc, gait["step_length_m"], gait["step_width_m"],
                                                              controller["com_height_m"], scaled_controller["com_height_m"])
    return RobotDefaults(gait=gait, controller=controller, region=None if desc.prepared else region)


@lru_cache(maxsize=16)
def dynamic_com_height_m(desc: RobotDescription, step_length_m: float, step_width_m: float, scaled_m: float,
                         static_m: float) -> float:
    """The dynamic gait's CoM height on ``desc``: the mode's, scaled (``scaled_m``), raised (at
    most to the static gait's ``static_m``) until no leg joint uses more of its range in the
    touchdown pose of a ``step_length_m`` step than TaeMu's dynamic gait does (the rear ankle's
    dorsiflexion; controller/params/robot_ranges.py)."""
    size = robot_size(desc)
    return round(lowest_com_height_m(load_robot_model(desc), robot_names(desc), step_length_m, step_width_m, scaled_m,
                                     max(scaled_m, min(static_m, size.com_straight_m)), taemu_dynamic_joint_use()), 3)


@lru_cache(maxsize=1)
def taemu_dynamic_joint_use() -> float:
    """The most any of TaeMu's leg joints uses of its range in its dynamic gait's touchdown pose."""
    gait, cfg = gait_defaults(GaitMode.DYNAMIC), controller_defaults(GaitMode.DYNAMIC)
    return most_used(load_robot_model(TAEMU), robot_names(TAEMU), gait["step_length_m"], gait["step_width_m"],
                     cfg["com_height_m"])[1]


@lru_cache(maxsize=16)
def gait_region(desc: RobotDescription) -> GaitRegion:
    """The region of gait values ``desc`` walks with (controller/params/gait_region.py): TaeMu's
    measured one sized to its leg length and hip spacing, within the bounds GaitParams accepts;
    the shipped TaeMu's as measured."""
    if desc.prepared:
        return TAEMU_REGION
    size, ref = robot_size(desc), robot_size(TAEMU)
    meta = {f.name: f.metadata for f in fields(GaitParams)}
    bounds = tuple((meta[field]["lo"], meta[field]["hi"]) for field, _ in REGION_KEYS.values())
    return GaitRegion(robot=desc.name, length_scale=size.leg_m / ref.leg_m, hip_spacing_m=round(size.hip_spacing_m, 4),
                      bounds=bounds)


def scaled_mode_controller(mode: GaitMode | str, scaled_controller: dict[str, object]) -> dict[str, object]:
    """The controller values ``mode`` sets (presets.py), each scaled to the robot as the robot's
    static one is (``scaled_controller``, by flat key): the mode's value times the robot's
    scaled value over the shipped default (element-wise for tuples); unscaled where the robot
    scales no such key (the shipped TaeMu: the presets as they are)."""
    shipped = ControllerConfig().flat()
    out = {}
    for key, value in controller_defaults(mode).items():
        if key not in scaled_controller:
            out[key] = value
        elif isinstance(value, tuple):
            out[key] = tuple(round(v * s / d, 2) for v, s, d in zip(value, scaled_controller[key], shipped[key], strict=True))
        else:
            out[key] = _into_range(key, round(value * scaled_controller[key] / shipped[key], 3))
    return out


def into_region(gait: dict[str, float], mode: GaitMode | str, region: GaitRegion = TAEMU_REGION) -> dict[str, float]:
    """``gait`` (by GaitParams field) with each step length, width, lift and duration moved
    into the range ``mode`` walks with on ``region``'s robot (controller/params/gait_region.py)."""
    out = dict(gait)
    for key, (lo, hi) in region.ranges(mode).items():
        field = REGION_KEYS[key][0]
        if field in out:
            out[field] = min(max(out[field], lo), hi)
    return out


def scaled_defaults(desc: RobotDescription) -> tuple[dict[str, float], dict[str, object]]:
    """(gait defaults by GaitParams field, controller defaults by flat key) of the
    static gait, scaled to ``desc``; empty for the shipped TaeMu (its defaults are the shipped ones)."""
    if desc.prepared:
        return {}, {}
    size, ref = robot_size(desc), robot_size(TAEMU)
    gait, cfg = STATIC_GAIT, ControllerConfig()
    s = size.leg_m / ref.leg_m
    tau = math.sqrt(s)
    mu = size.mass_kg / ref.mass_kg
    derated = derating(desc)
    height = derated.com_height_m
    eta = height / TAEMU_COM_HEIGHT_M
    iota = size.leg_inertia_kg_m2 / ref.leg_inertia_kg_m2
    r = lambda x, n=3: round(float(x), n)  # noqa: E731
    scaled_gait = into_region({
        "step_length_m": r(gait["step_length_m"] * s), "lift_height_m": r(gait["lift_height_m"] * s),
        "step_width_m": derated.step_width_m,
        "double_support_s": r(gait["double_support_s"] * tau, 2),
        "single_support_s": r(gait["single_support_s"] * tau, 2),
    }, GaitMode.STATIC, gait_region(desc))
    kp, kd = iota / tau ** 2, iota / tau
    scaled_controller = {
        "com_height_m": r(height),
        "com_kp_xy": r(cfg.com_regulator.kp_xy / eta, 2), "com_kd_xy": r(cfg.com_regulator.kd_xy / math.sqrt(eta), 2),
        "com_kp_z": r(cfg.com_regulator.kp_z / eta, 2), "com_kd_z": r(cfg.com_regulator.kd_z / math.sqrt(eta), 2),
        "com_error_limit_m": r(cfg.com_regulator.error_limit_m * s),
        "lift_off_capture_tolerance_m": r(cfg.lift_off.capture_tolerance_m * s),
        "stance_com_forward_m": r(cfg.com_plan.stance_forward_m * size.foot_length_m / ref.foot_length_m),
        "stance_com_inward_m": r(cfg.com_plan.stance_inward_m * size.foot_width_m / ref.foot_width_m),
        "base_kp_nm_rad": r(cfg.torques.base_kp_nm_rad * mu * eta, 1),
        "base_kd_nms_rad": r(cfg.torques.base_kd_nms_rad * mu * eta ** 1.5, 2),
        "swing_kp": tuple(r(k * kp, 1) for k in cfg.swing.kp), "swing_kd": tuple(r(k * kd, 2) for k in cfg.swing.kd),
        "joint_damping_nms_rad": r(cfg.torques.joint_damping_nms_rad * kd, 2),
        "touchdown_force_n": r(max(5.0, cfg.touchdown.force_n * mu), 1),
        "corner_force_floor_n": r(cfg.forces.corner_floor_n * mu, 1),
    }
    return scaled_gait, {key: _into_range(key, value) for key, value in scaled_controller.items()}


def _into_range(key: str, value):
    """A scaled flat-key value moved into its parameter's valid range (a robot far from TaeMu's size)."""
    block, name = FLAT_KEYS[key]
    meta = next(f.metadata for f in fields(getattr(ControllerConfig(), block)) if f.name == name)
    lo, hi = meta.get("lo"), meta.get("hi")
    if isinstance(value, tuple) or (lo is None and hi is None):
        return value
    return min(max(value, lo if lo is not None else value), hi if hi is not None else value)


DERATE_WIDTHS = 5   # step widths tried between the derived one and the hip spacing
DERATE_HEIGHTS = 3  # CoM heights tried between the derived one and the top of its range


@dataclass(frozen=True)
class Derating:
    """The static gait's step width and CoM height after the torque check
    (controller/params/robot_torques.py): the derived ones where every joint has a margin,
    else the first narrower (then higher) pair where every joint has one, else the pair
    whose static torques the joints carry, whose poses the legs reach, with the largest
    least margin (then the largest next one, ...), in this order.

    Attributes:
        step_width_m, com_height_m: the gait's [m].
        derived_width_m, derived_height_m: before the check [m].
        check: the torque check of the chosen pair (of the derived pair when none passed).
    """

    step_width_m: float
    com_height_m: float
    derived_width_m: float
    derived_height_m: float
    check: TorqueCheck

    @property
    def derated(self) -> bool:
        return (self.step_width_m, self.com_height_m) != (self.derived_width_m, self.derived_height_m)


@lru_cache(maxsize=16)
def derating(desc: RobotDescription) -> Derating:
    """The torque-checked width and height of ``desc``'s static gait (see :class:`Derating`)."""
    size, ref = robot_size(desc), robot_size(TAEMU)
    s = size.leg_m / ref.leg_m
    width = round(size.hip_spacing_m + STEP_WIDTH_MARGIN_M * s, 3)
    height = com_height_default_m(desc)
    lift = STATIC_GAIT["lift_height_m"] * s
    model, names = load_robot_model(desc), robot_names(desc)
    plan = ControllerConfig().com_plan
    stance = (0.0, plan.stance_inward_m * size.foot_width_m / ref.foot_width_m)  # inward as scaled_defaults scales it
    first = torque_check(model, names, width, height, lift, stance)
    if first.comfortable:
        return Derating(width, height, width, height, first)
    top = height if desc.com_height_m is not None else com_height_range_m(desc)[1]
    heights = [height] + [round(height + (top - height) * (k + 1) / DERATE_HEIGHTS, 3) for k in range(DERATE_HEIGHTS)
                          if top > height]
    narrowest = max(size.hip_spacing_m, gait_region(desc).ranges(GaitMode.STATIC)["step_width"][0])
    widths = [round(width - (width - narrowest) * k / DERATE_WIDTHS, 3) for k in range(DERATE_WIDTHS + 1)
              if width > narrowest or k == 0]
    def margins(check: TorqueCheck) -> tuple:  # carried, reached, then the least margin first, the next ...
        return (check.feasible, check.reached, tuple(sorted(round(j.margin, 2) for j in check.joints)))

    best = (margins(first), width, height, first)
    for h in heights:
        for w in widths:
            check = torque_check(model, names, w, h, lift, stance)
            if check.comfortable:
                return Derating(w, h, width, height, check)
            if margins(check) > best[0]:
                best = (margins(check), w, h, check)
    return Derating(best[1], best[2], width, height, best[3])
