"""The quasi-dynamic gait (paper III-C): the static gait with the CoM goal near the stance
foot's centre, a transfer of at least ``quasi_dynamic_transfer_s``, the desired CoM jumping to
the next foot once the estimated CoM has left the loaded one, and a single support that
starts only once the CoM has caught up."""

from __future__ import annotations

import numpy as np

from compliant_walk.controller.interface.enums import DOUBLE, Foot
from compliant_walk.controller.static_gait import com_trajectory as ct
from compliant_walk.controller.static_gait.static_gait import StaticGait

QD_CONVERGED_M = 0.02  # CoM error below which single support may start [m]


class QuasiDynamicGait(StaticGait):
    """:class:`StaticGait` with the quasi-dynamic goals, transfer and readiness."""

    def __init__(self, ctx):
        super().__init__(ctx)
        self._goal = ct.new_com_reference()  # the CoM segment's end, that a lift-off waits for

    def ready(self) -> bool:
        """Single support starts only once the CoM has caught up (the regulator's horizontal
        error last cycle)."""
        if self.com_segment is None:
            return True
        return self.regulator.converged(QD_CONVERGED_M)

    def within_phase(self, t: float, state) -> None:
        """Once the estimated CoM leaves the loaded foot during a transfer, the desired CoM
        jumps to the centre of the next supporting foot."""
        phase, seg = self.sequencer.phase, self.com_segment
        if phase.kind != DOUBLE or phase.to_midpoint or phase.stance == phase.other or seg.duration_s <= 0.0:
            return
        anchor = phase.stance
        if ct.com_outside_foot(state.com, state.corners[4 * anchor:4 * anchor + 4]):
            self.com_segment = ct.hold(phase.other, t, self.stance_goal(phase.other))

    def lift_off_reference(self, state) -> np.ndarray:
        """The end of the CoM segment: the next foot's goal once the CoM has left the loaded
        foot, as its transfer may outlast the double support."""
        seg, goal = self.com_segment, self._goal
        seg.desired_into(seg.t0_s + seg.duration_s, state.sole_centres, goal)
        return goal

    def transfer_s(self, double_support_s: float) -> float:
        """A short double support still moves the CoM this slowly; its lift-off waits for it [s]."""
        return max(double_support_s, self.config.com_plan.quasi_dynamic_transfer_s)

    def stance_goal(self, side: Foot) -> np.ndarray:
        """Near the stance foot's centre: ``quasi_dynamic_inward_m`` toward the other foot [m]."""
        plan = self.config.com_plan
        return self._turned_and_shifted(ct.stance_target(side, 0.0, plan.quasi_dynamic_inward_m, plan.height_m), side)
