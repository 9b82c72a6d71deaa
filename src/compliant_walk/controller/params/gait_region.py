"""The region of gait values the controller walks with: what :class:`GaitParams` accepts.

Measured on TaeMu on level ground (6 steps a run; each key alone over its range, the pairs
of the paper's values +-50 %, and the combinations below; docs/design.md, "Gait values that
walk"): outside these ranges, or these combinations, a walk fell, so such a gait is
rejected instead of run. Per mode, each key's range [lo, hi], and for the static and
quasi-dynamic gaits these rules:

* a step (double + single support) of at least the mode's ``MIN_STEP_TIME_S``;
* a short step (see :data:`SHORT`) goes forward, at most ``SHORT_STEP_LENGTH_M``, and is at
  most the mode's ``SHORT_STEP_WIDTH_M`` wide; a quasi-dynamic one also keeps a double support of at
  least ``SHORT_QD_MIN_DOUBLE_SUPPORT_S`` and lifts ``SHORT_QD_LIFT_M``;
* a quasi-dynamic far step (longer than ``FAR_QD_STEP_M[0]`` and wider than
  ``FAR_QD_STEP_M[1]``) lifts at least ``FAR_QD_MIN_LIFT_M``;
* a backward step (step_length < 0) lifts the foot at most ``MAX_BACKWARD_LIFT_M`` and is
  ``BACKWARD_WIDTH_M`` wide.

Another robot walks the same region sized to its own legs (:class:`GaitRegion`, measured on
its model by controller/params/robot_defaults.py): with s its leg length over TaeMu's
(hip-pitch axis above the soles, legs straight), every length (step length, lift) times s,
every step width the robot's hip spacing plus TaeMu's width beyond TaeMu's hips times s,
every duration times sqrt(s) (a pendulum of the leg's length), each range kept within the
bounds GaitParams accepts. TaeMu's own numbers (s = 1, hips 0.2 m apart) give the values
above exactly (:data:`TAEMU_REGION`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from compliant_walk.controller.params.modes import GaitMode
from compliant_walk.errors import ConfigError

# TOML key -> (field of GaitParams, unit)
KEYS = {"step_length": ("step_length_m", "m"), "step_width": ("step_width_m", "m"),
        "lift_height": ("lift_height_m", "m"), "double_support": ("double_support_s", "s"),
        "single_support": ("single_support_s", "s")}
# mode -> TOML key -> (lo, hi), inclusive
RANGES: dict[GaitMode, dict[str, tuple[float, float]]] = {
    GaitMode.STATIC: {"step_length": (-0.2, 0.35), "step_width": (0.15, 0.45), "lift_height": (0.05, 0.3),
                       "double_support": (1.0, 5.0), "single_support": (0.75, 5.0)},
    GaitMode.QUASI_DYNAMIC: {"step_length": (-0.2, 0.3), "step_width": (0.125, 0.375), "lift_height": (0.05, 0.3),
                             "double_support": (0.75, 5.0), "single_support": (0.6, 3.0)},
    # the DCM gait has only its ranges: all 32 corners of them walked 4 steps (single support
    # 0.55 s fell at 4 of its 16 corners, 0.5 s with the nominal values)
    GaitMode.DYNAMIC: {"step_length": (0.0, 0.4), "step_width": (0.2, 0.3), "lift_height": (0.03, 0.1),
                       "double_support": (0.1, 0.2), "single_support": (0.6, 0.7)},
}
# the dynamic gait's long steps: longer than its step_length range, up to [0] [m], at most [1] [m]
# wide (0.45 m: the 16 corners of the other keys at 0.2 m and 0.25 m width walked 6 steps; at
# 0.3 m width a 0.03 m lift with 0.6 s single support fell in the 3rd step)
LONG_DYNAMIC_STEP_M = (0.45, 0.25)
# the dynamic gait's fast steps, on TaeMu only: a step longer than its long steps, up to [0] [m], or a single
# support shorter than its range, down to [1] [s], at most [2] [m] wide (docs/design.md, "A fast dynamic gait");
# they walk only with the controller values of FAST_DYNAMIC_CONTROLLER (dynamic-fast's): without the swing leg's
# momentum 0.52 m per 0.55 + 0.1 s fell in its 3rd step, with a CoM 0.64 or 0.66 m high in its 4th and 13th;
# 0.56 m walked with a 0.06 or 0.1 m lift but fell with 0.03 and 0.045 m, or a 0.2 s double support and a 0.06 m
# lift; 0.58 m fell in its 2nd step, a 0.5 s single support in its 5th
FAST_DYNAMIC_STEP = (0.52, 0.55, 0.25)
# the fast steps' controller: each value at least this (TOML key of [controller], field path, value, unit)
FAST_DYNAMIC_CONTROLLER = (("dcm_swing_momentum", ("dcm", "swing_momentum"), 1.0, ""),
                           ("swing_horizontal_fraction", ("swing", "horizontal_fraction"), 0.8, ""),
                           ("com_height_m", ("com_plan", "height_m"), 0.68, " m"))
# double + single support [s]: static 1.0 + 0.75 s fell in the first step
MIN_STEP_TIME_S = {GaitMode.STATIC: 2.0, GaitMode.QUASI_DYNAMIC: 1.5}
# what makes a step short, per mode: double support below [0], single support below [1], or
# double + single support below [2] [s] (static 1.0 s + 1.5 s with 0.3 m steps, 2.0 s + 0.75 s
# with 0.3 m steps fell; quasi-dynamic 1.5 s + 0.6 s with 0.3 m steps or a 0.1 m lift fell)
SHORT = {GaitMode.STATIC: (1.5, 0.0, 3.0), GaitMode.QUASI_DYNAMIC: (0.0, 0.75, 0.0)}
SHORT_STEP_LENGTH_M = 0.2  # step_length of a short step: in [0, this] [m]
# step_width of a short step: at most this [m] (quasi-dynamic 1.5 s + 0.6 s, 0.3 m wide lifting 0.15 m fell)
SHORT_STEP_WIDTH_M = {GaitMode.STATIC: 0.3, GaitMode.QUASI_DYNAMIC: 0.25}
SHORT_QD_MIN_DOUBLE_SUPPORT_S = 1.5  # quasi-dynamic short step: double support at least [s] (1.3 + 0.6 s fell)
SHORT_QD_LIFT_M = (0.15, 0.2)  # quasi-dynamic short step: lift_height in [m] (0.6 s lifting 0.1 m, 0.3 m fell)
FAR_QD_STEP_M = (0.25, 0.3)  # a quasi-dynamic step longer and wider than these [m] is far
FAR_QD_MIN_LIFT_M = 0.15     # a far quasi-dynamic step lifts at least [m] (0.3 m x 0.375 m, 0.1 m, 0.75 s fell)
MAX_BACKWARD_LIFT_M = 0.2  # lift_height of a backward step [m] (static -0.2 m with 0.25 m fell)
BACKWARD_WIDTH_M = (0.25, 0.35)  # step_width of a backward step [m] (static -0.2 m at 0.15 m, 0.45 m fell)
TAEMU_HIP_SPACING_M = 0.2  # the hip-pitch axes of the robot the region was measured on, apart [m]
# how each key scales with the robot: a length, a step width, a duration
SCALING = {"step_length": "length", "step_width": "width", "lift_height": "length",
           "double_support": "time", "single_support": "time"}
_EPS = 1e-9


@dataclass(frozen=True)
class GaitRegion:
    """The measured region (module docstring) sized to one robot's legs.

    Attributes:
        robot: the robot's name (in messages).
        length_scale: its leg length over TaeMu's (> 0).
        hip_spacing_m: its hip-pitch axes apart [m].
        bounds: per key of :data:`KEYS`, in order, the (lo, hi) GaitParams accepts at all; each
            range is kept within them (empty: unbounded).
    """

    robot: str = "taemu"
    length_scale: float = 1.0
    hip_spacing_m: float = TAEMU_HIP_SPACING_M
    bounds: tuple[tuple[float, float], ...] = ()

    def __post_init__(self) -> None:
        if not self.length_scale > 0.0:
            raise ConfigError(f"{self.length_scale!r}; valid: > 0 (leg length over TaeMu's)", key="region.length_scale")
        if not self.hip_spacing_m >= 0.0:
            raise ConfigError(f"{self.hip_spacing_m!r} m; valid: >= 0", key="region.hip_spacing_m")
        if self.bounds and len(self.bounds) != len(KEYS):
            raise ValueError(f"GaitRegion.bounds: one (lo, hi) per key of {tuple(KEYS)}")

    def length(self, value_m: float) -> float:
        """A length of TaeMu's region on this robot [m]."""
        return round(value_m * self.length_scale, 3)

    def width(self, value_m: float) -> float:
        """A step width of TaeMu's region on this robot [m]."""
        return round(self.hip_spacing_m + (value_m - TAEMU_HIP_SPACING_M) * self.length_scale, 3)

    def time(self, value_s: float) -> float:
        """A duration of TaeMu's region on this robot [s], to 0.01 s (as the robot's derived gait)."""
        return round(value_s * math.sqrt(self.length_scale), 2)

    def scaled(self, key: str, value: float) -> float:
        """TaeMu's ``value`` of the TOML key ``key`` on this robot."""
        return getattr(self, SCALING[key])(value)

    def ranges(self, mode: GaitMode | str) -> dict[str, tuple[float, float]]:
        """The ``mode``'s range of each TOML key on this robot (an empty dict for a mode without one)."""
        bounds = dict(zip(KEYS, self.bounds, strict=True)) if self.bounds else {}
        out = {}
        for key, (lo, hi) in RANGES.get(GaitMode(mode), {}).items():
            lo, hi = self.scaled(key, lo), self.scaled(key, hi)
            if key in bounds:
                b_lo, b_hi = bounds[key]
                lo, hi = min(max(lo, b_lo), b_hi), min(max(hi, b_lo), b_hi)
            out[key] = (lo, hi)
        return out

    @property
    def long_dynamic_step_m(self) -> tuple[float, float]:
        return self.length(LONG_DYNAMIC_STEP_M[0]), self.width(LONG_DYNAMIC_STEP_M[1])

    def min_step_time_s(self, mode: GaitMode | str) -> float:
        return self.time(MIN_STEP_TIME_S[mode])

    def short(self, mode: GaitMode | str) -> tuple[float, float, float]:
        ds, ss, step = SHORT[mode]
        return self.time(ds), self.time(ss), self.time(step)

    @property
    def taemu(self) -> bool:
        return self.length_scale == 1.0 and self.hip_spacing_m == TAEMU_HIP_SPACING_M and not self.bounds


TAEMU_REGION = GaitRegion()


def region_of(gait) -> GaitRegion:
    """The region ``gait`` (a GaitParams) is checked against: its robot's, else TaeMu's."""
    return getattr(gait, "region", None) or TAEMU_REGION


def region_text(mode: GaitMode | str, region: GaitRegion = TAEMU_REGION) -> str:
    """The valid region of ``mode`` on ``region``'s robot in words."""
    ranges = ", ".join(f"{k} [{lo}, {hi}] {KEYS[k][1]}" for k, (lo, hi) in region.ranges(mode).items())
    on = "" if region.taemu else (f" on the robot {region.robot} (TaeMu's measured region sized to its legs: "
                                  f"lengths x {region.length_scale:.3f}, durations x "
                                  f"{math.sqrt(region.length_scale):.3f}, widths from its hips "
                                  f"{region.hip_spacing_m:.3f} m apart)")
    if mode not in MIN_STEP_TIME_S:
        longest, widest = region.long_dynamic_step_m
        fast = ""
        if region.taemu:
            length, single, width = FAST_DYNAMIC_STEP
            fast = (f"; a fast step, step_length up to {length} m or single_support down to {single} s with "
                    f"step_width <= {width} m, with {fast_controller_text()}")
        return (f"the {mode} gait walks{on} with {ranges}; step_length up to {longest} m when "
                f"step_width <= {widest} m{fast}")
    r = region
    short = " or ".join(part for part in (_short_words(mode, region)) if part)
    lift_lo, lift_hi = (r.length(x) for x in SHORT_QD_LIFT_M)
    extra = (f", double_support >= {r.time(SHORT_QD_MIN_DOUBLE_SUPPORT_S)} s and lift_height in "
             f"[{lift_lo}, {lift_hi}] m" if mode == GaitMode.QUASI_DYNAMIC else "")
    far = (f"; when step_length > {r.length(FAR_QD_STEP_M[0])} m and step_width > {r.width(FAR_QD_STEP_M[1])} m: "
           f"lift_height >= {r.length(FAR_QD_MIN_LIFT_M)} m" if mode == GaitMode.QUASI_DYNAMIC else "")
    back_lo, back_hi = (r.width(x) for x in BACKWARD_WIDTH_M)
    return (f"the {mode} gait walks{on} with {ranges}; double_support + single_support >= "
            f"{r.min_step_time_s(mode)} s; when {short}: step_length in [0, {r.length(SHORT_STEP_LENGTH_M)}] m, "
            f"step_width <= {r.width(SHORT_STEP_WIDTH_M[mode])} m{extra}; "
            f"when step_length < 0: lift_height <= {r.length(MAX_BACKWARD_LIFT_M)} m and step_width in "
            f"[{back_lo}, {back_hi}] m{far}")


def _short_words(mode: GaitMode | str, region: GaitRegion = TAEMU_REGION) -> list[str]:
    ds, ss, step = region.short(mode)
    return [f"double_support < {ds} s" if ds else "", f"single_support < {ss} s" if ss else "",
            f"double_support + single_support < {step} s" if step else ""]


def is_short_step(gait) -> bool:
    """Is ``gait``'s step short in its mode (:data:`SHORT`, on its robot)?"""
    ds, ss, step = region_of(gait).short(gait.mode)
    return (gait.double_support_s < ds - _EPS or gait.single_support_s < ss - _EPS
            or gait.double_support_s + gait.single_support_s < step - _EPS)


def _long_dynamic_step(gait, hi: float) -> bool:
    """Is ``gait`` a dynamic gait's long step (:data:`LONG_DYNAMIC_STEP_M`), beyond ``hi`` [m]?"""
    longest, widest = region_of(gait).long_dynamic_step_m
    return (gait.mode == GaitMode.DYNAMIC and hi < gait.step_length_m <= longest + _EPS
            and gait.step_width_m <= widest + _EPS)


def is_fast_dynamic_step(gait) -> bool:
    """Is ``gait`` a dynamic gait's fast step (:data:`FAST_DYNAMIC_STEP`, TaeMu only): longer than its long
    steps or with a single support shorter than its range, within the fast step's bounds?"""
    if gait.mode != GaitMode.DYNAMIC or not region_of(gait).taemu:
        return False
    length, single, width = FAST_DYNAMIC_STEP
    shortest_single = RANGES[GaitMode.DYNAMIC]["single_support"][0]
    faster = gait.step_length_m > LONG_DYNAMIC_STEP_M[0] + _EPS or gait.single_support_s < shortest_single - _EPS
    return (faster and 0.0 <= gait.step_length_m <= length + _EPS and gait.single_support_s >= single - _EPS
            and gait.step_width_m <= width + _EPS)


def fast_controller_text() -> str:
    """The controller values a fast dynamic step walks with, in words."""
    return "[controller] " + ", ".join(f"{key} >= {value:g}{unit}" for key, _, value, unit in FAST_DYNAMIC_CONTROLLER)


def check_fast_controller(gait, config, source: str | None = None) -> None:
    """Raise a :class:`ConfigError` naming the key when ``gait`` is a fast dynamic step
    (:func:`is_fast_dynamic_step`) and ``config`` (a ControllerConfig) lacks one of
    :data:`FAST_DYNAMIC_CONTROLLER`'s values."""
    if gait.steps == 0 or not is_fast_dynamic_step(gait):
        return
    for key, (block, name), least, unit in FAST_DYNAMIC_CONTROLLER:
        value = getattr(getattr(config, block), name)
        if value < least - _EPS:
            raise ConfigError(f"{value!r}{unit} with a fast dynamic step (gait.step_length {gait.step_length_m!r} m, "
                              f"gait.single_support {gait.single_support_s!r} s): a fast step walks with "
                              f"{fast_controller_text()} (as the scenario dynamic-fast)",
                              key=f"controller.{key}", source=source)


def _fail(gait, what: str, key: str, other: str) -> None:
    raise ConfigError(f"{what}: in the {gait.mode} gait {other} "
                      f"(valid region: {region_text(gait.mode, region_of(gait))})", key=f"gait.{KEYS[key][0]}")


def check_gait_region(gait) -> None:
    """Raise a :class:`ConfigError` naming the keys when ``gait`` (a GaitParams that walks,
    ``steps`` > 0) is outside the region of its mode on its robot (:func:`region_of`)."""
    if gait.steps == 0 or gait.mode not in RANGES:  # standing: the step values are not used
        return
    mode, r = gait.mode, region_of(gait)
    for key, (lo, hi) in r.ranges(mode).items():
        value = getattr(gait, KEYS[key][0])
        if key == "step_length" and _long_dynamic_step(gait, hi):
            continue
        if key in ("step_length", "single_support") and is_fast_dynamic_step(gait):
            continue
        if not lo - _EPS <= value <= hi + _EPS:
            on = "" if r.taemu else f" on the robot {r.robot}"
            raise ConfigError(f"{value!r} is outside what the {mode} gait walks with{on}, [{lo}, {hi}] "
                              f"{KEYS[key][1]} (valid region: {region_text(mode, r)})", key=f"gait.{KEYS[key][0]}")
    if mode not in MIN_STEP_TIME_S:  # the dynamic gait: its ranges only
        return
    _check_rules(gait, r)


def _check_rules(gait, r: GaitRegion) -> None:
    """The static and quasi-dynamic gaits' combination rules (module docstring) on ``r``'s robot."""
    mode = gait.mode
    ds, ss, length, width, lift = (gait.double_support_s, gait.single_support_s, gait.step_length_m,
                                   gait.step_width_m, gait.lift_height_m)
    if ds + ss < r.min_step_time_s(mode) - _EPS:
        _fail(gait, f"gait.double_support + gait.single_support = {ds + ss:g} s", "single_support",
              f"a step takes at least {r.min_step_time_s(mode)} s")
    if is_short_step(gait):
        short = f"with gait.double_support {ds:g} s and gait.single_support {ss:g} s, a short step"
        longest, widest = r.length(SHORT_STEP_LENGTH_M), r.width(SHORT_STEP_WIDTH_M[mode])
        if not -_EPS <= length <= longest + _EPS:
            _fail(gait, f"gait.step_length {length!r} m {short}", "step_length",
                  f"a short step goes forward at most {longest} m")
        if width > widest + _EPS:
            _fail(gait, f"gait.step_width {width!r} m {short}", "step_width",
                  f"a short step is at most {widest} m wide")
        least = r.time(SHORT_QD_MIN_DOUBLE_SUPPORT_S)
        if mode == GaitMode.QUASI_DYNAMIC and ds < least - _EPS:
            _fail(gait, f"gait.double_support {ds:g} s with gait.single_support {ss:g} s", "double_support",
                  f"a short single support needs a double support of at least {least} s")
        lo, hi = (r.length(x) for x in SHORT_QD_LIFT_M)
        if mode == GaitMode.QUASI_DYNAMIC and not lo - _EPS <= lift <= hi + _EPS:
            _fail(gait, f"gait.lift_height {lift!r} m {short}", "lift_height",
                  f"a short step lifts [{lo}, {hi}] m")
    far_length, far_width, far_lift = r.length(FAR_QD_STEP_M[0]), r.width(FAR_QD_STEP_M[1]), r.length(FAR_QD_MIN_LIFT_M)
    if mode == GaitMode.QUASI_DYNAMIC and length > far_length + _EPS and width > far_width + _EPS and lift < far_lift - _EPS:
        _fail(gait, f"gait.lift_height {lift!r} m with gait.step_length {length!r} m and gait.step_width {width!r} m",
              "lift_height", f"a step longer than {far_length} m and wider than {far_width} m lifts "
              f"at least {far_lift} m")
    if length < 0:
        most = r.length(MAX_BACKWARD_LIFT_M)
        if lift > most + _EPS:
            _fail(gait, f"gait.lift_height {lift!r} m with gait.step_length {length!r} m", "lift_height",
                  f"a backward step lifts at most {most} m")
        lo, hi = (r.width(x) for x in BACKWARD_WIDTH_M)
        if not lo - _EPS <= width <= hi + _EPS:
            _fail(gait, f"gait.step_width {width!r} m with gait.step_length {length!r} m", "step_width",
                  f"a backward step is [{lo}, {hi}] m wide")
