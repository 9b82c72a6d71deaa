"""The dynamic gait's parameters: the DCM law and stepping to recover.

Each block's own frozen, validated dataclass, composed into
:class:`~compliant_walk.controller.params.config.ControllerConfig` (``cfg.<block>.<field>``);
the flat keys of scenario files map onto these fields in controller/params/flat_keys.py.
"""

from __future__ import annotations

from dataclasses import dataclass

from compliant_walk.errors import ConfigError
from compliant_walk.params import check_fields, param


@dataclass(frozen=True)
class DcmParams:
    """The dynamic gait's DCM law (controller/dcm/dcm_regulator.py)."""

    gain_per_s: float = param(3.0, lo=0.0, hi=30.0, unit="1/s",
                              doc="dynamic gait: k of the DCM law, the rate at which a DCM error decays")
    ki_per_s2: float = param(2.25, lo=0.0, hi=50.0, unit="1/s^2",
                             doc="dynamic gait: gain on the DCM error's leaky integral (a steady lag of the DCM)")
    heel_to_toe: float = param(0.0, lo=0.0, hi=1.0,
                               doc="dynamic gait: each single support's planned VRP rolls from this share of the "
                                   "sole's half length behind the sole centre to as far ahead (0: fixed on the centre)")
    swing_momentum: float = param(0.0, lo=0.0, hi=1.5,
                                  doc="dynamic gait: the share of the swing leg's centroidal angular momentum "
                                      "rate (its planned motion through the model, swing/swing_momentum.py) "
                                      "the CoP handed to the force distribution moves by, the law's CoP clip "
                                      "with it (0: none, 1: the model's; the closed-form swing IK only)")
    swing_momentum_filter_s: float = param(0.03, lo=0.0, hi=0.2, unit="s",
                                           doc="dynamic gait: the swing momentum rate's low-pass time constant "
                                               "(the servo follows the planned acceleration with a lag)")
    support_agreement_m_s: float = param(0.3, lo=0.0, hi=5.0, unit="m/s",
                                         doc="dynamic gait: the measured DCM's support velocity weighs each loaded "
                                             "corner by its load over 1 + (its horizontal velocity's distance "
                                             "from last cycle's support velocity / this)^4, so a sliding or "
                                             "airborne loaded corner drops out (dcm/support_velocity.py; 0: the "
                                             "loads alone)")
    hold_before_leaving: bool = param(True, doc="dynamic gait: a double support held after an early touchdown "
                                                 "waits before the leaving foot's load ramp begins, not at its "
                                                 "first instant, so the leaving foot's corners are not capped at "
                                                 "their loads of that instant while it waits (dcm_gait.py)")

    def __post_init__(self) -> None:
        check_fields(self, "controller.dcm.")


@dataclass(frozen=True)
class StepRecoveryParams:
    """Stepping to recover, in the dynamic gait (controller/dcm/step_recovery.py)."""

    enabled: bool = param(True, doc="dynamic gait: move the swing's foothold mid-swing when the DCM "
                                    "predicted at touchdown is off its reference by more than "
                                    "recovery_trigger_m (docs/design.md, 'Stepping to recover')")
    trigger_m: float = param(0.08, lo=0.005, hi=0.5, unit="m",
                             doc="dynamic gait: the predicted touchdown DCM error (largest of x, y) "
                                 "from which a swing steps to recover")
    max_step_m: float = param(0.55, lo=0.0, hi=0.8, unit="m",
                              doc="dynamic gait: a recovery foothold at most this far ahead of or "
                                  "behind the stance sole centre")
    min_width_m: float = param(0.18, lo=0.0, hi=0.6, unit="m",
                               doc="dynamic gait: a recovery foothold at least this far beside the "
                                   "stance sole centre, toward its own side (the legs never cross)")
    max_inward_m: float = param(0.0, lo=0.0, hi=0.4, unit="m",
                                doc="dynamic gait: a recovery foothold at most this much closer to the "
                                    "stance foot than planned (0: never inward; with mass x 0.9 and encoder "
                                    "noise inward steps near the end of a walk fell)")
    max_width_m: float = param(0.45, lo=0.0, hi=0.8, unit="m",
                               doc="dynamic gait: a recovery foothold at most this far beside the stance "
                                   "sole centre")
    crossing: bool = param(True, doc="dynamic gait: a recovery foothold more than a sole length ahead of or "
                                      "behind the stance sole may come inward, down to in line with the stance "
                                      "foot (a step toward the stance side; step_recovery.inward_share); the "
                                      "swing after it is kept beside the crossed foot until it has passed it")
    closing: bool = param(True, doc="dynamic gait: the walk's closing swing (it lands beside the other foot) "
                                     "steps to recover too (else its double support to rest absorbs the error)")
    step_timing: bool = param(False, doc="dynamic gait: when the recovery foothold the planned touchdown needs "
                                         "is out of reach, touch down earlier, at the latest time whose foothold "
                                         "is in reach (else the one nearest it) (controller/dcm/step_timing.py)")
    double_rest: bool = param(False, doc="dynamic gait: a double support whose lateral DCM error the next stance "
                                         "foot cannot hold (the error it predicts at touchdown grows) and no step "
                                         "reaches stops the walk there, at rest on both feet under the capture point "
                                         "(controller/dcm/double_support_rest.py)")
    first_rest: bool = param(True, doc="dynamic gait: double_rest's stop in the walk's first double support "
                                       "only, the start from rest: a push there that the first stance foot cannot "
                                       "hold and no step reaches leaves the robot standing (on every double support "
                                       "with double_rest)")
    backward_rest: bool = param(True, doc="dynamic gait: in every double support that leads to a swing, a DCM "
                                          "error along the heading that would need the swing's foothold past the far "
                                          "edge of the stance sole from the planned one (a step reversed; behind it in "
                                          "a forward walk, where the leaving foot already stands), while the DCM moves "
                                          "that way faster than push_speed_m_s, stops the walk there, at rest "
                                          "on both feet (controller/dcm/double_support_rest.py)")
    side_rest: bool = param(True, doc="dynamic gait: in every double support beyond where the lateral stop "
                                      "runs (first_rest: the first), a lateral DCM error the next stance foot cannot "
                                      "hold toward the swing foot's side, beyond the recovery foothold's reach, while "
                                      "that error moves out faster than push_speed_m_s, stops the walk there, at "
                                      "rest on both feet (controller/dcm/double_support_rest.py)")
    push_speed_m_s: float = param(1.0, lo=0.0, hi=5.0, unit="m/s",
                                  doc="dynamic gait: backward_rest and side_rest stop the walk only while the "
                                      "measured DCM moves against the planned step (side_rest: its error, toward "
                                      "the swing foot's side) faster than this over 30 ms: a push (m omega times "
                                      "it: 240 N on TaeMu), where a DCM that lags on the rocker board moves back "
                                      "at up to 0.5 m/s and the walk goes on")
    min_single_share: float = param(0.5, lo=0.1, hi=1.0,
                                    doc="dynamic gait: step timing shortens a single support to no less than "
                                        "this share of its planned duration (the swing's touchdown observer "
                                        "is armed from half of it)")

    def __post_init__(self) -> None:
        check_fields(self, "controller.recovery.")
        if self.min_width_m > self.max_width_m:
            raise ConfigError(f"min_width_m ({self.min_width_m} m) must not exceed max_width_m ({self.max_width_m} m)",
                              key="controller.recovery.min_width_m")
