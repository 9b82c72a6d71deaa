"""The contact blocks' parameters: the force distribution, the floor relief, touchdown and lift-off.

Each block's own frozen, validated dataclass, composed into
:class:`~compliant_walk.controller.params.config.ControllerConfig` (``cfg.<block>.<field>``);
the flat keys of scenario files map onto these fields in controller/params/flat_keys.py.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from compliant_walk.controller.params.modes import choice
from compliant_walk.params import check_fields, param


@dataclass(frozen=True)
class ForceParams:
    """The force distribution (1c) and the corner-force ramps (controller/forces/)."""

    contact_ramp_s: float = param(0.9, lo=0.0, hi=2.0, unit="s",
                                  doc="corner-force ramp before lift-off and after touchdown (at most the double "
                                      "support, quasi-dynamic 0.75 of it)")
    corner_floor_n: float = param(10.0, lo=0.0, hi=100.0, unit="N", doc="least vertical force per supporting corner")
    ramp_from_load: bool = param(False, doc="the leaving foot's corner bounds ramp down from each corner's load at "
                                            "the ramp's start (its load falls linearly), not from m g")
    heel_lead: float = param(0.0, lo=0.0, hi=0.9, doc="with ramp_from_load: the leaving foot's heel corners reach zero "
                                                      "this share of the ramp before its toe corners (heel-to-toe roll)")
    toe_off: bool = param(False, doc="in a double support the leaving foot's heel lifts once its ankle pitch is within "
                                     "toe_off_margin_rad of its dorsiflexion limit: the foot supports on its toe line "
                                     "(controller/forces/toe_off.py)")
    toe_off_margin_rad: float = param(0.1, lo=1e-3, hi=1.0, unit="rad",
                                      doc="with toe_off: how near its dorsiflexion limit the leaving ankle starts it")
    toe_off_push_nm_rad: float = param(0.0, lo=0.0, hi=1e4, unit="N m/rad",
                                       doc="with toe_off: plantarflexion torque on the toe-off ankle per rad its "
                                           "pitch is past the start (push-off; 0: none)")
    through_com: bool = param(True, doc="horizontal ground force from the CoP the corner forces realise, "
                                        "so the total passes through the CoM when the desired CoP is outside")
    moment_weight: float = param(1.0, lo=1e-6, hi=1e6, doc="weight of the moment rows of eqs. (3)-(5) against the sum row")
    regularisation: float = param(1e-4, lo=1e-9, hi=1.0, unit="1/m^2", doc="Tikhonov weight of the force QP")
    smoothing: float = param(1e-3, lo=0.0, hi=1.0, unit="1/m^2",
                             doc="weight of the force QP's pull toward last cycle's corner forces (0: none)")

    def __post_init__(self) -> None:
        check_fields(self, "controller.forces.")


@dataclass(frozen=True)
class FloorReliefParams:
    """How the corner floor gives way while the desired CoP lies outside the support (controller/static_gait/floor_relief.py)."""

    least: float = param(0.2, lo=0.0, hi=1.0, doc="least factor on the corner floor while the desired "
                         "CoP lies outside the support (1: the floor never gives way)")
    start_m: float = param(0.01, lo=0.0, hi=0.5, unit="m", doc="desired CoP this far from the realised "
                           "one before the corner floor starts to give way")
    span_m: float = param(0.02, lo=1e-3, hi=0.5, unit="m", doc="further distance over which the floor "
                          "reaches its least factor")
    ramp_s: float = param(0.02, lo=0.0, hi=1.0, unit="s", doc="time the floor's factor takes at least "
                          "to move from 1 to 0")
    trunk_least: float = param(0.0, lo=0.0, hi=1.0, doc="factor on the trunk's roll/pitch gains when "
                               "the floor is at its least (they follow the floor's factor; 1: never lowered)")

    def __post_init__(self) -> None:
        check_fields(self, "controller.floor_relief.")


class TouchdownMode(StrEnum):
    """What ends a swing: the ground felt by the touchdown observer, or the swing's time alone."""

    CONTACT = "contact"  # the swing ends when the observer feels the ground, or at the latest when its time is up
    TIME = "time"        # the paper's timing: the swing ends when its time is up, whatever the foot feels


@dataclass(frozen=True)
class TouchdownParams:
    """The touchdown observer (controller/swing/contact_estimation.py)."""

    mode: TouchdownMode = param(TouchdownMode.CONTACT, choices=tuple(TouchdownMode),
                                doc="contact: a swing ends when the swing foot is felt on the ground (and a "
                                    "dynamic swing still above the stance sole waits for it); time: when its "
                                    "time is up, as the paper's")
    early: bool = param(True, doc="end single support when the swing foot is found in contact")
    after_horizontal: bool = param(False, doc="a swing ends at contact only once its horizontal motion is done "
                                              "(at swing_horizontal_fraction, when later than the observer's "
                                              "arming, and a retarget's shift): a fast swing's deceleration, "
                                              "under model error and a lagging servo, reads as contact with the "
                                              "foot still up (on in the dynamic gait)")
    force_n: float = param(60.0, lo=5.0, hi=600.0, unit="N",
                           doc="estimated swing-foot force, above its free-swing mean, taken as touchdown")
    filter_s: float = param(0.01, lo=0.0, hi=0.1, unit="s",
                            doc="time constant of the low-pass on the touchdown observer's force estimate")
    noise_factor: float = param(4.0, lo=0.0, hi=20.0,
                                doc="touchdown also needs the force above its free-swing mean by this many "
                                    "free-swing standard deviations")
    reach_down_m: float = param(0.0, lo=0.0, hi=0.3, unit="m",
                                doc="a static swing whose time is up before its foot is felt on the ground "
                                    "goes on reaching down (a cubic blend over its own duration) to at most this far "
                                    "below its planned foothold while the single support waits (0: off)")

    def __post_init__(self) -> None:
        object.__setattr__(self, "mode", choice(TouchdownMode, self.mode, "controller.touchdown.mode"))
        check_fields(self, "controller.touchdown.")


@dataclass(frozen=True)
class LiftOffParams:
    """When the next foot may lift (controller/static_gait/lift_off.py)."""

    capture_tolerance_m: float = param(
        0.05, lo=0.005, hi=0.5, unit="m",
        doc="the foot that lifts next is unloaded only while the horizontal capture-point error "
        "(CoM error + velocity error / omega) is below this; otherwise the lift-off waits")
    max_wait_s: float = param(3.0, lo=0.0, hi=20.0, unit="s",
                              doc="the longest a lift-off waits for the capture point (0: never)")

    def __post_init__(self) -> None:
        check_fields(self, "controller.lift_off.")
