"""``compliant-walk push-limit``: the largest push the robot survives, against the capture-point bound.

A push is a constant force on the trunk for ``duration_s`` (default 0.1 s), horizontal, in
one of four world directions. It starts mid-phase: ``standing`` pushes the ``stand``
scenario at STAND_PUSH_S; ``double`` and ``single`` push a walk of the given scenario in the
middle of its second double support (the CoM moving from one foot to the other) or its
second single support, ``first-double`` and ``first-single`` in the middle of its first
(the start from rest and the first swing), ``closing-single`` and ``closing-double`` in the
middle of its last single support (the closing step) and of its closing double support
(as long as the first double support: to rest), all timed from an unpushed run's log (a
single support may end early at touchdown). Survived: no fall (and no error) for SURVIVE_S after the push. The largest
survived impulse [N s] is found by bisection; the bound (m * omega * d,
:mod:`compliant_walk.experiments.push_bound`) comes from the same unpushed run. A bisection
takes a survived push to mean that every smaller one survives too; pushes of CHECK_SHARES of
its limit test that, and where one falls the result says so (``monotone``) with the largest
impulse every push up to held (``held_all_ns``). The report (the table, the figure, the JSON)
is experiments/push_report.py's.
"""

from __future__ import annotations

import dataclasses
import enum
import os
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from multiprocessing import get_context

import numpy as np

from compliant_walk.errors import ConfigError
from compliant_walk.experiments.push_bound import PushBound, model_mass_kg, push_bound
from compliant_walk.scenarios import PushSpec, Scenario, load_scenario

SURVIVE_S = 2.0  # s watched after the push ends
STAND_PUSH_S = 1.0  # s, push time in the stand scenario (it has settled by then)
WALK_STEPS = 4  # steps of the walk a double or single support push is made in
DEFAULT_DEPTH = 6  # bisection halvings after the bracket is found
MAX_BRACKET_DOUBLINGS = 4
CHECK_SHARES = (0.25, 0.5, 0.75)  # after the bisection, pushes of these shares of its limit are run too


class PushPhase(enum.Enum):
    """When a push comes: standing still, or the middle of a support phase of the walk (the
    second double or single support, the first of each, the closing step's single support or
    the closing double support to rest)."""

    STANDING = "standing"
    DOUBLE = "double"
    SINGLE = "single"
    FIRST_DOUBLE = "first-double"
    FIRST_SINGLE = "first-single"
    CLOSING_SINGLE = "closing-single"
    CLOSING_DOUBLE = "closing-double"

    @property
    def double(self) -> bool:
        """Whether it pushes a double support of the walk."""
        return self in (PushPhase.DOUBLE, PushPhase.FIRST_DOUBLE, PushPhase.CLOSING_DOUBLE)

    @property
    def interval(self) -> int:
        """Which of the walk's double (or single) supports it pushes: 0 the first, 1 the
        second, -1 the last."""
        return {PushPhase.FIRST_DOUBLE: 0, PushPhase.FIRST_SINGLE: 0, PushPhase.CLOSING_SINGLE: -1,
                PushPhase.CLOSING_DOUBLE: -1}.get(self, 1)


class PushDirection(enum.Enum):
    FORWARD = "forward"
    BACKWARD = "backward"
    LEFT = "left"
    RIGHT = "right"

    @property
    def unit(self) -> np.ndarray:
        return {"forward": np.array([1.0, 0.0]), "backward": np.array([-1.0, 0.0]),
                "left": np.array([0.0, 1.0]), "right": np.array([0.0, -1.0])}[self.value]


@dataclass(frozen=True)
class PushLimit:
    """The result of one phase and direction."""

    scenario: str
    phase: PushPhase
    direction: PushDirection
    duration_s: float
    push_time_s: float
    survived_ns: float
    failed_ns: float | None
    bound: PushBound
    trials: tuple[tuple[float, bool], ...]
    step_recovery: bool | None = None  # [controller] step_recovery as run (None: the scenario's own)
    known_push: bool = False  # the controller was told the push (PushSpec.known: an oracle)

    @property
    def ratio(self) -> float | None:
        return self.survived_ns / self.bound.bound_ns if self.bound.bound_ns > 0 else None

    @property
    def held_all_ns(self) -> float:
        """The largest impulse [N s] below which no trial fell: the bisection's limit where
        survival was monotone in the trials, else the largest survived push under the smallest
        one that fell (a bisection assumes that a push survived means every smaller one is)."""
        fell = min((j for j, ok in self.trials if not ok), default=np.inf)
        return max((j for j, ok in self.trials if ok and j < fell), default=0.0)

    @property
    def monotone(self) -> bool:
        """Whether no trial below the bisection's limit fell."""
        return self.held_all_ns >= self.survived_ns

    @property
    def standing_ratio(self) -> float | None:
        """The largest survived impulse over the bound of standing still on the support at the push."""
        bound = self.bound.standing_bound_ns
        return self.survived_ns / bound if bound > 0 else None

    def to_json(self) -> dict:
        return {"scenario": self.scenario, "phase": self.phase.value, "direction": self.direction.value,
                "duration_s": self.duration_s, "push_time_s": self.push_time_s,
                "largest_survived_impulse_ns": self.survived_ns, "smallest_failed_impulse_ns": self.failed_ns,
                "bound_ns": self.bound.bound_ns, "ratio": self.ratio, "bound_parts": dataclasses.asdict(self.bound),
                "com_bound_ns": self.bound.com_bound_ns,
                "standing_bound_ns": self.bound.standing_bound_ns, "ratio_to_standing_bound": self.standing_ratio,
                "step_recovery": self.step_recovery, "known_push": self.known_push,
                "ratio_to_com_bound": (self.survived_ns / self.bound.com_bound_ns
                                       if self.bound.com_bound_ns > 0 else None),
                "held_all_impulse_ns": self.held_all_ns, "monotone": self.monotone,
                "trials": [{"impulse_ns": j, "survived": ok} for j, ok in self.trials]}

    def line(self) -> str:
        ratio = "n/a" if self.ratio is None else f"{self.ratio:.2f}"
        standing = "n/a" if self.standing_ratio is None else f"{self.standing_ratio:.2f}"
        return (("(known) " if self.known_push else "")
                + f"{self.phase.value:8s} {self.direction.value:8s} largest survived {self.survived_ns:6.1f} N s, "
                f"bound {self.bound.bound_ns:6.1f} N s (m {self.bound.mass_kg:.2f} kg, omega "
                f"{self.bound.omega_1_s:.2f} 1/s, d {self.bound.distance_m * 100:.1f} cm from the capture point, "
                f"{self.bound.distance_from_com_m * 100:.1f} cm from the CoM), ratio {ratio}; standing still on "
                f"this support {self.bound.standing_bound_ns:.1f} N s, ratio {standing}"
                + ("" if self.monotone else f"; NOT monotone: a smaller push fell, every push up to "
                                            f"{self.held_all_ns:.1f} N s held"))


def base_scenario(name: str, phase: PushPhase, step_recovery: bool | None = None) -> Scenario:
    """The scenario pushed: ``stand`` for standing, else ``name`` cut to WALK_STEPS steps;
    ``step_recovery`` (not None) replaces its ``[controller] step_recovery``."""
    if phase is PushPhase.STANDING:
        return load_scenario("stand")
    scenario = load_scenario(name)
    if step_recovery is not None:
        scenario = dataclasses.replace(scenario, controller=scenario.controller.with_flat(step_recovery=step_recovery))
    if scenario.gait.steps < 3:
        raise ConfigError(f"a {phase.value}-support push needs a walk of at least 3 steps; "
                          f"{scenario.name} has {scenario.gait.steps}", key="gait.steps", source=scenario.source)
    return scenario.with_steps(min(scenario.gait.steps, WALK_STEPS))


def _with(scenario: Scenario, duration: float, pushes: tuple[PushSpec, ...] = ()) -> Scenario:
    return dataclasses.replace(scenario, pushes=tuple(scenario.pushes) + pushes,
                               sim=dataclasses.replace(scenario.sim, duration=duration))


def push_time_s(log: dict, phase: PushPhase) -> float:
    """Middle of the phase pushed, from an unpushed run's log [s]."""
    if phase is PushPhase.STANDING:
        return STAND_PUSH_S
    support = np.asarray(log["support"])
    time = np.asarray(log["time"])
    mask = support == 0 if phase.double else support != 0
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    intervals = list(zip(edges[::2], edges[1::2], strict=True))
    if len(intervals) < 2:
        raise ConfigError(f"the walk has no {phase.value} support to push in")
    a, b = intervals[phase.interval]
    if phase is PushPhase.CLOSING_DOUBLE:  # the final stance follows it in the log: as long as the first
        first_a, first_b = intervals[0]
        return float(time[a] + 0.5 * (time[first_b - 1] - time[first_a]))
    return float(0.5 * (time[a] + time[b - 1]))


def survives(scenario: Scenario, at_s: float, direction: PushDirection, impulse_ns: float, duration_s: float,
             known: bool = False) -> bool:
    """One pushed run: True when it neither falls nor fails within SURVIVE_S after the push
    (``known``: the controller is told the push, PushSpec.known)."""
    from compliant_walk.sim.closed_loop import simulate

    force = impulse_ns / duration_s * direction.unit
    push = PushSpec(start=at_s, duration=duration_s, force=(float(force[0]), float(force[1]), 0.0), known=known)
    result = simulate(_with(scenario, at_s + duration_s + SURVIVE_S, (push,)))
    if result.interrupted:
        raise KeyboardInterrupt
    return not result.fell and result.error is None


def push_limit(scenario_name: str = "level", phase: PushPhase = PushPhase.STANDING,
               direction: PushDirection = PushDirection.FORWARD, duration_s: float = 0.1,
               depth: int = DEFAULT_DEPTH, step_recovery: bool | None = None, known_push: bool = False) -> PushLimit:
    """Bisect the largest survived impulse of one phase and direction (``step_recovery``: see
    :func:`base_scenario`; ``known_push``: the controller is told each push, the upper bound of
    a push observer), then push with CHECK_SHARES of it: a smaller push that falls shows the
    survival is not monotone (:attr:`PushLimit.held_all_ns`)."""
    from compliant_walk.controller.params.modes import GaitMode
    from compliant_walk.sim.closed_loop import simulate

    scenario = base_scenario(scenario_name, phase, step_recovery)
    if known_push and scenario.gait.mode is not GaitMode.DYNAMIC:
        raise ConfigError(f"a known push is told to the dynamic gait's DCM law; {scenario.name} walks the "
                          f"{scenario.gait.mode} gait (standing pushes `stand`, the static gait)", key="push.known",
                          source=scenario.source)
    probe_end = STAND_PUSH_S + SURVIVE_S if phase is PushPhase.STANDING else None
    reference = simulate(_with(scenario, probe_end) if probe_end else scenario)
    if reference.fell or reference.error:
        raise ConfigError(f"{scenario.name} falls or fails without a push; nothing to measure")
    at = push_time_s(reference.log, phase)
    bound = push_bound(reference.log, at, direction.unit, model_mass_kg(scenario.robot))
    trials: list[tuple[float, bool]] = []
    lo, hi = 0.0, max(bound.bound_ns, 5.0)
    for _ in range(MAX_BRACKET_DOUBLINGS):  # find an impulse that topples it
        ok = survives(scenario, at, direction, hi, duration_s, known_push)
        trials.append((hi, ok))
        if not ok:
            break
        lo, hi = hi, 2.0 * hi
    else:
        hi = None
    if hi is not None:
        for _ in range(depth):
            mid = 0.5 * (lo + hi)
            ok = survives(scenario, at, direction, mid, duration_s, known_push)
            trials.append((mid, ok))
            lo, hi = (mid, hi) if ok else (lo, mid)
    for share in CHECK_SHARES if lo > 0.0 else ():
        impulse = share * lo
        trials.append((impulse, survives(scenario, at, direction, impulse, duration_s, known_push)))
    return PushLimit(scenario=scenario.name, phase=phase, direction=direction, duration_s=duration_s,
                     push_time_s=at, survived_ns=lo, failed_ns=hi, bound=bound, trials=tuple(trials),
                     step_recovery=step_recovery, known_push=known_push)


def _case(args: tuple[str, str, str, float, int, bool | None, bool]) -> PushLimit:
    name, phase, direction, duration_s, depth, step_recovery, known_push = args
    return push_limit(name, PushPhase(phase), PushDirection(direction), duration_s, depth, step_recovery, known_push)


def push_limits(cases: list[tuple[PushPhase, PushDirection]], scenario_name: str, duration_s: float, depth: int,
                workers: int, on_result: Callable[[PushLimit], None],
                step_recovery: bool | None = None, known_push: bool = False) -> list[PushLimit]:
    """Every case, on ``workers`` spawned processes (one case each at a time); results in case order.

    Ctrl-C stops the workers and raises KeyboardInterrupt after ``on_result`` saw what finished.
    """
    from compliant_walk.experiments.sweep.executor import THREAD_ENV, init_worker

    if workers <= 1 or len(cases) <= 1:
        out = []
        for phase, direction in cases:
            out.append(push_limit(scenario_name, phase, direction, duration_s, depth, step_recovery, known_push))
            on_result(out[-1])
        return out
    os.environ.update(THREAD_ENV)
    pool = ProcessPoolExecutor(max_workers=min(workers, len(cases)), mp_context=get_context("spawn"),
                               initializer=init_worker)
    futures = [pool.submit(_case, (scenario_name, p.value, d.value, duration_s, depth, step_recovery, known_push))
               for p, d in cases]
    try:
        for future in as_completed(futures):
            on_result(future.result())
    except KeyboardInterrupt:
        pool.shutdown(wait=False, cancel_futures=True)
        for proc in list((getattr(pool, "_processes", None) or {}).values()):
            proc.terminate()
        raise
    pool.shutdown(wait=True)
    return [f.result() for f in futures]
