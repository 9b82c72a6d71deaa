"""Where the per-cycle torque jumps come from: each jump of a desired joint torque between two
consecutive cycles above a share of the run's largest torque, with its joint, its time, the gait
event nearest to it and, with a :class:`JumpTrace`, the term of the controller's torque that jumped.

Events are read from the log: a lift-off (double to single support), a touchdown (single to
double support) and a hull change (the supporting corners change without a change of support);
a :class:`JumpTrace` adds the swing retargets. The terms (:data:`TERMS`): eq. (6)'s ground-force
part, its damping -D qd, the trunk moment with the swing top-up and hip-yaw terms, and the swing PD.

``python -m compliant_walk.experiments.torque_jumps SCENARIO [share]`` prints the table.
"""

from __future__ import annotations

from enum import Enum
from typing import NamedTuple

import numpy as np

from compliant_walk.analysis.log_format import Log

SHARE = 0.02  # a jump counts above this share of the run's largest torque
TERMS = ("ground", "damping", "trunk", "swing")  # the terms of the desired torque a JumpTrace splits


class Event(Enum):
    """A gait event a jump is attributed to."""

    LIFT_OFF = "lift-off"
    TOUCHDOWN = "touchdown"
    HULL_CHANGE = "hull change"
    RETARGET = "retarget"
    NONE = "none"


class TorqueJump(NamedTuple):
    """One joint's torque jump between the cycles ``index - 1`` and ``index``."""

    index: int         # the cycle after the jump
    time_s: float      # its time [s]
    joint: str
    jump_nm: float     # |tau(index) - tau(index - 1)| [N m]
    share: float       # jump / the run's largest torque
    event: Event       # the nearest event
    event_dt_s: float  # the jump's time minus the event's [s]
    term: str          # the term that jumped most (TERMS), "" without a trace


class JumpTrace:
    """An ``on_controller`` hook of ``simulate``: per cycle, the desired torque split into
    :data:`TERMS` and the cycles a swing retarget started (for :func:`torque_jumps`).
    It wraps the controller's force distribution and swing torque; read-only otherwise."""

    def __init__(self) -> None:
        self.rows: list[np.ndarray] = []  # (4, 12) per cycle [N m]
        self.times: list[float] = []
        self.retargets: list[float] = []  # times [s] a retarget was asked

    def __call__(self, controller) -> None:
        from compliant_walk.controller.torques.joint_torques import eq6_into

        blocks, solution = controller.blocks, {}
        distribute, add_torque, retarget = controller._distribute, blocks.swing.add_torque, blocks.swing.retarget

        def traced_distribute(*args, **kwargs):
            solution["last"] = out = distribute(*args, **kwargs)
            return out

        def traced_add_torque(tau, t, state, reading):
            before, c, qd = tau.copy(), blocks.torques[0], state.record[0].joint_vel
            ground = np.empty(12)
            eq6_into(ground, state.jacobians[:8], solution["last"].forces, c.joints[:c.n_joints], c.dof_adr, qd, 0.0)
            damping = np.where(ground != 0.0, -c.damping * qd, 0.0)
            add_torque(tau, t, state, reading)
            self.rows.append(np.stack([ground, damping, before - ground - damping, tau - before]))
            self.times.append(t)

        def traced_retarget(t, goal, by_s):
            self.retargets.append(t)
            retarget(t, goal, by_s)

        controller._distribute, blocks.swing.add_torque, blocks.swing.retarget = (traced_distribute, traced_add_torque,
                                                                                  traced_retarget)

    def terms(self) -> np.ndarray:
        """(N, 4, 12) the terms [N m] of each traced cycle."""
        return np.asarray(self.rows).reshape(-1, len(TERMS), 12)


def events(log: Log, trace: JumpTrace | None = None) -> tuple[np.ndarray, list[Event]]:
    """The times [s] and kinds of the run's gait events (see the module's docstring)."""
    t, support = np.asarray(log["time"]), np.asarray(log["support"])
    corners = np.asarray(log["supporting_corners"])
    times, kinds = [], []
    changed = np.flatnonzero(np.diff(support) != 0) + 1
    for i in changed:
        times.append(t[i])
        kinds.append(Event.LIFT_OFF if support[i - 1] == 0 else Event.TOUCHDOWN)
    hull = set(np.flatnonzero(np.any(np.diff(corners, axis=0), axis=1)) + 1) - set(changed)
    for i in sorted(hull):
        times.append(t[i])
        kinds.append(Event.HULL_CHANGE)
    for r in trace.retargets if trace is not None else ():
        times.append(r)
        kinds.append(Event.RETARGET)
    return np.asarray(times), kinds


def torque_jumps(log: Log, trace: JumpTrace | None = None, share: float = SHARE) -> list[TorqueJump]:
    """Every per-cycle jump of ``tau_desired`` above ``share`` of its largest magnitude, largest first."""
    tau, t = np.asarray(log["tau_desired"]), np.asarray(log["time"])
    joints = [str(j) for j in log["joint_names"]]
    largest = float(np.nanmax(np.abs(tau))) if tau.size else 0.0
    if largest <= 0.0 or len(tau) < 2:
        return []
    jump = np.abs(np.diff(tau, axis=0))
    ev_t, ev_kind = events(log, trace)
    terms = trace.terms() if trace is not None else None
    out = []
    for i, j in np.argwhere(jump > share * largest):
        k = int(i) + 1
        kind, dt = Event.NONE, float("nan")
        if ev_t.size:
            e = int(np.argmin(np.abs(ev_t - t[k])))
            kind, dt = ev_kind[e], float(t[k] - ev_t[e])
        term = ""
        if terms is not None and k < len(terms):
            term = TERMS[int(np.argmax(np.abs(terms[k, :, j] - terms[k - 1, :, j])))]
        out.append(TorqueJump(k, float(t[k]), joints[j], float(jump[i, j]), float(jump[i, j] / largest), kind, dt,
                              term))
    out.sort(key=lambda x: -x.jump_nm)
    return out


def summary(jumps: list[TorqueJump]) -> dict[tuple[str, str], tuple[int, float]]:
    """(event, term) -> (how many jumps, the largest share) of ``jumps``."""
    out: dict[tuple[str, str], tuple[int, float]] = {}
    for j in jumps:
        key = (j.event.value, j.term)
        n, worst = out.get(key, (0, 0.0))
        out[key] = (n + 1, max(worst, j.share))
    return out
