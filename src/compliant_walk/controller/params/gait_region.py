"""The region of gait values the controller walks with: what :class:`GaitParams` accepts.

Measured on level ground (6 steps a run; each key alone over its range, the pairs of the
paper's values +-50 %, and the combinations below; docs/design.md, "Gait values that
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
"""

from __future__ import annotations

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
_EPS = 1e-9


def region_text(mode: GaitMode | str) -> str:
    """The valid region of ``mode`` in words."""
    ranges = ", ".join(f"{k} [{lo}, {hi}] {KEYS[k][1]}" for k, (lo, hi) in RANGES[mode].items())
    if mode not in MIN_STEP_TIME_S:
        longest, widest = LONG_DYNAMIC_STEP_M
        return f"the {mode} gait walks with {ranges}; step_length up to {longest} m when step_width <= {widest} m"
    short = " or ".join(part for part in (_short_words(mode)) if part)
    extra = (f", double_support >= {SHORT_QD_MIN_DOUBLE_SUPPORT_S} s and lift_height in "
             f"[{SHORT_QD_LIFT_M[0]}, {SHORT_QD_LIFT_M[1]}] m" if mode == GaitMode.QUASI_DYNAMIC else "")
    far = (f"; when step_length > {FAR_QD_STEP_M[0]} m and step_width > {FAR_QD_STEP_M[1]} m: lift_height >= "
           f"{FAR_QD_MIN_LIFT_M} m" if mode == GaitMode.QUASI_DYNAMIC else "")
    return (f"the {mode} gait walks with {ranges}; double_support + single_support >= {MIN_STEP_TIME_S[mode]} s; "
            f"when {short}: step_length in [0, {SHORT_STEP_LENGTH_M}] m, step_width <= {SHORT_STEP_WIDTH_M[mode]} m{extra}; "
            f"when step_length < 0: lift_height <= {MAX_BACKWARD_LIFT_M} m and step_width in "
            f"[{BACKWARD_WIDTH_M[0]}, {BACKWARD_WIDTH_M[1]}] m{far}")


def _short_words(mode: GaitMode | str) -> list[str]:
    ds, ss, step = SHORT[mode]
    return [f"double_support < {ds} s" if ds else "", f"single_support < {ss} s" if ss else "",
            f"double_support + single_support < {step} s" if step else ""]


def is_short_step(gait) -> bool:
    """Is ``gait``'s step short in its mode (:data:`SHORT`)?"""
    ds, ss, step = SHORT[gait.mode]
    return (gait.double_support_s < ds - _EPS or gait.single_support_s < ss - _EPS
            or gait.double_support_s + gait.single_support_s < step - _EPS)


def _long_dynamic_step(gait, hi: float) -> bool:
    """Is ``gait`` a dynamic gait's long step (:data:`LONG_DYNAMIC_STEP_M`), beyond ``hi`` [m]?"""
    longest, widest = LONG_DYNAMIC_STEP_M
    return (gait.mode == GaitMode.DYNAMIC and hi < gait.step_length_m <= longest + _EPS
            and gait.step_width_m <= widest + _EPS)


def _fail(gait, what: str, key: str, other: str) -> None:
    raise ConfigError(f"{what}: in the {gait.mode} gait {other} "
                      f"(valid region: {region_text(gait.mode)})", key=f"gait.{KEYS[key][0]}")


def check_gait_region(gait) -> None:
    """Raise a :class:`ConfigError` naming the keys when ``gait`` (a GaitParams that walks,
    ``steps`` > 0) is outside the measured region of its mode."""
    if gait.steps == 0 or gait.mode not in RANGES:  # standing: the step values are not used
        return
    mode = gait.mode
    for key, (lo, hi) in RANGES[mode].items():
        value = getattr(gait, KEYS[key][0])
        if key == "step_length" and _long_dynamic_step(gait, hi):
            continue
        if not lo - _EPS <= value <= hi + _EPS:
            raise ConfigError(f"{value!r} is outside what the {mode} gait walks with, [{lo}, {hi}] {KEYS[key][1]} "
                              f"(valid region: {region_text(mode)})", key=f"gait.{KEYS[key][0]}")
    if mode not in MIN_STEP_TIME_S:  # the dynamic gait: its ranges only
        return
    ds, ss, length, width, lift = (gait.double_support_s, gait.single_support_s, gait.step_length_m,
                                   gait.step_width_m, gait.lift_height_m)
    if ds + ss < MIN_STEP_TIME_S[mode] - _EPS:
        _fail(gait, f"gait.double_support + gait.single_support = {ds + ss:g} s", "single_support",
              f"a step takes at least {MIN_STEP_TIME_S[mode]} s")
    if is_short_step(gait):
        short = f"with gait.double_support {ds:g} s and gait.single_support {ss:g} s, a short step"
        if not -_EPS <= length <= SHORT_STEP_LENGTH_M + _EPS:
            _fail(gait, f"gait.step_length {length!r} m {short}", "step_length",
                  f"a short step goes forward at most {SHORT_STEP_LENGTH_M} m")
        if width > SHORT_STEP_WIDTH_M[mode] + _EPS:
            _fail(gait, f"gait.step_width {width!r} m {short}", "step_width",
                  f"a short step is at most {SHORT_STEP_WIDTH_M[mode]} m wide")
        if mode == GaitMode.QUASI_DYNAMIC and ds < SHORT_QD_MIN_DOUBLE_SUPPORT_S - _EPS:
            _fail(gait, f"gait.double_support {ds:g} s with gait.single_support {ss:g} s", "double_support",
                  f"a short single support needs a double support of at least {SHORT_QD_MIN_DOUBLE_SUPPORT_S} s")
        lo, hi = SHORT_QD_LIFT_M
        if mode == GaitMode.QUASI_DYNAMIC and not lo - _EPS <= lift <= hi + _EPS:
            _fail(gait, f"gait.lift_height {lift!r} m {short}", "lift_height",
                  f"a short step lifts [{lo}, {hi}] m")
    if (mode == GaitMode.QUASI_DYNAMIC and length > FAR_QD_STEP_M[0] + _EPS and width > FAR_QD_STEP_M[1] + _EPS
            and lift < FAR_QD_MIN_LIFT_M - _EPS):
        _fail(gait, f"gait.lift_height {lift!r} m with gait.step_length {length!r} m and gait.step_width {width!r} m",
              "lift_height", f"a step longer than {FAR_QD_STEP_M[0]} m and wider than {FAR_QD_STEP_M[1]} m lifts "
              f"at least {FAR_QD_MIN_LIFT_M} m")
    if length < 0:
        if lift > MAX_BACKWARD_LIFT_M + _EPS:
            _fail(gait, f"gait.lift_height {lift!r} m with gait.step_length {length!r} m", "lift_height",
                  f"a backward step lifts at most {MAX_BACKWARD_LIFT_M} m")
        lo, hi = BACKWARD_WIDTH_M
        if not lo - _EPS <= width <= hi + _EPS:
            _fail(gait, f"gait.step_width {width!r} m with gait.step_length {length!r} m", "step_width",
                  f"a backward step is [{lo}, {hi}] m wide")
