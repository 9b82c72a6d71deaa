"""A walk steered by velocity commands: the dynamic gait's plan replanned online, once a step.

Once a command has been given (``CompliantWalkController.command``), every double support
that leads to a swing replans, at its start, the swings after it from the command then in
force (planning/velocity_planner.py): ``HORIZON_SWINGS`` swings at the command, the DCM
reference coming to rest after them (its backward recursion; replanned each step, the
robot never gets there: the rest point's weight on this step's DCM is exp(-omega T) per step
ahead, about 5 % on the dynamic defaults). The double support's own DCM piece starts where
the reference stood at its start, so the reference stays continuous (dcm/dcm_plan.py's
``build_plan`` with ``start``). A zero command plans one closing swing beside the stance foot
and the final stance (both feet loaded, the DCM at rest between them); a new command
given while standing ends that stance at once and starts again with the first double
support of a walk (``DYNAMIC_START_S``). Nothing here runs per control cycle.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from compliant_walk.controller.dcm.dcm_plan import K_EXP, K_HOLD, MIDPOINT, build_plan, new_dcm_reference, plan_reference
from compliant_walk.controller.interface.enums import DOUBLE, LEFT, RIGHT, SINGLE, Foot
from compliant_walk.controller.planning.gait_sequencer import (
    DYNAMIC_START_S,
    DYNAMIC_STOP_S,
    FootstepPlan,
    GaitSequencer,
    Phase,
)
from compliant_walk.controller.planning.velocity_planner import (
    CommandLimits,
    VelocityCommand,
    plan_swings,
)


def first_swing(command: VelocityCommand) -> Foot:
    """The foot that lifts first from standing: sideways, the trailing one (it steps in place,
    then the leading foot steps out: led by the leading foot, 0.2 m/s from standing fell at the
    second step, the DCM crossing a 0.55 m stance in one double support); else the one on
    the side of a turn (as a turn in place); else the right foot (the paper's plan)."""
    if command.vy_m_s != 0.0:
        return RIGHT if command.vy_m_s > 0.0 else LEFT
    if command.yaw_rate_deg_s != 0.0:
        return LEFT if command.yaw_rate_deg_s > 0.0 else RIGHT
    return RIGHT


class CommandedWalk:
    """The command in force and the replanning of the dynamic gait's sequencer and DCM table
    (``dcm``: the gait's DcmGait) at ``limits``."""

    def __init__(self, sequencer: GaitSequencer, dcm, limits: CommandLimits):
        self.sequencer, self.dcm, self.limits = sequencer, dcm, limits
        self.command = VelocityCommand()
        self.active = False  # a command has been given: the plan is replanned each step
        self.replans = 0  # replannings so far

    def set(self, command: VelocityCommand, t_s: float | None) -> None:
        """Take ``command`` (checked against :attr:`limits`) from the next replanning; standing
        (``t_s`` [s]: the last reading's time, None before the first), a non-zero one ends the
        final stance at once."""
        self.limits.check(command)
        self.command, self.active = command, True
        self._start_walking(t_s)

    def _start_walking(self, t_s: float | None) -> None:
        """In the final stance with a non-zero command: end the stance at ``t_s`` [s] and walk
        from a walk's first double support (replanned at its start)."""
        seq = self.sequencer
        phase = seq.phase
        if self.command.is_zero or math.isfinite(phase.duration_s) or phase.kind != DOUBLE:
            return
        elapsed = 0.0 if t_s is None or not seq.started else max(0.0, t_s - seq.phase_start_s)
        self.dcm.regulator.unfiltered(False)  # a stop at rest under a push dropped the f_P low-pass
        stance = first_swing(self.command).other
        now = dataclasses.replace(phase, duration_s=elapsed)
        start = Phase(DOUBLE, DYNAMIC_START_S, stance, stance, phase.step, lifts_next=stance.other)
        keep = len(seq.plan.positions)
        seq.replan(seq.index, keep, FootstepPlan(np.zeros((0, 3)), np.zeros(0, dtype=np.int64)), [now, start])
        table = self.dcm.table
        self.dcm.replan(np.concatenate([table[:seq.index + 1], table[seq.index:seq.index + 1]]).view(np.recarray))

    def enter_double_support(self, t_s: float) -> None:
        """At the start of a double support (``t_s`` [s]): replan the swings after it from the
        command; in the final stance, start walking again if the command is not zero."""
        seq = self.sequencer
        phase, index = seq.phase, seq.index
        if not self.active or phase.kind != DOUBLE:
            return
        if phase.lifts_next is None:
            self._start_walking(t_s)
            return
        swing = phase.lifts_next
        stance = swing.other
        plan = seq.plan
        keep = 1 + next((p.foothold for p in reversed(seq.phases[:index]) if p.kind == SINGLE), 1)
        current = {side: int(np.flatnonzero(plan.sides[:keep] == side)[-1]) for side in (LEFT, RIGHT)}
        yaw = 0.0 if plan.yaws is None else float(plan.yaws[current[stance]])
        positions, yaws, sides = plan_swings(plan.positions[current[stance], :2], yaw, stance, self.command,
                                             seq.gait)
        local = self._local_phases(phase, sides, keep)
        footholds = FootstepPlan(positions, np.array(sides, dtype=np.int64), yaws)
        # the DCM table of [this double support, the new phases], from the feet where they stand
        feet = FootstepPlan(np.concatenate([plan.positions[[current[LEFT], current[RIGHT]]], positions]),
                            np.concatenate([[LEFT, RIGHT], footholds.sides]).astype(np.int64))
        local_rows = [dataclasses.replace(p, foothold=None if p.foothold is None else p.foothold - keep + 2)
                      for p in local]
        start = self._start_state(index)
        rows = build_plan(feet, [phase, *local_rows], self.dcm.omega_per_s, start, seq.gait.double_support_s,
                          self.dcm.roll_m)
        seq.replan(index + 1, keep, footholds, local)
        self.dcm.replan(np.concatenate([self.dcm.table[:index], rows]).view(np.recarray))
        self.replans += 1

    def _local_phases(self, phase: Phase, sides: list[Foot], keep: int) -> list[Phase]:
        """The phases after the double support ``phase``: a swing and a double support per
        foothold (footholds from ``keep`` on), the last double support coming to rest."""
        gait = self.sequencer.gait
        out: list[Phase] = []
        step = phase.step
        for k, swing in enumerate(sides):
            stance = swing.other
            out.append(Phase(SINGLE, gait.single_support_s, stance, swing, step, foothold=keep + k))
            step += 1
            last = k == len(sides) - 1
            out.append(Phase(DOUBLE, DYNAMIC_STOP_S if last else gait.double_support_s, stance, swing, step,
                             to_midpoint=last, lifts_next=None if last else stance))
        out.append(Phase(DOUBLE, math.inf, out[-1].stance, out[-1].other, step, to_midpoint=True))
        return out

    def _start_state(self, index: int):
        """Where the DCM reference stands at the start of the double support ``index``: the
        end of the swing before it (or rest, after a stance), and the left foot's share."""
        table = self.dcm.table
        before = table[index - 1] if index > 0 else table[index]
        if index == 0 or before.kind == K_HOLD:
            rest = before.xi0.copy()
            return rest, np.zeros(2), rest.copy(), MIDPOINT
        out = new_dcm_reference()
        plan_reference(table, index - 1, before.duration if before.kind == K_EXP else math.inf, self.dcm.omega_per_s,
                       out)
        ref = out[0]
        return ref.xi[:2].copy(), ref.xi_dot[:2].copy(), ref.com[:2].copy(), float(table[index].weight0)
