"""Gait sequencer: the offline footstep plan and the sequence of support phases.

The plan is made once, offline, as if the ground were flat (blind walking). Feet start
side by side, ``step_width_m`` apart; the right foot swings first; each foothold lands
``step_length_m`` ahead of the other foot. Phases follow the plan's clock, except that a
single support may end early when the controller finds the swing foot in contact.

Phase kinds: ``DOUBLE`` (CoM transfer) and ``SINGLE`` (swing), members of
:class:`~compliant_walk.controller.interface.enums.PhaseKind`; feet are :class:`Foot` ``LEFT``, ``RIGHT``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from compliant_walk.controller.interface.enums import (  # also importable from here
    DOUBLE,
    LEFT,
    RIGHT,
    SINGLE,
    Foot,
    PhaseKind,
    Support,
    kernel_foot,
)
from compliant_walk.controller.interface.gait import Hold, HoldReason
from compliant_walk.controller.params.config import GaitParams
from compliant_walk.controller.params.footsteps import waypoint_footholds
from compliant_walk.controller.params.modes import GaitMode

MAX_WAIT_S = 1.0  # longest a double support waits for the CoM to converge [s]
SETTLE_S = 1.0  # time in the final stance after the last step before a walk is finished [s]
# the dynamic gait's first and last double supports: the DCM starts from rest and comes to rest [s]
DYNAMIC_START_S, DYNAMIC_STOP_S = 0.8, 0.8


@dataclass(frozen=True)
class Phase:
    """One support phase of the plan.

    Attributes:
        kind: DOUBLE or SINGLE.
        duration_s: planned duration [s] (inf for the final stance).
        stance: foot that carries the robot in SINGLE, the loaded (anchor) foot in DOUBLE.
        other: the swing foot in SINGLE, the foot the CoM moves to in DOUBLE.
        step: number of swings completed before this phase.
        foothold: index into the plan of the swing's goal (SINGLE only).
        to_midpoint: DOUBLE only: the CoM goes between the feet rather than onto ``other``.
        lifts_next: DOUBLE only: the foot that lifts off when this phase ends, or None.
    """

    kind: PhaseKind
    duration_s: float
    stance: Foot
    other: Foot
    step: int
    foothold: int | None = None
    to_midpoint: bool = False
    lifts_next: Foot | None = None

    @functools.cached_property
    def support(self) -> Support:
        """The support code of the phase (the log's ``support``), computed once."""
        return Support.of(self.kind, self.stance)

    @functools.cached_property
    def swing_foot(self) -> Foot | None:
        """The swinging foot in SINGLE, None in DOUBLE."""
        return self.other if self.kind == SINGLE else None

    @functools.cached_property
    def swing_index(self) -> int:
        """:attr:`swing_foot` as a kernel takes it (an int; -1 in DOUBLE), computed once."""
        return kernel_foot(self.swing_foot)


@dataclass(frozen=True)
class FootstepPlan:
    """Planned sole-centre footholds in the plan frame (flat ground) [m]."""

    positions: np.ndarray  # (K, 3)
    sides: np.ndarray      # (K,) int: Foot values, 0 left, 1 right
    yaws: np.ndarray | None = None  # (K,) each foothold's yaw in the plan frame [rad]; None: all 0


def make_plan(gait: GaitParams) -> tuple[FootstepPlan, list[Phase]]:
    """The footholds and the phases of a walk of ``gait.steps`` steps."""
    half = 0.5 * gait.step_width_m
    positions = [(0.0, half, 0.0), (0.0, -half, 0.0)]
    sides = [LEFT, RIGHT]
    yaws = [0.0, 0.0]
    phases: list[Phase] = []
    if gait.steps == 0:
        phases.append(Phase(DOUBLE, math.inf, LEFT, RIGHT, 0, to_midpoint=True))
        return FootstepPlan(np.array(positions), np.array(sides, dtype=np.int64)), phases
    if gait.goal is not None:  # footholds toward the goal (controller/params/footsteps.py)
        swing_positions, swing_yaws, swing_sides = waypoint_footholds(gait.route, gait.step_length_m,
                                                                      gait.step_width_m, gait.turn_step_deg, gait.mode)
        yaws += [float(v) for v in swing_yaws]
    else:  # the paper's plan: each foothold step_length ahead of the other foot, the right foot first
        swing_sides = [RIGHT if k % 2 == 0 else LEFT for k in range(gait.steps)]
        swing_positions = [((k + 1) * gait.step_length_m, half if swing_sides[k] == LEFT else -half, 0.0)
                          for k in range(gait.steps)]
        if gait.mode is GaitMode.DYNAMIC and gait.steps >= 2:  # a closing step: the last swing lands beside the other foot
            swing_positions[-1] = (swing_positions[-2][0], swing_positions[-1][1], 0.0)
    dynamic = gait.mode is GaitMode.DYNAMIC
    phases.append(Phase(DOUBLE, DYNAMIC_START_S if dynamic else gait.double_support_s, swing_sides[0].other,
                        swing_sides[0].other, 0, lifts_next=swing_sides[0]))
    for k in range(gait.steps):
        swing = swing_sides[k]
        stance = swing.other
        positions.append(tuple(swing_positions[k]))
        sides.append(swing)
        phases.append(Phase(SINGLE, gait.single_support_s, stance, swing, k, foothold=len(positions) - 1))
        last = k == gait.steps - 1
        phases.append(Phase(DOUBLE, DYNAMIC_STOP_S if dynamic and last else gait.double_support_s, stance, swing, k + 1,
                            to_midpoint=last, lifts_next=None if last else stance))
    phases.append(Phase(DOUBLE, math.inf, phases[-1].stance, phases[-1].other, gait.steps, to_midpoint=True))
    turning = any(v != 0.0 for v in yaws)
    return FootstepPlan(np.array(positions), np.array(sides, dtype=np.int64), np.array(yaws) if turning else None), phases


def plan_duration_s(gait: GaitParams, settle_s: float = 1.0) -> float:
    """Length of the finite phases plus a settling time [s]."""
    _, phases = make_plan(gait)
    finite = sum(p.duration_s for p in phases if math.isfinite(p.duration_s))
    return finite + settle_s


class GaitSequencer:
    """Walks through the phases; ``update`` says when a new phase begins."""

    def __init__(self, gait: GaitParams):
        self.gait = gait
        self.plan, self.phases = make_plan(gait)
        self.index = 0
        self.phase_start_s = 0.0
        self.started = False
        self.held_s = dict.fromkeys(HoldReason, 0.0)  # the time the clock was held back, per reason [s]

    @property
    def phase(self) -> Phase:
        return self.phases[self.index]

    def steps_completed(self) -> int:
        return self.phase.step

    def finished_since_s(self, t_s: float) -> float:
        """Time spent in the final stance [s]; 0 before it (or when standing)."""
        if self.index + 1 < len(self.phases) or self.gait.steps == 0:
            return 0.0
        return t_s - self.phase_start_s

    def update(self, t_s: float, touchdown: bool = False, ready: bool = True) -> bool:
        """Advance the phase at the plan's clock (or at an early touchdown); True if it changed.

        A double support whose time is up waits while ``ready`` is False (the CoM has not
        converged yet), for at most ``MAX_WAIT_S``.
        """
        if not self.started:
            self.started = True
            self.phase_start_s = t_s
            return True
        phase = self.phase
        elapsed = t_s - self.phase_start_s
        ended = elapsed >= phase.duration_s - 1e-9
        if phase.kind == SINGLE and touchdown:
            ended = True
        if phase.kind == DOUBLE and not ready and elapsed < phase.duration_s + MAX_WAIT_S:
            ended = False
        if ended and self.index + 1 < len(self.phases):
            self.index += 1
            self.phase_start_s = t_s
            return True
        return False

    def elapsed_s(self, t_s: float) -> float:
        return t_s - self.phase_start_s

    def hold_back(self, hold: Hold) -> None:
        """Run the current phase's clock back by ``hold.by_s`` [s] at ``hold.at_s``, to no less
        than ``hold.earliest_elapsed_s`` [s] into the phase: what is planned on it (the end of
        the phase, a foot's unloading ramp) comes that much later; a negative ``hold.by_s``
        advances the clock by as much (sooner). The time held is summed per reason in :attr:`held_s`."""
        elapsed = hold.at_s - self.phase_start_s
        by_s = hold.by_s if hold.by_s < 0.0 else max(0.0, min(hold.by_s, elapsed - hold.earliest_elapsed_s))
        self.phase_start_s += by_s
        self.held_s[hold.reason] += by_s

    def start_phase(self, index: int, t_s: float) -> Phase:
        """Jump to phase ``index`` of the plan, started at ``t_s`` (for warming a controller up)."""
        if not 0 <= index < len(self.phases):
            raise ValueError(f"phase index must be in [0, {len(self.phases) - 1}], got {index}")
        self.index, self.phase_start_s, self.started = index, t_s, True
        return self.phase

    def replan(self, keep_phases: int, keep_footholds: int, footholds: FootstepPlan, phases: list[Phase]) -> None:
        """From the phase ``keep_phases`` on, walk ``phases`` instead (a commanded walk's
        replanning, dcm/commanded_walk.py): the plan keeps its first ``keep_footholds``
        footholds and ``footholds``' come after them (the phases' ``foothold`` index the whole
        plan). The current phase and the ones before it may be replaced only by a copy that
        differs in its duration and ``lifts_next``."""
        plan = self.plan
        positions = np.concatenate([plan.positions[:keep_footholds], footholds.positions])
        sides = np.concatenate([plan.sides[:keep_footholds], footholds.sides])
        old_yaws = np.zeros(keep_footholds) if plan.yaws is None else plan.yaws[:keep_footholds]
        new_yaws = np.zeros(len(footholds.sides)) if footholds.yaws is None else footholds.yaws
        yaws = np.concatenate([old_yaws, new_yaws])
        self.plan = FootstepPlan(positions, sides, yaws if np.any(yaws != 0.0) else None)
        self.phases = self.phases[:keep_phases] + list(phases)

    def foothold_offset(self, phase: Phase) -> np.ndarray:
        """Planned swing goal relative to the stance foot's planned foothold [m]."""
        goal = self.plan.positions[phase.foothold]
        return goal - self.plan.positions[self.stance_foothold(phase)]

    def stance_foothold(self, phase: Phase) -> int:
        """The index in the plan of the stance foot's foothold during ``phase`` (a swing)."""
        return int(np.flatnonzero(self.plan.sides[:phase.foothold] == phase.stance)[-1])

    def planned_yaw_rad(self, foothold: int) -> float:
        """The yaw of foothold ``foothold`` in the plan frame [rad] (0 in a plan that does not turn)."""
        return 0.0 if self.plan.yaws is None else float(self.plan.yaws[foothold])
