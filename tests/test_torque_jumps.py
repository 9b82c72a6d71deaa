"""analysis/torque_jumps.py attributes each per-cycle torque jump to its joint, time and gait event."""

from __future__ import annotations

import numpy as np

from compliant_walk.analysis.torque_jumps import Event, torque_jumps


def _log(n: int = 20) -> dict:
    t = 0.002 * np.arange(n)
    support = np.zeros(n, dtype=int)
    support[10:] = 1  # lift-off of the right foot at cycle 10
    corners = np.ones((n, 8), dtype=bool)
    corners[10:, 4:] = False
    tau = np.zeros((n, 12))
    tau[:, 3] = 100.0  # the largest torque, 100 N m
    tau[10:, 9] = 10.0  # a 10 N m jump of the right knee at the lift-off
    tau[15:, 0] = 1.0  # 1 N m: below 2 % of 100 N m
    return {"time": t, "support": support, "supporting_corners": corners, "tau_desired": tau,
            "joint_names": np.array([f"j{i}" for i in range(12)])}


def test_a_jump_at_a_lift_off_is_reported_with_its_joint_time_share_and_event():
    jumps = torque_jumps(_log())
    assert len(jumps) == 1  # the 1 N m step is below the 2 % share
    j = jumps[0]
    assert (j.index, j.joint, j.event) == (10, "j9", Event.LIFT_OFF)
    assert abs(j.time_s - 0.02) < 1e-12 and abs(j.event_dt_s) < 1e-12
    assert abs(j.jump_nm - 10.0) < 1e-12 and abs(j.share - 0.1) < 1e-12
    assert j.term == ""  # no trace: no term


def test_a_lower_share_also_reports_the_small_jump_and_sorts_largest_first():
    jumps = torque_jumps(_log(), share=0.005)
    assert [j.joint for j in jumps] == ["j9", "j0"]
    assert jumps[1].event is Event.LIFT_OFF and abs(jumps[1].event_dt_s - 0.01) < 1e-12  # 5 cycles after it
