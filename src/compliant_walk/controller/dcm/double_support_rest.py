"""Dynamic gait: a walk that stops on both feet when the next stance foot cannot hold the DCM.

A push in double support moves the DCM while both feet are down; the plan then lifts the
foot it names, and a lateral error is left to the next stance foot alone. Stepping to
recover (step_recovery.py) predicts the DCM error at the next touchdown with the stance
ankle's CoP clipped to its sole: e' = omega (e - c(e)). Made from the double support's
state with the next stance sole, its CoP clipped REST_MARGIN_SHARE of a sole width inside
the sole's edges (the ankle does not hold the CoP at the very edge under a push), the
same prediction says whether that foot can hold the error: when the lateral error (across
the stance foot's planned yaw) it predicts at touchdown is larger than the error now and
than half of ``recovery_trigger_m``, the error grows on that foot and the swing would have
to step to catch it: toward the stance side it cannot, toward its own side only within the
foothold box of stepping to recover. Where no step reaches it, both feet can hold it: in any
cycle of the double support, :class:`DoubleSupportRest`

* replaces the phase's DCM piece by a rest at the capture point, projected into the hull
  of both soles shrunk by REST_POINT_SHARE of a sole width (the DCM law's reference at
  rest: xi = the rest point, xi_dot = 0, the VRP on it; the CoM comes to rest under it);
* and ends the walk there: the double support becomes the final stance (both feet loaded,
  no foot lifts). A commanded walk (dcm/commanded_walk.py) starts again from it on its
  next non-zero command, as from any final stance;
* and hands the DCM law's f_P to the distribution without its low-pass from then on
  (DcmRegulator.unfiltered; the walk's smooth torques are what the filter is for, and standing
  the push out needs the CoP at the sole's edge first), until such a command starts a walk
  (docs/design.md, "Stepping to recover": the low-pass dropped at rest).

With ``recovery_double_rest`` (off by default) it watches every double support that leads to a
swing; with ``recovery_first_rest`` alone (on), only the walk's first (the sequencer's first
phase, the start from rest), where stopping costs the walk nothing it had begun. With
``recovery_backward_rest`` (on) it also stops in every such double support for the error along
the heading, when the foothold it would need, less half the trigger, lies past the far edge of
the stance sole from the planned one (a forward step turned into a step back) while the measured
DCM moves that way faster than ``recovery_push_speed_m_s`` (1 m/s over 30 ms: a push).
In a forward walk the leaving foot already stands there, behind the DCM, and both feet hold it;
the swing, whose reference first carries it forward, would have to reverse (the retarget of a
swing moving forward lands it sliding). The prediction for it runs the double support's remaining
time first, with the CoP anywhere under both soles (docs/design.md, "Stopping for a step reversed").
With ``recovery_side_rest`` (on), beyond the double supports the lateral test watches, its part toward
the swing foot's side (beyond the foothold box's outer reach) stops the walk too, while the lateral
error moves out faster than the same speed; toward the stance side a crossing step may reach.

Going on with the planned walk from such a rest was tried: the next swing (the rear foot, a
whole stride of travel from standing) kicks the measured DCM about 7 cm forward within 50 ms
of its lift-off, which the nominal walk's lag at lift-off (the DCM up to 9 cm behind its
reference) takes up, and the stance foot tipped over its toe a step later.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from compliant_walk.controller.dcm.dcm_plan import K_HOLD, new_dcm_reference
from compliant_walk.controller.dcm.dcm_regulator import clip_to_support
from compliant_walk.controller.dcm.step_recovery import DEADBAND_SHARE, foothold_box, sole_size, touchdown_dcm_error
from compliant_walk.controller.interface.enums import DOUBLE, LEFT
from compliant_walk.controller.params.config import ControllerConfig
from compliant_walk.controller.params.footsteps import rotate_xy
from compliant_walk.controller.planning.gait_sequencer import FootstepPlan

N_CORNERS = 8
REST_MARGIN_SHARE = 0.25  # the prediction's CoP this share of a sole width inside the sole's edges
REST_POINT_SHARE = 0.5  # the rest point this share of a sole width inside the soles' hull (no farther out than a sole centre)
DCM_RATE_WINDOW_S = 0.03  # the measured DCM's velocity (along the heading; across: its error's) over this long [s]


class DoubleSupportRest:
    """Per double support of the dynamic gait: call :meth:`update` every cycle before the
    sequencer advances (DynamicGait.hold); ``dcm`` is the gait's DcmGait."""

    def __init__(self, config: ControllerConfig, sequencer, dcm, first_only: bool = False, lateral: bool = True,
                 along: bool = False, side: bool = False):
        """``lateral``: the lateral test, with ``first_only`` in the walk's first double support only (the
        start from rest); ``along``: the test along the heading (a reversed step), in every double support;
        ``side``: where the lateral test does not run, its part toward the swing foot's side under a push."""
        self.sequencer, self.dcm = sequencer, dcm
        self.first_only, self.lateral, self.along, self.side = first_only, lateral, along, side
        self.config = config
        self.band_m = DEADBAND_SHARE * config.recovery.trigger_m
        self.single_s = sequencer.gait.single_support_s
        self.rest_plan = np.zeros(2)  # the last rest point, in the plan frame [m]
        self.rests = 0  # walks stopped at rest so far
        self.predicted = (0.0, 0.0)  # the last touchdown error predicted, along and across the heading [m]
        self._yaw = 0.0  # the next stance foot's planned yaw [rad]
        self._scratch = new_dcm_reference()
        self._law = dcm.regulator.law.copy()  # the DCM law's record, its CoP margin the rest's
        self._both = np.ones(N_CORNERS, dtype=bool)
        self._foot = [np.arange(N_CORNERS) // 4 == side for side in (0, 1)]  # each foot's corners
        # views taken once (a recarray's field read builds its access in Python, microseconds each):
        # the law's record as bytes (copied whole each cycle), the reference's DCM, the scratch's
        self._law_bytes = self._law.view(np.ndarray).view(np.uint8)
        self._source_bytes = dcm.regulator.law.view(np.ndarray).view(np.uint8)
        law, ref, scratch = self._law.view(np.ndarray), dcm.reference.view(np.ndarray), self._scratch.view(np.ndarray)
        self._law_margin, self._law_touchdown, self._law_xi = law["margin"], law["touchdown"][0], law["xi"][0]
        self._ref_xi, self._scratch_xi, self._scratch_vrp = ref["xi"][0], scratch["xi"][0], scratch["vrp"][0]
        self._phase_key: tuple | None = None  # (index, phase) the next four are of
        self._stance, self._swing, self._width = 0, None, 0.0  # the next stance foot, the swing, its sole's width [m]
        self._length = 0.0  # ... and its sole's length [m]
        self._current = (0.0, 0.0)  # the DCM error now, along and across the heading [m]
        self.predicted_along = 0.0  # the touchdown error along the heading after the rest of the double support [m]
        self._planned = np.zeros(2)  # the swing's planned foothold from the stance foot's [m, plan frame]
        window = max(2, int(round(DCM_RATE_WINDOW_S / float(dcm.regulator.law[0].period))) + 1)
        self._track = np.zeros((window, 3))  # this double support's last (t [s], DCM along, its error across [m])
        self._tracked = 0  # checks of this double support so far
        self.dcm_rate = math.nan  # the measured DCM's velocity along the heading over the window [m/s] (nan: not yet)
        self.error_rate = math.nan  # ... and its error's across the heading [m/s]

    def update(self, t: float, state) -> bool:
        """At ``t`` [s] (``state``: the estimator's KinematicState), in a double support that
        leads to a swing: stop the walk at rest when the next stance foot cannot hold the DCM.
        True when it stopped it this cycle."""
        seq = self.sequencer
        phase = seq.phase
        if phase.kind != DOUBLE or phase.lifts_next is None or not math.isfinite(phase.duration_s):
            return False
        lateral = self.lateral and (not self.first_only or seq.index == 0)
        side = self.side and not lateral
        if not (lateral or side or self.along):
            return False
        self._predict(state, phase, t)
        if not ((lateral and self._lateral_cannot_hold(phase)) or (side and self._pushed_beyond_reach(phase))
                or (self.along and self._step_reversed())):
            return False
        self._rest(t, state, phase)
        return True

    def _predict(self, state, phase, t: float) -> None:
        """The DCM error predicted at the next touchdown (``predicted``, along and across the next
        stance foot's planned yaw), from the DCM law's last measured DCM and reference with the
        next stance sole's CoP clip about its centre; with ``along``, also ``predicted_along``: the
        same after the double support's remaining time with the CoP clipped to both soles (at
        ``t`` [s]), the along-heading component."""
        seq = self.sequencer
        if self._phase_key is None or self._phase_key[0] != seq.index or self._phase_key[1] is not phase:
            self._phase_key = (seq.index, phase)  # the next stance foot, the swing and its planned yaw
            self._stance = int(phase.lifts_next.other)
            swing = seq.phases[seq.index + 1] if seq.index + 1 < len(seq.phases) else None
            self._swing = swing
            self._yaw = seq.planned_yaw_rad(seq.stance_foothold(swing)) if swing is not None and swing.foothold else 0.0
            self._length, self._width = sole_size(state.corners, self._foot[self._stance], self._yaw)  # at its first check
            self._tracked = 0
        stance, swing = self._stance, self._swing
        self._scratch_xi[:] = self._ref_xi
        self._scratch_vrp[:] = state.sole_centres[stance]
        self._law_bytes[:] = self._source_bytes  # this cycle's law: its DCM, integral and gains
        self._law_margin[0] = REST_MARGIN_SHARE * self._width
        touchdown_dcm_error(self._law, self._scratch, state.corners, self._foot[stance], self.single_s)
        e, xi, ref_xi = self._law_touchdown, self._law_xi, self._ref_xi
        self.predicted = rotate_xy(float(e[0]), float(e[1]), -self._yaw)
        self._current = rotate_xy(float(xi[0] - ref_xi[0]), float(xi[1] - ref_xi[1]), -self._yaw)
        self._track_dcm(t, rotate_xy(float(xi[0]), float(xi[1]), -self._yaw)[0], self._current[1])
        self._planned = (seq.foothold_offset(swing)[:2] if swing is not None and swing.foothold is not None
                         else np.zeros(2))
        if self.along:  # the double support's rest first: the CoP anywhere under both soles, then the stance
            remaining_s = max(phase.duration_s - seq.elapsed_s(t), 0.0)  # (the call above wrote only the touchdown)
            touchdown_dcm_error(self._law, self._scratch, state.corners, self._both, remaining_s)
            self._law_xi[:2] = self._ref_xi[:2] + self._law_touchdown
            touchdown_dcm_error(self._law, self._scratch, state.corners, self._foot[stance], self.single_s)
            self.predicted_along = rotate_xy(float(e[0]), float(e[1]), -self._yaw)[0]

    def _track_dcm(self, t: float, xi_along_m: float, error_across_m: float) -> None:
        """Keep this check's measured DCM along the heading and its error across it; ``dcm_rate`` and
        ``error_rate`` [m/s] once the double support has been checked for DCM_RATE_WINDOW_S (the oldest
        of the window's checks to this one)."""
        track, n = self._track, len(self._track)
        oldest = track[self._tracked % n]  # the slot this check overwrites holds the window's oldest
        ready = self._tracked >= n and t > oldest[0]
        self.dcm_rate = (xi_along_m - oldest[1]) / (t - oldest[0]) if ready else math.nan
        self.error_rate = (error_across_m - oldest[2]) / (t - oldest[0]) if ready else math.nan
        oldest[0], oldest[1], oldest[2] = t, xi_along_m, error_across_m
        self._tracked += 1

    def _lateral_cannot_hold(self, phase) -> bool:
        """Whether the lateral error predicted grows past the error now and past half the
        trigger, and no step reaches it: toward the stance side, or toward the swing foot's side
        beyond the foothold box of stepping to recover (step_recovery.foothold_box)."""
        if not self._lateral_grows():
            return False
        if (1.0 if phase.lifts_next == LEFT else -1.0) * self.predicted[1] < 0.0:
            return True  # toward the stance side: no step reaches it
        return self._beyond_reach(phase)  # toward the swing foot's side: only beyond its reach

    def _lateral_grows(self) -> bool:
        """Whether the lateral error predicted at touchdown is larger than the error now and than half the trigger."""
        return abs(self.predicted[1]) > max(abs(self._current[1]), self.band_m)

    def _beyond_reach(self, phase) -> bool:
        """Whether the lateral error predicted, less half the trigger, moves the swing's foothold out
        of the foothold box of stepping to recover (step_recovery.foothold_box)."""
        lo, hi = foothold_box(self._planned, phase.lifts_next, self.config, self._yaw)
        shift = self.predicted[1] - math.copysign(self.band_m, self.predicted[1])
        return not lo[1] <= shift <= hi[1]

    def _pushed_beyond_reach(self, phase) -> bool:
        """The lateral test's part toward the swing foot's side (its error predicted beyond the foothold
        box's outer reach) while the lateral error moves that way faster than ``recovery_push_speed_m_s``.
        Toward the stance side a crossing step may reach it (step_recovery.inward_share), and the
        hardware set's lateral errors swing that way at up to 2 m/s (2 of its 100 draws stopped there)."""
        toward = 1.0 if phase.lifts_next == LEFT else -1.0
        if toward * self.predicted[1] <= 0.0 or not self._lateral_grows():
            return False
        return self._beyond_reach(phase) and toward * self.error_rate > self.config.recovery.push_speed_m_s

    def _step_reversed(self) -> bool:
        """Whether the error predicted along the heading, less half the trigger, would move the
        swing's foothold to the other side of the stance sole from the planned one, past its far
        edge (more than half a sole length from its centre; nearer, the step lands beside it): a
        forward step turned into a step back (the leaving foot already stands behind, and both
        feet hold the DCM), or a backward one into a step forward; and whether the measured DCM
        moves against the planned step (``dcm_rate``: backward in a forward walk) faster than
        ``recovery_push_speed_m_s``: a push. A DCM that lags its reference on the rocker
        board (12-33 cm behind, moving back at up to 0.5 m/s) is the swing's to catch up."""
        error = self.predicted_along
        if abs(error) <= self.band_m:
            return False
        planned = rotate_xy(float(self._planned[0]), float(self._planned[1]), -self._yaw)[0]
        needed = planned + error - math.copysign(self.band_m, error)
        return (planned * needed < 0.0 and abs(needed) > 0.5 * self._length
                and -math.copysign(1.0, planned) * self.dcm_rate > self.config.recovery.push_speed_m_s)

    def _rest(self, t: float, state, phase) -> None:
        """The phase's DCM piece a rest at the capture point, projected into the soles' hull,
        and the phase the walk's final stance."""
        dcm, seq = self.dcm, self.sequencer
        index = seq.index
        ref, law = dcm.reference[0], dcm.regulator.law[0]
        _, width = sole_size(state.corners, self._foot[int(phase.lifts_next.other)], self._yaw)
        x, y = clip_to_support(float(law.xi[0]), float(law.xi[1]), state.corners, self._both,
                               REST_POINT_SHARE * width)
        offset = ref.offset[:2]
        self.rest_plan[:] = (x - offset[0], y - offset[1])
        weight = dcm.left_weight(t)
        row = dcm.table[index]
        row.kind, row.duration = K_HOLD, 0.0
        row.xi0, row.vrp, row.v0 = self.rest_plan, self.rest_plan, (0.0, 0.0)
        row.com0 = ref.com[:2] - offset
        row.weight0 = row.weight1 = weight
        dcm.restart_piece(t)
        stance = dataclasses.replace(phase, duration_s=math.inf, to_midpoint=True, lifts_next=None)
        seq.replan(index, len(seq.plan.positions), FootstepPlan(np.zeros((0, 3)), np.zeros(0, dtype=np.int64)),
                   [stance])
        dcm.replan(dcm.table[:index + 1])
        self.rests += 1
        dcm.regulator.unfiltered(True)  # standing the push out: f_P as the law asks, at once
