"""The gait modes and the defaults each mode gives, declared once, in Python.

:class:`~compliant_walk.controller.params.config.GaitParams` fills the values its caller
leaves out from :func:`gait_defaults` of its mode, and :func:`controller_defaults` are the
``ControllerConfig`` values of a mode; a scenario file's ``mode = "dynamic"`` reads the same
tables (through :func:`~compliant_walk.controller.params.robot_defaults.robot_defaults`,
which scales them to a robot other than the shipped TaeMu). Values a caller or a file sets
explicitly win.
"""

from __future__ import annotations

from compliant_walk.controller.params.modes import GaitMode

GAIT_MODES: tuple[GaitMode, ...] = tuple(GaitMode)

#: The static gait: the paper's walking parameters (section III), by GaitParams field
#: [m, m, m, s, s].
STATIC_GAIT: dict[str, float] = {"step_length_m": 0.20, "step_width_m": 0.30, "lift_height_m": 0.20,
                                 "double_support_s": 2.0, "single_support_s": 1.5}

#: What each mode sets in place of :data:`STATIC_GAIT`, by GaitParams field: quasi-dynamic as
#: the paper's III-C; dynamic (the DCM gait) 0.4 m per 0.75 s step, about 0.53 m/s.
MODE_GAIT: dict[GaitMode, dict[str, float]] = {
    GaitMode.STATIC: {},
    GaitMode.QUASI_DYNAMIC: {"step_width_m": 0.25, "double_support_s": 1.5, "single_support_s": 1.2},
    GaitMode.DYNAMIC: {"step_length_m": 0.4, "step_width_m": 0.25, "lift_height_m": 0.06,
                       "double_support_s": 0.15, "single_support_s": 0.6},
}

#: ``ControllerConfig`` values each mode sets in place of the defaults, by flat key. The
#: dynamic gait: a lower CoM for the reach of 0.4 m steps, a stiffer trunk, a better
#: damped, faster-settling swing (docs/design.md, "Dynamic walking (DCM)") and the leaving
#: foot's load ramped from its own (docs/design.md, "Where the dynamic gait's torque jumps come from").
#: Told a slow actuator, its fast swing is decoupled and keeps a wider margin (docs/design.md, "A slow
#: actuator"): a swing-leg oscillation there reads as contact and ends the swing in the air; for the
#: same reason its swing may end at contact only once its horizontal motion is done.
MODE_CONTROLLER: dict[GaitMode, dict[str, object]] = {
    GaitMode.STATIC: {},
    GaitMode.QUASI_DYNAMIC: {},
    GaitMode.DYNAMIC: {"com_height_m": 0.64, "base_kp_nm_rad": 1500.0, "base_kd_nms_rad": 100.0,
                       "swing_kp": (800.0, 800.0, 800.0, 200.0, 60.0), "swing_kd": (60.0, 60.0, 45.0, 6.0, 2.0),
                       "swing_horizontal_fraction": 0.7, "soften_from": 0.85,
                       "contact_ramp_from_load": True, "actuator_decoupled_servo": True,
                       "actuator_phase_margin_deg": 45.0, "touchdown_after_horizontal": True,
                       "gyro_filter_s": 0.005},
}


def gait_defaults(mode: GaitMode | str) -> dict[str, float]:
    """The gait values of ``mode`` (a member or its string) a caller leaves out, by GaitParams field."""
    return {**STATIC_GAIT, **MODE_GAIT[mode]}


def controller_defaults(mode: GaitMode | str) -> dict[str, object]:
    """The ControllerConfig values of ``mode`` (a member or its string) that differ from the defaults, by flat key."""
    return dict(MODE_CONTROLLER[mode])
