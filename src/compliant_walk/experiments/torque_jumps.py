"""``python -m compliant_walk.experiments.torque_jumps SCENARIO [share]``: simulate a scenario and
print its per-cycle torque jumps above ``share`` (default 0.02) of its largest torque, by gait
event and torque term, then the largest (analysis/torque_jumps.py)."""

from __future__ import annotations

import sys

import numpy as np

from compliant_walk.analysis.torque_jumps import SHARE, JumpTrace, summary, torque_jumps
from compliant_walk.scenarios.loader import load_scenario
from compliant_walk.sim.closed_loop import simulate


def main(argv: list[str]) -> int:
    share = float(argv[1]) if len(argv) > 1 else SHARE
    trace = JumpTrace()
    result = simulate(load_scenario(argv[0]), on_controller=trace)
    jumps = torque_jumps(result.log, trace, share)
    largest = float(np.nanmax(np.abs(result.log["tau_desired"])))
    print(f"{argv[0]}: fell {result.fell}, steps {result.steps_completed}, largest torque {largest:.1f} N m, "
          f"largest jump {100 * (jumps[0].share if jumps else 0.0):.1f} %, {len(jumps)} jumps above {100 * share:g} %")
    for (event, term), (n, worst) in sorted(summary(jumps).items(), key=lambda kv: -kv[1][1]):
        print(f"  {event:>12s} {term:>8s}: {n:4d} jumps, largest {100 * worst:.1f} %")
    for j in jumps[:15]:
        print(f"  t={j.time_s:7.3f} {j.joint:>18s} {j.jump_nm:6.1f} N m ({100 * j.share:4.1f} %) "
              f"{j.event.value} {1e3 * j.event_dt_s:+.0f} ms, {j.term}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
