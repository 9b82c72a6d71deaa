"""The static gait (paper III-B) as a :class:`~compliant_walk.controller.interface.gait.Gait`:
the CoM trajectory (1a) of com_trajectory.py, the CoM regulator (1b), the lift-off that waits
for the capture point, and the floor relief (floor_relief.py). The quasi-dynamic gait
(quasi_dynamic.py) is this one with its own CoM goals, transfer and single-support start.
"""

from __future__ import annotations

import math

import numpy as np

from compliant_walk.controller.estimation.model_error import offset_shift
from compliant_walk.controller.forces.contact_schedule import ramp_within
from compliant_walk.controller.interface.enums import DOUBLE, SINGLE, Foot
from compliant_walk.controller.interface.gait import Gait, GaitContext, Hold, HoldReason
from compliant_walk.controller.kernels.filters import alpha_of
from compliant_walk.controller.kernels.rotations import matrix_to_rpy
from compliant_walk.controller.static_gait import com_trajectory as ct
from compliant_walk.controller.static_gait.com_regulator import ComRegulator
from compliant_walk.controller.static_gait.floor_relief import FloorRelief
from compliant_walk.controller.static_gait.lift_off import capture_error
from compliant_walk.controller.torques.turning import turned_xy


class StaticGait(Gait):
    """The CoM held over the stance foot's stable region in single support, moved between
    the feet in double support along a CoM segment."""

    def __init__(self, ctx: GaitContext):
        cfg, gait, period_s = ctx.config, ctx.gait, ctx.period_s
        self.config, self.gait, self.sequencer, self.estimator = cfg, gait, ctx.sequencer, ctx.estimator
        self.swing = ctx.swing  # asked to reach down for a late touchdown (_wait_for_touchdown)
        self._lowered_m = 0.0  # how far the CoM reference follows a swing that reached down for the ground [m]
        self._reach_from_m = 0.0  # the estimated CoM's height above the stance sole when the reach began [m]
        self._height_m: float | None = None  # that height, low-passed over the single support (encoder noise) [m]
        self._height_alpha = alpha_of(cfg.swing.anchor_filter_s, period_s)  # as the swing's stance anchor's
        self.model_error, self.gravity_m_s2, self.period_s = ctx.model_error, ctx.gravity_m_s2, period_s
        reg = cfg.com_regulator
        self.regulator = ComRegulator(
            mass_kg=ctx.mass_kg, gravity_m_s2=ctx.gravity_m_s2, kp=(reg.kp_xy, reg.kp_xy, reg.kp_z),
            kd=(reg.kd_xy, reg.kd_xy, reg.kd_z), error_limit_m=reg.error_limit_m, feedforward=reg.feedforward,
            filter_s=reg.force_filter_s, support_filter_s=reg.support_filter_s, period_s=period_s)
        self.ramp_s = ramp_within(cfg.forces.contact_ramp_s, gait.double_support_s, gait.mode)  # the corner-force ramps [s]
        self.floor = FloorRelief(cfg.floor_relief, ctx.torque_gains, period_s)
        self.trunk_gains = self.floor.gains
        self.com_segment: ct.ComSegment | None = None
        self.reference = ct.new_com_reference()  # (1a) this cycle's CoM reference (com_trajectory.COM_REFERENCE)
        self.com_desired = self.reference[0].pos  # its desired CoM in G [m] (a view)
        self._omega = math.sqrt(ctx.gravity_m_s2 / cfg.com_plan.height_m)  # the LIP's natural frequency [1/s]
        self._waited_s = 0.0  # how long this double support's lift-off has waited [s]
        self._landed = False  # whether a foot touched down at this double support's start
        self.lift_off_error_m = 0.0  # the capture-point error last judged before a lift-off [m]
        # the single-support CoM target leads in the walking direction: behind the sole walking backward
        backward = gait.step_length_m < 0 if gait.goal is None else gait.goal[0] < 0
        self._travel_sign = -1.0 if backward else 1.0

    # ---------------------------------------------------------------- the gait sequencer's part
    def hold(self, t: float, state, touchdown: bool) -> Hold | None:
        """The foot that lifts next is unloaded (its corner bounds ramp to zero over the last
        ``ramp_s`` of the double support) and lifted only while the capture point is where
        single support needs it: within ``lift_off_capture_tolerance_m`` of the desired one
        (:meth:`lift_off_reference`). Otherwise the phase clock runs back (at the rate it
        runs), so the foot is loaded again along its ramp and the lift-off waits, for at most
        ``lift_off_max_wait_s``; the CoM reference goes on to its goal meanwhile. In a double
        support shorter than two ramps the clock never runs back into the first ``ramp_s``,
        where the foot that just landed is still being loaded. A push in double support then
        delays the step instead of toppling the robot; so does a CoM that lags its reference
        (e.g. a rocker board that tips under the robot)."""
        cfg, seq = self.config, self.sequencer
        phase = seq.phase
        if phase.kind == SINGLE:
            return self._wait_for_touchdown(t, state, touchdown)
        if phase.kind != DOUBLE or phase.lifts_next is None or self._waited_s >= cfg.lift_off.max_wait_s:
            return None
        # the lifting foot's ramp starts here; the clock never runs back into the landed foot's ramp
        ramp = self.ramp_s
        earliest = max(phase.duration_s - ramp, min(ramp, phase.duration_s) if self._landed else 0.0)
        if seq.elapsed_s(t) < earliest:
            return None
        reference = self.lift_off_reference(state)
        self.lift_off_error_m = error = capture_error.unchecked(reference, state.com, state.com_vel, state.corner_vel,
                                                                int(phase.lifts_next.other), self._omega)
        if error > cfg.lift_off.capture_tolerance_m:
            self._waited_s += self.period_s
            return Hold(HoldReason.LIFT_OFF, 2.0 * self.period_s, t, earliest)  # back one period, and the one to come
        return None

    def _wait_for_touchdown(self, t: float, state, touchdown: bool) -> Hold | None:
        """A single support whose time is up with no touchdown felt goes on while the swing
        reaches down for the ground (``touchdown_reach_down_m``; SwingLeg.reach_down): the
        clock is kept just short of the phase's end. The CoM reference comes down with the
        reach, and the foothold by no more than the estimated CoM has come down since it began
        (its height above the stance sole low-passed as the swing's stance anchor: encoder noise)."""
        seq, swing = self.sequencer, self.swing
        if self.config.touchdown.reach_down_m <= 0.0:
            return None
        height = state.com[2] - state.sole_centres[seq.phase.stance][2]
        if self._height_m is None:
            self._height_m = height
        self._height_m += self._height_alpha * (height - self._height_m)
        if swing.reached_m == 0.0:
            self._reach_from_m = self._height_m
        reaching = not touchdown and swing.reach_down(t, self._reach_from_m - self._height_m)
        self._lowered_m = swing.reached_m  # the CoM follows the swing down: the leg keeps its reach
        if not reaching:
            return None
        target = seq.phase.duration_s - 0.5 * self.period_s
        elapsed = seq.elapsed_s(t)
        return Hold(HoldReason.LATE_TOUCHDOWN, elapsed - target, t, 0.0) if elapsed > target else None

    def lift_off_reference(self, state) -> np.ndarray:
        """The CoM reference whose capture point a lift-off waits for: r_d + v_d / omega of
        the CoM reference of last cycle."""
        return self.reference

    def enter_phase(self, t: float, state, phase, landed: Foot | None) -> None:
        """The CoM segment of the phase: held at the stance goal in single support, a transfer
        from the loaded foot (anchor) toward ``other`` in double support."""
        if phase.kind == SINGLE:
            self._lowered_m = 0.0
            self._height_m = None
            current = self._current_desired_rel(t, state, phase.stance)
            self.com_segment = ct.hold(phase.stance, t, current if current is not None else self.stance_goal(phase.stance))
            return
        cfg = self.config
        self._waited_s = 0.0
        self._landed = landed is not None
        anchor, target = phase.stance, phase.other
        start = self._current_desired_rel(t, state, anchor)
        if start is None:  # first cycle: start from where the CoM is
            start = state.com - state.sole_centres[anchor]
        start[2] -= self._lowered_m  # from where a reach down left the CoM reference
        self._lowered_m = 0.0
        if phase.to_midpoint:
            goal = np.array([0.0, 0.0, cfg.com_plan.height_m])
        else:
            goal = self.stance_goal(target)
        duration = self.transfer_s(phase.duration_s if np.isfinite(phase.duration_s) else self.gait.double_support_s)
        self.com_segment = ct.ComSegment(anchor=anchor, t0_s=t, duration_s=duration, start_rel_anchor=start,
                                         goal_rel_target=goal, target=target,
                                         target_rel_anchor_entry=state.sole_centres[target] - state.sole_centres[anchor],
                                         midpoint=phase.to_midpoint, profile=cfg.com_plan.profile)

    def within_phase(self, t: float, state) -> None:
        """Nothing: the CoM segment runs to its end."""

    def transfer_s(self, double_support_s: float) -> float:
        """How long the CoM takes to move between the feet [s]: the double support."""
        return double_support_s

    def stance_goal(self, side: Foot) -> np.ndarray:
        """The CoM goal over a stance foot, from its sole centre [m]: its stable region."""
        cfg = self.config
        return self._turned_and_shifted(ct.stance_target(side, self._travel_sign * cfg.com_plan.stance_forward_m,
                                                         cfg.com_plan.stance_inward_m, cfg.com_plan.height_m), side)

    def _turned_and_shifted(self, goal: np.ndarray, side: Foot) -> np.ndarray:
        cfg = self.config
        if cfg.torques.drive_hip_yaw:  # in the foot's heading (it has turned)
            turned_xy(goal, matrix_to_rpy(self.estimator.foot_rotation(side))[2])
        if cfg.com_plan.goal_shift_limit_m > 0.0:  # the true CoM onto the goal, not the estimate
            # (docs/design.md, "Weight and CoP-offset estimate")
            goal[:2] += offset_shift(self.model_error.accel, cfg.com_plan.height_m / self.gravity_m_s2,
                                     cfg.com_plan.goal_shift_limit_m)
        return goal

    def _current_desired_rel(self, t: float, state, foot: Foot) -> np.ndarray | None:
        """The desired CoM now, relative to ``foot``, for continuity across a phase change."""
        seg = self.com_segment
        if seg is None:
            return None
        rel, _, _ = seg.desired(t, state.sole_centres[seg.target] - state.sole_centres[seg.anchor])
        return state.sole_centres[seg.anchor] + rel - state.sole_centres[foot]

    # ---------------------------------------------------------------- (1a), (1b)
    def com_reference(self, t: float, state) -> None:
        self.com_segment.desired_into(t, state.sole_centres, self.reference)
        if self._lowered_m > 0.0:  # a single support reaching down for a late touchdown (_wait_for_touchdown)
            ref = self.reference[0]
            ref.rel[2] -= self._lowered_m
            ref.pos[2] -= self._lowered_m

    def ground_force(self, t: float, state, phase, elapsed_s: float, bounds) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(1b), low-passed, + the weight and CoP-offset estimate; the floor relief's lower bounds."""
        regulator, floor = self.regulator, self.floor
        f_p, cop = regulator.update(self.reference, state, bounds.supporting, self.model_error)
        lower = floor.lower_bounds(regulator.corner_loads, state.corners_from_com, cop, bounds)
        self.trunk_gains = floor.gains
        return f_p, cop, lower
