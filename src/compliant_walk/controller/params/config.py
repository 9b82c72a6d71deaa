"""Parameters of the controller: the gait plan (offline, flat ground) and the gains.

Defaults are the paper's walking parameters (section III) and gains tuned on the shipped
model. Every field states its unit and valid range; instances validate themselves.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from compliant_walk.controller.params.footsteps import route_translations, swings_to_waypoints
from compliant_walk.controller.params.gait_region import check_gait_region
from compliant_walk.controller.params.presets import GAIT_MODES, controller_defaults, gait_defaults
from compliant_walk.errors import ConfigError
from compliant_walk.params import check_fields, check_value, param

TURN_STEP_DEFAULT_DEG = 15.0  # the turn per swing toward a goal's yaw [deg] (docs/design.md, "Turning")
# the sharpest turn per swing accepted [deg]: 45 turns 90 and 180 deg in every mode (feet within 2.3 deg of the
# goal); 60 puts the swing foot 30 deg from the trunk, past the hip yaw's 28.6 deg: feet 8-22 deg off at 180 deg
TURN_STEP_MAX_DEG = 45.0


@dataclass(frozen=True)
class GaitParams:
    """The offline walking pattern, set as if the ground were flat (paper III).

    A step value left out (None) is the mode's default (controller/params/presets.py), so
    ``GaitParams(mode="dynamic")`` is the gait a scenario file's ``mode = "dynamic"`` gives.
    """

    mode: str = param("static", choices=GAIT_MODES,
                      doc="static: CoM held over the stance foot; quasi-dynamic: III-C; dynamic: a DCM "
                          "reference tracked by a DCM law (docs/design.md, 'Dynamic walking (DCM)')")
    steps: int = param(10, lo=0, hi=10000, doc="number of swing steps; 0 stands in double support")
    # the ranges are the union over the modes of what walks; check_gait_region narrows them per mode.
    # Unset (None): the mode's default (controller/params/presets.py).
    step_length_m: float = param(None, lo=-0.2, hi=0.4, unit="m", doc="forward distance between successive footholds")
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

    def __post_init__(self) -> None:
        mode_field = next(f for f in dataclasses.fields(self) if f.name == "mode")
        check_value(mode_field, self.mode, "gait.mode")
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
GOAL_LEAST_X_M = {"quasi-dynamic": -0.4}  # the farthest back a goal walks, per mode [m]
GOAL_BACKWARD_FALLS = {"quasi-dynamic": "a goal 0.6 m back fell at its third step"}
DYNAMIC_BACKWARD_STEP_M = 0.2  # the longest backward step of the dynamic gait [m]


def check_goal(gait: GaitParams) -> None:
    """A goal (or waypoints) the plan can walk to: within GOAL_MAX_M, each leg of it (in its own
    heading) one the mode walks, and ``steps`` the swings it takes. Whether the hip yaw is free
    to turn is the scenario's check (scenarios/schema.py)."""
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
    for i, (x, y) in enumerate(route_translations(route)):  # each leg of the walk, in its own heading
        key = "gait.goal" if gait.waypoints is None else f"gait.goal[{i}]"
        where = "" if gait.waypoints is None else " (this waypoint from the last, in the heading there)"
        least_x = GOAL_LEAST_X_M.get(gait.mode)
        if least_x is not None and x < least_x - 1e-9:
            raise ConfigError(f"x {x!r} m{where}: the {gait.mode} gait walks backward to at most {abs(least_x)} m "
                              f"(measured: {GOAL_BACKWARD_FALLS[gait.mode]}); valid x >= {least_x} m", key=key)
        if gait.mode == "dynamic" and x < -1e-9 and abs(gait.step_length_m) > DYNAMIC_BACKWARD_STEP_M + 1e-9:
            raise ConfigError(f"{gait.step_length_m!r} m with a goal {abs(x)!r} m back{where} (gait.goal): the dynamic "
                              f"gait walks backward in steps of at most {DYNAMIC_BACKWARD_STEP_M} m (measured: with "
                              "0.4 m steps a goal 3 m back fell at the second step, and 2 m back with the mass x 0.9 "
                              "or x 1.1; with 0.2 m steps both walk); valid |step_length| <= "
                              f"{DYNAMIC_BACKWARD_STEP_M} m", key="gait.step_length")
        if gait.mode == "quasi-dynamic" and abs(x) > 1e-9 and abs(y) > 1e-9:
            raise ConfigError(f"[{x!r}, {y!r}] m{where}: the quasi-dynamic gait walks to a goal straight ahead, behind "
                              "or to the side, not on a diagonal (measured: [0.4, -0.1] and [0.8, 0.3] fell at the "
                              "second step); valid: x = 0 or y = 0 (the static and dynamic gaits walk diagonals)",
                              key=key)
    x, y, _ = gait.goal
    need = swings_to_waypoints(route, gait.step_length_m, gait.step_width_m, gait.turn_step_deg)
    if gait.steps != need:
        where = f"[{x!r}, {y!r}] m" if gait.waypoints is None else f"{len(route)} waypoints"
        raise ConfigError(f"the walk to {where} takes {need} steps (step_length {gait.step_length_m!r} m, turn_step "
                          f"{gait.turn_step_deg!r} deg); got steps = {gait.steps}: leave steps out or set it to {need}",
                          key="gait.steps")


FIVE = 5  # gains per leg, in the order hip roll, hip pitch, knee, ankle pitch, ankle roll


@dataclass(frozen=True)
class ControllerConfig:
    """Gains and shaping constants; the scenario's ``[controller]`` table sets any of them."""

    com_height_m: float = param(0.76, lo=0.3, hi=1.5, unit="m",
                                 doc="desired CoM height above the stance sole (a scenario also checks it against its "
                                     "robot: TaeMu [0.55, 0.8] m)")
    com_kp_xy: float = param(40.0, lo=0.0, hi=400.0, unit="1/s^2", doc="CoM regulator P gain, horizontal")
    com_kd_xy: float = param(12.0, lo=0.0, hi=100.0, unit="1/s", doc="CoM regulator D gain, horizontal")
    com_kp_z: float = param(100.0, lo=0.0, hi=1000.0, unit="1/s^2", doc="CoM regulator P gain, vertical")
    com_kd_z: float = param(20.0, lo=0.0, hi=200.0, unit="1/s", doc="CoM regulator D gain, vertical")
    com_error_limit_m: float = param(0.05, lo=0.005, hi=0.5, unit="m", doc="bound on the horizontal CoM error fed to the PD")
    com_profile: str = param("quintic", choices=("cubic", "quintic"),
                             doc="CoM transfer profile: the paper's cubic, or a quintic without acceleration steps")
    feedforward: bool = param(True, doc="use the desired CoM acceleration and velocity (1b feed-forward)")
    stance_com_forward_m: float = param(0.04, lo=-0.1, hi=0.1, unit="m",
                                        doc="single-support CoM target ahead of the sole centre in the walking "
                                            "direction (behind it when walking backward)")
    stance_goal_shift_limit_m: float = param(0.04, lo=0.0, hi=0.1, unit="m", doc="bound on the shift of each CoM "
                                             "goal by the CoM offset the horizontal integral measures (0: no shift)")
    stance_com_inward_m: float = param(0.04, lo=-0.05, hi=0.07, unit="m", doc="single-support CoM target toward the other foot")
    joint_damping_nms_rad: float = param(5.0, lo=0.0, hi=50.0, unit="N m s/rad",
                                         doc="D of eq. (6); damps the legs when the board stops at a limit "
                                             "(scenario files may also spell it joint_damping_nms)")
    base_kp_nm_rad: float = param(300.0, lo=0.0, hi=5000.0, unit="N m/rad", doc="trunk roll/pitch stiffness at the stance hips")
    base_kd_nms_rad: float = param(30.0, lo=0.0, hi=500.0, unit="N m s/rad", doc="trunk roll/pitch damping at the stance hips")
    swing_kp: tuple = param((400.0, 400.0, 400.0, 150.0, 60.0), lo=0.0, hi=5000.0, length=FIVE, unit="N m/rad",
                            doc="swing PD stiffness: hip roll, hip pitch, knee, ankle pitch, ankle roll")
    swing_kd: tuple = param((12.0, 12.0, 12.0, 4.0, 2.0), lo=0.0, hi=200.0, length=FIVE, unit="N m s/rad",
                            doc="swing PD damping, same joint order")
    soften_from: float = param(0.75, lo=0.0, hi=1.0, doc="swing phase fraction after which the swing gains are lowered")
    soften_leg_scale: float = param(0.3, lo=0.0, hi=1.0, doc="hip and knee gain factor at touchdown")
    soften_ankle_scale: float = param(0.1, lo=0.0, hi=1.0, doc="ankle gain factor at touchdown")
    swing_horizontal_fraction: float = param(0.85, lo=0.3, hi=1.0, doc="swing phase fraction by which the horizontal motion ends")
    swing_pd_ramp_s: float = param(0.1, lo=0.0, hi=1.0, unit="s", doc="swing PD ramp-in after lift-off")
    contact_ramp_s: float = param(0.9, lo=0.0, hi=2.0, unit="s",
                                  doc="corner-force ramp before lift-off and after touchdown (at most the double "
                                      "support, quasi-dynamic 0.75 of it)")
    force_filter_s: float = param(0.02, lo=0.0, hi=0.2, unit="s",
                                  doc="time constant of the low-pass on the CoM regulator's f_P (0: none, as in the paper)")
    support_filter_s: float = param(0.0, lo=0.0, hi=0.2, unit="s",
                                    doc="time constant of the low-pass on the support's velocity in the CoM regulator's "
                                        "D term (0: none)")
    corner_force_floor_n: float = param(10.0, lo=0.0, hi=100.0, unit="N", doc="least vertical force per supporting corner")
    floor_relief_least: float = param(0.2, lo=0.0, hi=1.0, doc="least factor on the corner floor while the desired "
                                      "CoP lies outside the support (1: the floor never gives way)")
    floor_relief_start_m: float = param(0.01, lo=0.0, hi=0.5, unit="m", doc="desired CoP this far from the realised "
                                        "one before the corner floor starts to give way")
    floor_relief_span_m: float = param(0.02, lo=1e-3, hi=0.5, unit="m", doc="further distance over which the floor "
                                       "reaches its least factor")
    floor_relief_ramp_s: float = param(0.02, lo=0.0, hi=1.0, unit="s", doc="time the floor's factor takes at least "
                                       "to move from 1 to 0")
    floor_relief_trunk_least: float = param(0.0, lo=0.0, hi=1.0, doc="factor on the trunk's roll/pitch gains when "
                                            "the floor is at its least (they follow the floor's factor; 1: never lowered)")
    force_through_com: bool = param(True, doc="horizontal ground force from the CoP the corner forces realise, "
                                              "so the total passes through the CoM when the desired CoP is outside")
    moment_weight: float = param(1.0, lo=1e-6, hi=1e6, doc="weight of the moment rows of eqs. (3)-(5) against the sum row")
    force_regularisation: float = param(1e-4, lo=1e-9, hi=1.0, unit="1/m^2", doc="Tikhonov weight of the force QP")
    force_smoothing: float = param(1e-3, lo=0.0, hi=1.0, unit="1/m^2",
                                   doc="weight of the force QP's pull toward last cycle's corner forces (0: none)")
    early_touchdown: bool = param(True, doc="end single support when the swing foot is found in contact")
    touchdown_force_n: float = param(60.0, lo=5.0, hi=600.0, unit="N",
                                     doc="estimated swing-foot force, above its free-swing mean, taken as touchdown")
    touchdown_filter_s: float = param(0.01, lo=0.0, hi=0.1, unit="s",
                                      doc="time constant of the low-pass on the touchdown observer's force estimate")
    touchdown_noise_factor: float = param(4.0, lo=0.0, hi=20.0,
                                          doc="touchdown also needs the force above its free-swing mean by this many "
                                              "free-swing standard deviations")
    com_ki_xy: float = param(10.0, lo=0.0, hi=200.0, unit="1/s^3",
                             doc="integral gain on the horizontal CoM error (a steady CoP offset, e.g. a CoM off the model's)")
    com_ki_z: float = param(50.0, lo=0.0, hi=500.0, unit="1/s^3",
                            doc="integral gain on the vertical CoM error (the weight estimate, e.g. a mass off the model's)")
    com_integral_limit_m_s2: float = param(0.6, lo=0.0, hi=3.0, unit="m/s^2",
                                           doc="bound on the horizontal integral correction (per kg of the model)")
    weight_correction_limit: float = param(0.4, lo=0.0, hi=0.9,
                                           doc="bound on the weight estimate's correction, as a fraction of the model's weight")
    com_integral_leak_s: float = param(5.0, lo=0.0, hi=100.0, unit="s",
                                       doc="time constant of the horizontal integral's leak (0: no leak)")
    lift_off_capture_tolerance_m: float = param(
        0.05, lo=0.005, hi=0.5, unit="m",
        doc="the foot that lifts next is unloaded only while the horizontal capture-point error "
            "(CoM error + velocity error / omega) is below this; otherwise the lift-off waits")
    lift_off_max_wait_s: float = param(3.0, lo=0.0, hi=20.0, unit="s",
                                       doc="the longest a lift-off waits for the capture point (0: never)")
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
    gyro_filter_s: float = param(0.01, lo=0.0, hi=0.1, unit="s", doc="time constant of the low-pass on the gyro (0: none)")
    swing_anchor_filter_s: float = param(0.05, lo=0.0, hi=0.5, unit="s",
                                         doc="time constant of the low-pass on the stance sole that anchors the swing reference")
    dcm_gain_per_s: float = param(3.0, lo=0.0, hi=30.0, unit="1/s",
                                  doc="dynamic gait: k of the DCM law, the rate at which a DCM error decays")
    dcm_ki_per_s2: float = param(2.25, lo=0.0, hi=50.0, unit="1/s^2",
                                 doc="dynamic gait: gain on the DCM error's leaky integral (a steady lag of the DCM)")
    step_recovery: bool = param(True, doc="dynamic gait: move the swing's foothold mid-swing when the DCM "
                                          "predicted at touchdown is off its reference by more than "
                                          "recovery_trigger_m (docs/design.md, 'Stepping to recover')")
    recovery_trigger_m: float = param(0.08, lo=0.005, hi=0.5, unit="m",
                                      doc="dynamic gait: the predicted touchdown DCM error (largest of x, y) "
                                          "from which a swing steps to recover")
    recovery_max_step_m: float = param(0.55, lo=0.0, hi=0.8, unit="m",
                                       doc="dynamic gait: a recovery foothold at most this far ahead of or "
                                           "behind the stance sole centre")
    recovery_min_width_m: float = param(0.18, lo=0.0, hi=0.6, unit="m",
                                        doc="dynamic gait: a recovery foothold at least this far beside the "
                                            "stance sole centre, toward its own side (the legs never cross)")
    recovery_max_inward_m: float = param(0.0, lo=0.0, hi=0.4, unit="m",
                                         doc="dynamic gait: a recovery foothold at most this much closer to the "
                                             "stance foot than planned (0: never inward; with mass x 0.9 and encoder "
                                             "noise inward steps near the end of a walk fell)")
    recovery_max_width_m: float = param(0.45, lo=0.0, hi=0.8, unit="m",
                                        doc="dynamic gait: a recovery foothold at most this far beside the stance "
                                            "sole centre")

    drive_hip_yaw: bool = param(False, doc="the robot's hip-yaw joints are free (set from [plant] lock_hip_yaw, not "
                                           "in a file): the "
                                           "stance hips turn the trunk to its yaw reference and the swing servo "
                                           "turns the swing foot (docs/design.md, 'Turning')")
    trunk_yaw_kp_nm_rad: float = param(300.0, lo=0.0, hi=5000.0, unit="N m/rad",
                                       doc="with drive_hip_yaw: trunk yaw stiffness at the stance hips")
    trunk_yaw_kd_nms_rad: float = param(30.0, lo=0.0, hi=500.0, unit="N m s/rad",
                                        doc="with drive_hip_yaw: trunk yaw damping at the stance hips")
    swing_yaw_kp_nm_rad: float = param(200.0, lo=0.0, hi=5000.0, unit="N m/rad",
                                       doc="with drive_hip_yaw: swing hip-yaw servo stiffness")
    swing_yaw_kd_nms_rad: float = param(8.0, lo=0.0, hi=200.0, unit="N m s/rad",
                                        doc="with drive_hip_yaw: swing hip-yaw servo damping")

    def __post_init__(self) -> None:
        check_fields(self, "controller.")
        if self.recovery_min_width_m > self.recovery_max_width_m:
            raise ConfigError(f"recovery_min_width_m ({self.recovery_min_width_m} m) must not exceed "
                              f"recovery_max_width_m ({self.recovery_max_width_m} m)",
                              key="controller.recovery_min_width_m")
        if self.com_kd_xy == 0.0 and self.com_kp_xy > 0.0:
            raise ConfigError("com_kd_xy must be > 0 when com_kp_xy > 0 (an undamped CoM oscillates)",
                              key="controller.com_kd_xy")


def default_config(mode: str = "static") -> ControllerConfig:
    """The gains of the gait ``mode`` on the shipped TaeMu: the field defaults, with the mode's
    own (controller/params/presets.py) in their place."""
    return ControllerConfig(**controller_defaults(mode))
