"""The CoM blocks' parameters: its references, its regulator and the model-error estimate.

Each block's own frozen, validated dataclass, composed into
:class:`~compliant_walk.controller.params.config.ControllerConfig` (``cfg.<block>.<field>``);
the flat keys of scenario files map onto these fields in controller/params/flat_keys.py.
"""

from __future__ import annotations

from dataclasses import dataclass

from compliant_walk.controller.params.modes import ComProfile, choice
from compliant_walk.errors import ConfigError
from compliant_walk.params import check_fields, param


@dataclass(frozen=True)
class ComPlanParams:
    """The CoM's references: its height, the transfer profile and the single-support targets
    (controller/static_gait/com_trajectory.py, controller/planning/reach.py)."""

    height_m: float = param(0.76, lo=0.3, hi=1.5, unit="m",
                             doc="desired CoM height above the stance sole (a scenario also checks it against its "
                                 "robot: TaeMu [0.55, 0.8] m)")
    profile: ComProfile = param(ComProfile.QUINTIC, choices=tuple(ComProfile),
                         doc="CoM transfer profile: the paper's cubic, or a quintic without acceleration steps")
    stance_forward_m: float = param(0.04, lo=-0.1, hi=0.1, unit="m",
                                    doc="single-support CoM target ahead of the sole centre in the walking "
                                        "direction (behind it when walking backward)")
    goal_shift_limit_m: float = param(0.04, lo=0.0, hi=0.1, unit="m", doc="bound on the shift of each CoM "
                                      "goal by the CoM offset the horizontal integral measures (0: no shift)")
    stance_inward_m: float = param(0.03, lo=-0.05, hi=0.07, unit="m", doc="single-support CoM target toward the other foot")
    touchdown_knee_min_deg: float = param(
        25.0, lo=0.0, hi=60.0, unit="deg",
        doc="the CoM walks lower than com_height_m where the plan's footholds need it: the swing knee bent at "
            "least this at touchdown (controller/planning/reach.py; the paper's gaits reach theirs with 30 and 28 deg)")
    quasi_dynamic_inward_m: float = param(
        0.02, lo=-0.05, hi=0.07, unit="m",
        doc="quasi-dynamic gait: the CoM goal over the next foot, this far from its centre toward the other foot "
            "(the paper: 0)")
    quasi_dynamic_transfer_s: float = param(
        1.5, lo=0.0, hi=5.0, unit="s",
        doc="quasi-dynamic gait: the shortest CoM transfer; in a shorter double support the lift-off waits for it")

    def __post_init__(self) -> None:
        object.__setattr__(self, "profile", choice(ComProfile, self.profile, "controller.com_plan.profile"))
        check_fields(self, "controller.com_plan.")


@dataclass(frozen=True)
class ComRegulatorParams:
    """The CoM regulator's PD and its filters (controller/static_gait/com_regulator.py, eq. 1b)."""

    kp_xy: float = param(40.0, lo=0.0, hi=400.0, unit="1/s^2", doc="CoM regulator P gain, horizontal")
    kd_xy: float = param(12.0, lo=0.0, hi=100.0, unit="1/s", doc="CoM regulator D gain, horizontal")
    kp_z: float = param(100.0, lo=0.0, hi=1000.0, unit="1/s^2", doc="CoM regulator P gain, vertical")
    kd_z: float = param(20.0, lo=0.0, hi=200.0, unit="1/s", doc="CoM regulator D gain, vertical")
    error_limit_m: float = param(0.05, lo=0.005, hi=0.5, unit="m", doc="bound on the horizontal CoM error fed to the PD")
    feedforward: bool = param(True, doc="use the desired CoM acceleration and velocity (1b feed-forward)")
    force_filter_s: float = param(0.02, lo=0.0, hi=0.2, unit="s",
                                  doc="time constant of the low-pass on the CoM regulator's f_P (0: none, as in the paper)")
    support_filter_s: float = param(0.0, lo=0.0, hi=0.2, unit="s",
                                    doc="time constant of the low-pass on the support's velocity in the CoM regulator's "
                                        "D term (0: none)")

    def __post_init__(self) -> None:
        check_fields(self, "controller.com_regulator.")
        if self.kd_xy == 0.0 and self.kp_xy > 0.0:
            raise ConfigError("must be > 0 when kp_xy > 0 (an undamped CoM oscillates)", key="controller.com_regulator.kd_xy")


@dataclass(frozen=True)
class ModelErrorParams:
    """The integral estimate of the weight and of a steady CoP offset (controller/estimation/model_error.py)."""

    ki_xy: float = param(10.0, lo=0.0, hi=200.0, unit="1/s^3",
                         doc="integral gain on the horizontal CoM error (a steady CoP offset, e.g. a CoM off the model's)")
    ki_z: float = param(50.0, lo=0.0, hi=500.0, unit="1/s^3",
                        doc="integral gain on the vertical CoM error (the weight estimate, e.g. a mass off the model's)")
    integral_limit_m_s2: float = param(0.6, lo=0.0, hi=3.0, unit="m/s^2",
                                       doc="bound on the horizontal integral correction (per kg of the model)")
    weight_correction_limit: float = param(0.4, lo=0.0, hi=0.9,
                                           doc="bound on the weight estimate's correction, as a fraction of the model's weight")
    leak_s: float = param(5.0, lo=0.0, hi=100.0, unit="s",
                          doc="time constant of the horizontal integral's leak (0: no leak)")

    def __post_init__(self) -> None:
        check_fields(self, "controller.model_error.")
