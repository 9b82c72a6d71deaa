"""The dynamic gait as a :class:`~compliant_walk.controller.interface.gait.Gait`: the DCM
reference and law of dcm_gait.py in place of (1a) and (1b) (docs/design.md, "Dynamic walking
(DCM)"), with stepping to recover (step_recovery.py; docs/design.md, "Stepping to recover")."""

from __future__ import annotations

import math

import numpy as np

from compliant_walk.controller.dcm.dcm_gait import LATE_TOUCHDOWN_MAX_S, DcmGait, contact_ramp_s
from compliant_walk.controller.dcm.double_support_rest import DoubleSupportRest
from compliant_walk.controller.dcm.slip_watch import SlipWatch
from compliant_walk.controller.dcm.step_recovery import StepRecovery
from compliant_walk.controller.dcm.toe_off import sole_half_length_m
from compliant_walk.controller.interface.enums import SINGLE, Foot
from compliant_walk.controller.interface.gait import Gait, GaitContext, Hold
from compliant_walk.controller.static_gait.com_trajectory import new_com_reference
from compliant_walk.controller.static_gait.floor_relief import FloorRelief
from compliant_walk.controller.swing.contact_estimation import waits_for_contact

# a late touchdown's wait: a goal follow_ground raised is back at the plan's after this share of it, the rest
# left for the foot to be felt there (over the whole wait a 10 % lighter robot's stairs fell after the top)
FOLLOWED_DOWN_SHARE = 0.5


class DynamicGait(Gait):
    """The DCM gait: one kernel call per cycle for its reference and law (the bench reports
    it under com_regulator); the swing leg retargeted when the touchdown DCM error asks."""

    def __init__(self, ctx: GaitContext):
        cfg = ctx.config
        self.sequencer, self.swing, self.model_error, self.period_s = ctx.sequencer, ctx.swing, ctx.model_error, ctx.period_s
        self.dcm = DcmGait(ctx.sequencer, cfg, ctx.mass_kg, ctx.gravity_m_s2, ctx.period_s,
                           sole_half_length_m(ctx.estimator.model, ctx.estimator.corner_ids))
        ctx.swing.use_momentum_buffer(self.dcm.swing_moment)  # the swing leg's moment, straight into the law
        self.recovery = (StepRecovery(cfg, self.dcm.touchdown_error, self.dcm.regulator.law, self.dcm.reference)
                         if cfg.recovery.enabled else None)
        rec = cfg.recovery
        rests = rec.enabled and (rec.double_rest or rec.first_rest or rec.backward_rest or rec.side_rest)
        self.rest = (DoubleSupportRest(cfg, ctx.sequencer, self.dcm, first_only=not rec.double_rest,
                                       lateral=rec.double_rest or rec.first_rest, along=rec.backward_rest,
                                       side=rec.side_rest)
                     if rests else None)
        self.regulator = self.dcm.regulator
        self.closing = cfg.recovery.closing  # whether the closing swing steps to recover
        self.ramp_s = contact_ramp_s(cfg, ctx.gait.double_support_s)  # the corner-force ramps [s]
        self.reference = new_com_reference()  # the CoM reference of this cycle's DCM reference
        self.com_desired = self.reference[0].pos  # its desired CoM in G [m] (a view)
        self.trunk_gains = ctx.torque_gains  # the configured, every cycle
        self.floor = FloorRelief(cfg.floor_relief, ctx.torque_gains, ctx.period_s)  # the corner floor at rest only
        law = self.regulator.law[0]  # the law's CoP asked for and clipped, in G [m] (views: a recarray's field
        self._p_cmd, self._p_clipped = law.p_cmd, law.p_clipped  # read costs about a microsecond each cycle)
        self.waits = waits_for_contact(cfg.touchdown)  # a late touchdown may hold the single support
        self.slip = SlipWatch(cfg.swing.slip_turn_deg, cfg.swing.slip_horizontal_fraction,
                              cfg.swing.slip_most_fraction)  # slows the swings
        self.levelling = ctx.estimator.levelling  # no stop at rest on an estimate still being levelled

    def hold(self, t: float, state, touchdown: bool) -> Hold | None:
        """The early touchdown's hold the last cycle's law found, step timing's advance, or a late
        touchdown's wait; none when a double support stops the walk at rest (double_support_rest.py;
        not while the IMU is being levelled at the start: its tilt reads as a DCM error)."""
        settled = self.levelling is None or self.levelling.settled
        if self.rest is not None and settled and self.rest.update(t, state):
            return None
        late = None if touchdown or not self.waits else self.dcm.wait_for_touchdown(t, self.period_s,
                                                                                     state.sole_centres)
        if late is not None:  # a goal follow_ground raised comes down to the plan's over the wait's first part
            self.swing.expect_less(self.dcm.late_s / (FOLLOWED_DOWN_SHARE * LATE_TOUCHDOWN_MAX_S))
        early = self.dcm.take_hold()
        if early is not None:
            return early
        if self.recovery is not None and self.recovery.advance is not None:
            return self.recovery.take_advance()
        return late

    def enter_phase(self, t: float, state, phase, landed: Foot | None) -> None:
        """At a lift-off, stepping to recover starts on the new swing; at every phase the slip
        watch measures the stance foot's turn (dcm/slip_watch.py)."""
        self.slip.enter_phase(state, phase, self.swing)
        if phase.kind != SINGLE or self.recovery is None:
            return
        seq = self.sequencer
        last = seq.index + 1 < len(seq.phases) and seq.phases[seq.index + 1].to_midpoint and not self.closing
        self.recovery.reset(self.swing.goal_rel_stance(), seq.planned_yaw_rad(seq.stance_foothold(phase)), last)

    def within_phase(self, t: float, state) -> None:
        """Nothing: the DCM reference follows the sequencer's phase."""

    def com_reference(self, t: float, state) -> None:
        """Computed with the law, in one kernel call (:meth:`ground_force`)."""

    def ground_force(self, t: float, state, phase, elapsed_s: float, bounds) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The DCM reference and law; in a swing, the touchdown DCM error is predicted in the
        same call and the swing retargeted on it."""
        recovery, remaining_s = self.recovery, -1.0
        if recovery is not None and phase.kind == SINGLE and self.swing.swinging:
            remaining_s = recovery.remaining_s(elapsed_s, phase.duration_s)
        f_p, cop = self.dcm.update(t, state, bounds.supporting, self.model_error, self.reference, remaining_s)
        if remaining_s >= 0.0:
            recovery.update(self.dcm.largest_error_m, elapsed_s, phase.duration_s, t, phase.other, self.swing,
                            state.corners, bounds.supporting)
        if phase.kind == SINGLE or phase.lifts_next is not None:  # walking: the law's CoP sits on the support's
            return f_p, cop, bounds.lower                            # edge by design (most cycles of `dynamic`)
        # the double support to rest and the stance after it: the corner floor gives way while a push asks for a
        # CoP outside the support, as the static gait's (the law's CoP asked for against its clipped one); the
        # trunk's gains stay (lowered too, a backward push in the closing single support held 25.3 against 29.4 N s)
        p_cmd, p_clipped = self._p_cmd, self._p_clipped
        lower = self.floor.lower_bounds_at(math.hypot(p_cmd[0] - p_clipped[0], p_cmd[1] - p_clipped[1]), bounds)
        return f_p, cop, lower
