"""Dynamic gait: stepping to recover, a capture-based move of the swing's foothold mid-swing.

From the controller's own estimate only (docs/design.md, "Stepping to recover"): with e the
DCM error (measured DCM minus its reference, in G) and r the reference's VRP on the stance
foot, the DCM law commands the CoP p = r + e (1 + k / omega) + k_i I / omega, clipped to the
stance foot; with xi_dot = omega (xi - p) the error then obeys

    e' = omega (e - c(e)),   c(e) = clip(e (1 + k / omega) + k_i I / omega)

(per axis, the clip to the stance foot's extent about r, less the law's 1 cm margin). An
unclipped law decays the error at rate k; a clipped one lets it grow. :func:`touchdown_dcm_error`
integrates this to the end of the planned single support: e_td, the error the DCM will have
at touchdown with the ankle doing what it can. The plan's reference is re-expressed through
the landed foot (dcm_plan.dcm_reference), so a foot that lands d off its foothold moves the
reference's DCM by d over the double support that follows: landing it e_td off cancels
the error. :func:`capture_foothold` therefore places the foothold at the planned one plus
e_td, within the kinematic limits (forward and back at most ``recovery_max_step_m`` from
the stance sole, beside it between ``recovery_min_width_m`` and ``recovery_max_width_m``
toward the swing foot's own side, so the legs never cross, and at most
``recovery_max_inward_m`` inward of the planned width, by default not at all), and :class:`StepRecovery`
retargets the swing (controller/swing/retarget.py) once the largest component of e_td has
exceeded ``recovery_trigger_m`` for PERSIST_CYCLES cycles in a row, between EARLIEST_SHARE
and LATEST_SHARE of the single support, and again each time the foothold it needs moves by
RETARGET_STEP_M. The foothold moves by e_td less a deadband of half the trigger per axis:
what is left the next double support absorbs, as it does the walk's own error (the DCM
error swings by +-5 cm within each nominal step, with the CoP at the heel late in it).
"""

from __future__ import annotations

import math

import numpy as np

from compliant_walk.controller.dcm.dcm_plan import DCM_REFERENCE
from compliant_walk.controller.dcm.dcm_regulator import DCM_LAW
from compliant_walk.controller.dcm.step_timing import touchdown_timing
from compliant_walk.controller.dcm.support_extent import support_clip
from compliant_walk.controller.interface.enums import LEFT, Foot
from compliant_walk.controller.interface.gait import Hold, HoldReason
from compliant_walk.controller.kernels.jit import kernel
from compliant_walk.controller.params.config import ControllerConfig
from compliant_walk.controller.params.footsteps import rotate_xy

EULER_STEP_S = 0.005  # the prediction's integration step [s]
RETARGET_STEP_M = 0.005  # a swing is retargeted again once the foothold it needs moved this far [m]
EARLIEST_SHARE = 0.1  # no retarget before this share of the single support (the DCM settles from the transfer) ...
LATEST_SHARE = 0.85  # ... nor after this share ...
SETTLE_S = 0.12      # ... and a retarget's shift is done this long after it (at least) ...
HORIZONTAL_CAP_SHARE = 0.9  # ... and by this share of the single support at the latest
SOLE_CLEARANCE_M = 0.03  # the soles' guard keeps this gap between the soles seen from above [m]
PERSIST_CYCLES = 5  # a swing is first retargeted once the trigger was exceeded this many cycles in a row
DEADBAND_SHARE = 0.5  # the foothold moves by the predicted error less this share of the trigger, per axis
EARLIER_S = 0.03  # step timing lands a swing early only when this much (or more) sooner than planned [s]
OUT_OF_REACH_M = 0.005  # ... and only when the planned touchdown's foothold is clipped by this much [m]


@kernel("f8(law, reference, f8[:, :], b1[:], f8)", writes=("law",),
        records={"law": DCM_LAW, "reference": DCM_REFERENCE})
def touchdown_dcm_error(law, reference, corners, supporting, remaining_s):
    """The DCM error predicted at touchdown, ``remaining_s`` [s] from now, into ``law.touchdown``
    [m, G]; returns its largest component's magnitude [m]. ``law``: the DCM law's record
    (dcm_regulator.DCM_LAW: its omega [1/s], gain k [1/s], k_i [1/s^2] and clip margin [m], the
    measured DCM ``xi`` and the error's ``integral``); ``reference``: this cycle's DCM reference
    (dcm_plan.DCM_REFERENCE: its ``xi`` and ``vrp``); ``corners`` (8, 3) in G with the ``supporting``
    mask: the stance foot."""
    w, ref = law[0], reference[0]
    omega, gain, ki, margin, out = w.omega, w.gain, w.ki, w.margin, w.touchdown
    n = max(1, int(math.ceil(remaining_s / EULER_STEP_S)))
    h = max(remaining_s, 0.0) / n
    largest = 0.0
    for i in range(2):
        lo, hi = support_clip(corners, supporting, i, ref.vrp[i], margin)
        e = w.xi[i] - ref.xi[i]
        bias = ki * w.integral[i] / omega
        for _ in range(n):
            c = min(max(e * (1.0 + gain / omega) + bias, lo), hi)
            e += h * omega * (e - c)
        out[i] = e
        largest = max(largest, abs(e))
    return largest


def inward_share(x_m: float, foot_length_m: float, foot_width_m: float) -> float:
    """How far a crossing step may come inward at ``x_m`` [m] ahead of (or behind) the stance
    sole centre, in the heading frame: 0 within one sole length (the soles would touch), 1
    from one sole length plus half a sole width on (in line with the stance foot), linear between."""
    if foot_length_m <= 0.0 or foot_width_m <= 0.0:
        return 0.0
    return min(max((abs(x_m) - foot_length_m) / (0.5 * foot_width_m), 0.0), 1.0)


def capture_foothold(planned_rel_stance: np.ndarray, touchdown_error: np.ndarray, swing: Foot,
                     config: ControllerConfig, heading_rad: float = 0.0,
                     foot_length_m: float = 0.0, foot_width_m: float = 0.0) -> np.ndarray:
    """(2,) the recovery foothold's x, y from the stance sole centre [m, G]: the planned one
    (``planned_rel_stance``, x, y) moved by the predicted touchdown DCM error
    (``touchdown_error``, x, y [m]), within the kinematic limits of ``config`` for the
    ``swing`` foot (its side: +y for the left foot), taken along the robot's heading
    ``heading_rad`` [rad, yaw in G]. With ``recovery_crossing`` and the stance sole's
    ``foot_length_m`` and ``foot_width_m`` [m] given, a foothold ahead of or behind the stance
    sole by more than a sole length may also come inward, down to in line with the stance
    foot (:func:`inward_share`)."""
    gx = float(planned_rel_stance[0] + touchdown_error[0])
    gy = float(planned_rel_stance[1] + touchdown_error[1])
    x, y = rotate_xy(gx, gy, -heading_rad)  # in the heading frame
    px, py = rotate_xy(float(planned_rel_stance[0]), float(planned_rel_stance[1]), -heading_rad)
    rec = config.recovery
    reach = rec.max_step_m
    bound = max(reach, abs(px))  # a planned foothold is never pulled in
    x = min(max(x, -bound), bound)
    side = 1.0 if swing == LEFT else -1.0
    width = side * float(py)  # the planned width, beside the stance foot toward the swing foot's side
    min_width, max_inward = rec.min_width_m, rec.max_inward_m
    if rec.crossing:
        share = inward_share(x, foot_length_m, foot_width_m)
        min_width, max_inward = (1.0 - share) * min_width, max_inward + share * max(width, 0.0)
    inner = min(max(min_width, width - max_inward), width)
    y = side * min(max(side * y, inner), max(rec.max_width_m, width))
    return np.array(rotate_xy(x, y, heading_rad))


def foothold_box(planned_rel_stance: np.ndarray, swing: Foot, config: ControllerConfig,
                 heading_rad: float = 0.0, foot_length_m: float = 0.0,
                 foot_width_m: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The (2,) lower and upper bounds of the foothold's shift from the planned one [m, in the
    heading frame] that step_recovery.capture_foothold allows the ``swing`` foot (with
    ``recovery_crossing``, its inward limit as at the planned distance ahead)."""
    px, py = rotate_xy(float(planned_rel_stance[0]), float(planned_rel_stance[1]), -heading_rad)
    rec = config.recovery
    bound = max(rec.max_step_m, abs(px))
    side = 1.0 if swing == LEFT else -1.0
    width = side * py
    min_width, max_inward = rec.min_width_m, rec.max_inward_m
    if rec.crossing:
        share = inward_share(px, foot_length_m, foot_width_m)
        min_width, max_inward = (1.0 - share) * min_width, max_inward + share * max(width, 0.0)
    inner = min(max(min_width, width - max_inward), width)
    outer = max(rec.max_width_m, width)
    lo_y, hi_y = (inner - width, outer - width) if side > 0 else (width - outer, width - inner)
    return np.array([-bound - px, lo_y]), np.array([bound - px, hi_y])


def sole_size(corners: np.ndarray, supporting: np.ndarray, heading_rad: float) -> tuple[float, float]:
    """The length and width [m] of the supporting sole (``corners`` (8, 3) in G, the ``supporting``
    mask), along and across the heading ``heading_rad`` [rad]."""
    pts = np.asarray(corners)[np.asarray(supporting, dtype=bool), :2]
    if len(pts) < 2:
        return 0.0, 0.0
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    along, across = pts @ np.array([c, s]), pts @ np.array([-s, c])
    return float(np.ptp(along)), float(np.ptp(across))


class StepRecovery:
    """The per-swing state of stepping to recover: call :meth:`reset` at each lift-off and
    :meth:`update` every single-support cycle after the DCM law."""

    def __init__(self, config: ControllerConfig, error: np.ndarray | None = None, law=None, reference=None):
        """``error``: the (2,) buffer the prediction is written to (DcmGait.touchdown_error; None: a new one);
        ``law``, ``reference``: the DCM law's and reference's records (DcmGait's), for step timing."""
        self.config = config
        self.law, self.reference = law, reference
        self.timing = config.recovery.step_timing and law is not None
        self.timed = False  # whether this swing's touchdown was moved earlier
        self.advance: Hold | None = None  # the clock's advance step timing asks of the sequencer (taken once)
        self.timed_steps = 0  # swings landed early so far
        self._scan = np.zeros(3)  # touchdown_timing's output
        self.foot_m = (0.0, 0.0)  # the stance sole's length and width [m] (recovery_crossing), from its corners
        self.error = np.zeros(2) if error is None else error  # the last predicted touchdown DCM error [m, G]
        self.active = False  # whether this swing has been retargeted
        self.enabled = True  # whether this swing may be (not the walk's last)
        self.foothold = np.zeros(2)  # where it was sent last, from the stance sole [m]
        self.planned = np.zeros(2)  # its planned foothold, from the stance sole [m]
        self.heading_rad = 0.0  # the stance foot's planned yaw, along which the limits lie [rad]
        self._over = 0  # cycles in a row the trigger was exceeded (before this swing's first retarget)
        self._unchecked = False  # whether this swing's need of the soles' guard is still to be decided
        self.steps = 0  # swings retargeted so far
        self.largest_shift_m = 0.0  # the largest distance a foothold was moved [m]

    def reset(self, planned_rel_stance: np.ndarray, heading_rad: float = 0.0, last: bool = False) -> None:
        """A new swing toward ``planned_rel_stance`` (from the stance sole [m]), its limits
        along the stance foot's planned yaw ``heading_rad`` [rad]; ``last``: the walk's last
        swing, which closes it and is not retargeted unless ``recovery_closing`` (its 0.8 s double
        support to rest absorbs the error; with mass x 0.9 and encoder noise its start tripped the trigger)."""
        self.enabled = not last
        self.active = False
        self.timed = False
        self.advance = None
        self.heading_rad = heading_rad
        self._over = 0
        self.planned[:] = planned_rel_stance[:2]
        self._unchecked = self.config.recovery.crossing  # the soles' guard is decided at the swing's first update

    def remaining_s(self, elapsed_s: float, duration_s: float) -> float:
        """In a single-support cycle ``elapsed_s`` [s] into a swing of ``duration_s``: the time
        to its touchdown [s] if the touchdown DCM error is to be predicted this cycle, else -1."""
        if not self.enabled or elapsed_s > LATEST_SHARE * duration_s or elapsed_s < EARLIEST_SHARE * duration_s:
            return -1.0
        return duration_s - elapsed_s

    def update(self, largest: float, elapsed_s: float, duration_s: float, t: float, swing_foot: Foot,
               swing_leg, corners: np.ndarray | None = None, supporting: np.ndarray | None = None) -> None:
        """A cycle for which :meth:`remaining_s` was >= 0 and the prediction was made (into
        ``self.error``; ``largest``: its largest component's magnitude [m], as
        :func:`touchdown_dcm_error` returns it): retarget ``swing_leg`` (a SwingLeg) when it needs it;
        with step timing (``corners`` (8, 3) in G and the ``supporting`` mask: the stance foot) land it
        early when the planned touchdown's foothold is out of reach (:meth:`_land_early`)."""
        if self._unchecked and corners is not None and supporting is not None:
            self._guard_after_crossing(swing_foot, swing_leg, corners, supporting)
        trigger = self.config.recovery.trigger_m
        if not self.active:
            self._over = self._over + 1 if largest >= trigger else 0
            if self._over < PERSIST_CYCLES:
                return
        band = DEADBAND_SHARE * trigger
        moved = self.error - np.clip(self.error, -band, band)
        goal = capture_foothold(self.planned, moved, swing_foot, self.config, self.heading_rad, *self.foot_m)
        if (self.timing and not self.timed and corners is not None
                and float(np.hypot(*(self.planned + moved - goal))) > OUT_OF_REACH_M
                and self._land_early(elapsed_s, duration_s, t, swing_foot, swing_leg, corners, supporting, band)):
            return
        if self.active and abs(goal[0] - self.foothold[0]) < RETARGET_STEP_M and \
                abs(goal[1] - self.foothold[1]) < RETARGET_STEP_M:
            return
        if not self.active:
            self.steps += 1
        self.active = True
        self.foothold[:] = goal
        self.largest_shift_m = max(self.largest_shift_m, float(np.hypot(*(goal - self.planned))))
        horizontal = swing_leg.horizontal_fraction * duration_s
        by_s = min(max(horizontal, elapsed_s + SETTLE_S), HORIZONTAL_CAP_SHARE * duration_s)
        swing_leg.retarget(t, goal, by_s)

    def _land_early(self, elapsed_s: float, duration_s: float, t: float, swing_foot: Foot, swing_leg,
                    corners: np.ndarray, supporting: np.ndarray, band: float) -> bool:
        """Scan the touchdown time (step_timing.touchdown_timing) from the earliest the swing may
        land (``min_single_share`` of the single support, and SETTLE_S from now) to the planned
        one; when the chosen one is EARLIER_S sooner or more, retarget ``swing_leg`` to the
        foothold its error needs and land it then, and ask the sequencer to advance its clock to
        it (:attr:`advance`). True when it did."""
        remaining = duration_s - elapsed_s
        earliest = max(self.config.recovery.min_single_share * duration_s, elapsed_s + SETTLE_S) - elapsed_s
        if earliest > remaining - EARLIER_S:
            return False
        lo, hi = foothold_box(self.planned, swing_foot, self.config, self.heading_rad, *self.foot_m)
        scan = self._scan
        touchdown_timing(self.law, self.reference, corners, supporting, remaining, earliest, np.vstack((lo, hi)),
                         self.heading_rad, band, scan)
        after = float(scan[0])
        if after > remaining - EARLIER_S:
            return False
        error = scan[1:3]
        goal = capture_foothold(self.planned, error - np.clip(error, -band, band), swing_foot, self.config,
                                self.heading_rad, *self.foot_m)
        if not self.active:
            self.steps += 1
        self.active = self.timed = True
        self.timed_steps += 1
        self.foothold[:] = goal
        self.largest_shift_m = max(self.largest_shift_m, float(np.hypot(*(goal - self.planned))))
        swing_leg.land_by(t, goal, after)
        self.advance = Hold(HoldReason.STEP_TIMING, after - remaining, t, 0.0)
        return True

    def _guard_after_crossing(self, swing_foot: Foot, swing_leg, corners: np.ndarray, supporting: np.ndarray) -> None:
        """With ``recovery_crossing``, once per swing: a swing that starts less than a sole width plus
        SOLE_CLEARANCE_M beside its stance sole (it follows a crossing step) keeps its sole that far
        beside the stance sole until it has passed it (retarget.keep_clear). The crossing swing itself is not guarded: it
        starts beside its stance sole at the gait's width, and any guard on it (ramped out over 1
        to 7.5 cm) made every push toward the stance side fall, from 12 N s (docs/design.md,
        "Stepping to recover")."""
        self._unchecked = False
        if self.foot_m[0] == 0.0:
            self.foot_m = sole_size(corners, supporting, self.heading_rad)
        side = 1.0 if swing_foot == LEFT else -1.0
        dx, dy = corners[~supporting, :2].mean(axis=0) - corners[supporting, :2].mean(axis=0)
        beside = float(-np.sin(self.heading_rad) * dx + np.cos(self.heading_rad) * dy)
        width = self.foot_m[1] + SOLE_CLEARANCE_M
        if side * beside < width:
            swing_leg.keep_clear(width, *self.foot_m, (float(dx), float(dy)))

    def take_advance(self) -> Hold | None:
        """The clock's advance :meth:`update` asked for last (then forgotten)."""
        hold, self.advance = self.advance, None
        return hold
