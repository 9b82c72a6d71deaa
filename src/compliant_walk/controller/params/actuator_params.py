"""The actuator and loop the controller assumes it drives (controller/params/loop_budget.py).

A hydraulic-like servo delivers a torque command through a first-order lag and transport
delays, and its joint has friction; the controller cannot measure them, but may be told their
nominal values. All zero (the default) is the ideal actuator: the gains are used as given.
"""

from __future__ import annotations

from dataclasses import dataclass

from compliant_walk.errors import ConfigError
from compliant_walk.params import check_fields, param


@dataclass(frozen=True)
class ActuatorParams:
    """The assumed torque servo: its bandwidth and the loop's delays, and the phase margin kept."""

    bandwidth_hz: float = param(0.0, lo=0.0, hi=1000.0, unit="Hz",
                                doc="assumed bandwidth of every joint's torque servo (a first-order lag); "
                                    "0: ideal, no lag (with both delays 0 the gains are used as given)")
    sensor_delay_s: float = param(0.0, lo=0.0, hi=0.05, unit="s", doc="assumed delay of the joint readings")
    torque_delay_s: float = param(0.0, lo=0.0, hi=0.05, unit="s", doc="assumed transport delay of a torque command")
    phase_margin_deg: float = param(35.0, lo=5.0, hi=80.0, unit="deg",
                                    doc="the least phase margin each swing joint's loop keeps at the assumed "
                                        "actuator (its gains lowered where it would have less)")
    coupled_budget: bool = param(False, doc="also keep the swing leg's strongest coupled mode (its hip pitch and "
                                            "knee moving against each other) within the budget, lowering each "
                                            "joint's crossover by its share of it (loop_inertias.coupled_mode; "
                                            "false: each joint budgeted alone)")
    decoupled_servo: bool = param(False, doc="send the swing servo's PD torques through the swing leg's own inertia "
                                             "on one foot (M_free diag(1 / M_free^-1_jj)), so that every coupled "
                                             "mode crosses over where its joints were budgeted to "
                                             "(params/loop_design.py; false: each joint's PD its own torque; on in "
                                             "the dynamic gait, params/presets.py)")

    friction_nm: float = param(0.0, lo=0.0, hi=20.0, unit="N m",
                               doc="assumed Coulomb friction of every leg joint, fed forward as friction_nm "
                                   "tanh(qd / friction_velocity_rad_s) (controller/torques/joint_friction.py); "
                                   "0: none")
    friction_velocity_rad_s: float = param(0.1, lo=0.001, hi=1.0, unit="rad/s",
                                           doc="friction_nm: the joint speed over which its feed-forward "
                                               "turns from one sign to the other (the encoders' noise stays "
                                               "inside it)")

    def __post_init__(self) -> None:
        check_fields(self, "controller.actuator.")
        if self.coupled_budget and self.decoupled_servo:
            raise ConfigError("coupled_budget and decoupled_servo (on in the dynamic gait) are two answers to one "
                              "coupled mode: set actuator_decoupled_servo = false to use actuator_coupled_budget",
                              key="controller.actuator_coupled_budget")

    @property
    def ideal(self) -> bool:
        """No lag and no delay assumed: the loop budget leaves every gain as it is."""
        return self.bandwidth_hz == 0.0 and self.sensor_delay_s == 0.0 and self.torque_delay_s == 0.0
