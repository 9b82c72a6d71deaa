"""The region of gait values the controller walks with: what :class:`GaitParams` accepts.

Measured on level ground (4 steps a run, one value or one corner at a time, the shipped
gains): outside these ranges, or these combinations, a walk fell, so such a gait is
rejected instead of run (docs/design.md, "Gait values that walk"). Per mode, each key's range [lo, hi], and three rules:

* a step (double + single support) of at least ``MIN_STEP_TIME_S`` (static: 1.0 s of
  double support with 0.75 s of single support fell in the first step; 1.0 + 1.0 walks);
* a short step (double support below ``SHORT_DOUBLE_SUPPORT_S``, or double + single
  support below the mode's ``SHORT_STEP_S``) goes forward, at most ``SHORT_STEP_LENGTH_M``,
  and is at most the mode's ``SHORT_STEP_WIDTH_M`` wide (static, 1.0 s + 1.0 s: 0.2 m
  forward walks, 0.2 m backward fell; 1.0 s + 1.5 s: 0.35 m fell);
* a backward step (step_length < 0) lifts the foot at most ``MAX_BACKWARD_LIFT_M``
  (-0.2 m with a 0.25 m lift fell, with 0.2 m it walks).
"""

from __future__ import annotations

from compliant_walk.errors import ConfigError

# TOML key -> (field of GaitParams, unit)
KEYS = {"step_length": ("step_length_m", "m"), "step_width": ("step_width_m", "m"),
        "lift_height": ("lift_height_m", "m"), "double_support": ("double_support_s", "s"),
        "single_support": ("single_support_s", "s")}
# mode -> TOML key -> (lo, hi), inclusive
RANGES: dict[str, dict[str, tuple[float, float]]] = {
    "static": {"step_length": (-0.2, 0.35), "step_width": (0.2, 0.35), "lift_height": (0.05, 0.3),
               "double_support": (1.0, 5.0), "single_support": (0.75, 5.0)},
    "quasi-dynamic": {"step_length": (-0.2, 0.25), "step_width": (0.2, 0.275), "lift_height": (0.05, 0.25),
                      "double_support": (1.25, 5.0), "single_support": (0.75, 3.0)},
    # the DCM gait has only its ranges: all 32 corners of them walked 4 steps (single support
    # 0.55 s fell at 4 of its 16 corners, 0.5 s with the nominal values)
    "dynamic": {"step_length": (0.0, 0.4), "step_width": (0.2, 0.3), "lift_height": (0.03, 0.1),
                "double_support": (0.1, 0.2), "single_support": (0.6, 0.7)},
}
MIN_STEP_TIME_S = 2.0      # double_support + single_support [s]
SHORT_DOUBLE_SUPPORT_S = 1.5  # a double support shorter than this [s] makes a short step
SHORT_STEP_S = {"static": 2.5, "quasi-dynamic": 2.7}  # so does a step (double + single) shorter than this [s]
SHORT_STEP_LENGTH_M = 0.2  # step_length of a short step: in [0, this] [m]
SHORT_STEP_WIDTH_M = {"static": 0.3, "quasi-dynamic": 0.25}  # step_width of a short step [m]
MAX_BACKWARD_LIFT_M = 0.2  # lift_height of a backward step [m]


def region_text(mode: str) -> str:
    """The valid region of ``mode`` in words."""
    ranges = ", ".join(f"{k} [{lo}, {hi}] {KEYS[k][1]}" for k, (lo, hi) in RANGES[mode].items())
    if mode not in SHORT_STEP_S:
        return f"the {mode} gait walks with {ranges}"
    return (f"the {mode} gait walks with {ranges}; double_support + single_support >= {MIN_STEP_TIME_S} s, and "
            f"when double_support < {SHORT_DOUBLE_SUPPORT_S} s or double_support + single_support < "
            f"{SHORT_STEP_S[mode]} s: step_length in [0, {SHORT_STEP_LENGTH_M}] m and step_width <= "
            f"{SHORT_STEP_WIDTH_M[mode]} m; lift_height <= {MAX_BACKWARD_LIFT_M} m when step_length < 0")


def check_gait_region(gait) -> None:
    """Raise a :class:`ConfigError` naming the keys when ``gait`` (a GaitParams that walks,
    ``steps`` > 0) is outside the measured region of its mode."""
    if gait.steps == 0:  # standing: the step values are not used
        return
    mode = gait.mode
    for key, (lo, hi) in RANGES[mode].items():
        value = getattr(gait, KEYS[key][0])
        if not lo <= value <= hi:
            raise ConfigError(f"{value!r} is outside what the {mode} gait walks with, [{lo}, {hi}] {KEYS[key][1]} "
                              f"(valid region: {region_text(mode)})", key=f"gait.{KEYS[key][0]}")
    if mode not in SHORT_STEP_S:  # the dynamic gait: its ranges only
        return
    step_s = gait.double_support_s + gait.single_support_s
    if step_s < MIN_STEP_TIME_S - 1e-9:
        raise ConfigError(f"double_support + single_support = {step_s:g} s is below {MIN_STEP_TIME_S} s, too short "
                          f"a step (valid region: {region_text(mode)})", key="gait.single_support_s")
    if gait.double_support_s < SHORT_DOUBLE_SUPPORT_S - 1e-9 or step_s < SHORT_STEP_S[mode] - 1e-9:
        short = (f"with double_support {gait.double_support_s:g} s and single_support {gait.single_support_s:g} s "
                 f"(a short step: double support below {SHORT_DOUBLE_SUPPORT_S} s, or double + single support "
                 f"below {SHORT_STEP_S[mode]} s)")
        if not -1e-9 <= gait.step_length_m <= SHORT_STEP_LENGTH_M + 1e-9:
            raise ConfigError(f"step_length {gait.step_length_m!r} m {short} must be in [0, {SHORT_STEP_LENGTH_M}] m "
                              f"(valid region: {region_text(mode)})", key="gait.step_length_m")
        if gait.step_width_m > SHORT_STEP_WIDTH_M[mode] + 1e-9:
            raise ConfigError(f"step_width {gait.step_width_m!r} m {short} must be at most "
                              f"{SHORT_STEP_WIDTH_M[mode]} m (valid region: {region_text(mode)})",
                              key="gait.step_width_m")
    if gait.step_length_m < 0 and gait.lift_height_m > MAX_BACKWARD_LIFT_M + 1e-9:
        raise ConfigError(f"lift_height {gait.lift_height_m!r} m with step_length {gait.step_length_m!r} m: a backward "
                          f"step lifts at most {MAX_BACKWARD_LIFT_M} m (valid region: {region_text(mode)})",
                          key="gait.lift_height_m")
