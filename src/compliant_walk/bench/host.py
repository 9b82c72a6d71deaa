"""The host's interruptions, measured where the bench runs: how often this process loses the
CPU and for how long.

On a shared virtual machine a process is stopped now and then for tens of microseconds (the
guest's timer tick, the hypervisor, other guests), whatever it computes. A cycle of T us is
then interrupted with probability about 1 - exp(-rate T), and where that is 1 % or more the
p99 of any workload of that length, the controller's or ``mj_step``'s, is the interruptions'
size rather than its own (docs/benchmarks.md, "The p99 and the host"). ``bench`` spins on the
clock for a second before its timed run and a second after it and counts the gaps.
"""

from __future__ import annotations

import gc
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

GAP_THRESHOLD_US = 5.0  # a pause of the spinning clock longer than this is an interruption [us]
SPIN_S = 1.0            # how long one measurement spins [s]
HIT_SHARE = 0.01        # the p99's share: interrupted this often, a workload's p99 is the host's


@dataclass(frozen=True)
class HostGaps:
    """The interruptions seen while spinning ``spun_s`` [s]: their durations ``gaps_us`` [us]."""

    spun_s: float
    gaps_us: tuple[float, ...]

    def __post_init__(self) -> None:
        if not self.spun_s > 0:
            raise ValueError(f"spun_s must be > 0 [s], got {self.spun_s}")

    @property
    def rate_per_s(self) -> float:
        """Interruptions per second of spinning [1/s]."""
        return len(self.gaps_us) / self.spun_s

    @property
    def lost_fraction(self) -> float:
        """The share of the spinning time they took."""
        return sum(self.gaps_us) * 1e-6 / self.spun_s

    def hit_chance(self, cycle_us: float) -> float:
        """The probability that a workload of ``cycle_us`` [us] is interrupted (Poisson arrivals)."""
        return 1.0 - math.exp(-self.rate_per_s * cycle_us * 1e-6)

    def summary(self, cycle_us: float) -> dict[str, Any]:
        """The JSON form, with the chance that a cycle of ``cycle_us`` [us] is interrupted."""
        gaps = np.asarray(self.gaps_us, dtype=float)
        stats = ({"median": float(np.median(gaps)), "p90": float(np.percentile(gaps, 90)), "max": float(gaps.max())}
                 if gaps.size else {"median": None, "p90": None, "max": None})
        chance = self.hit_chance(cycle_us)
        return {"spun_s": self.spun_s, "interruptions": len(self.gaps_us), "rate_per_s": self.rate_per_s,
                "gap_us": stats, "lost_fraction": self.lost_fraction, "threshold_us": GAP_THRESHOLD_US,
                "cycle_us": cycle_us, "cycle_hit_chance": chance, "p99_host_bound": chance >= HIT_SHARE}


def gaps_in(timestamps_ns: np.ndarray, threshold_us: float = GAP_THRESHOLD_US) -> np.ndarray:
    """The pauses [us] longer than ``threshold_us`` between consecutive clock readings [ns]."""
    steps_us = np.diff(np.asarray(timestamps_ns, dtype=np.int64)) * 1e-3
    return steps_us[steps_us > threshold_us]


def measure_host(spin_s: float = SPIN_S, threshold_us: float = GAP_THRESHOLD_US,
                 clock: Callable[[], int] = time.perf_counter_ns) -> HostGaps:
    """Spin on ``clock`` [ns] for ``spin_s`` [s] (the collector off) and keep every pause
    longer than ``threshold_us`` [us]."""
    threshold_ns, gaps = threshold_us * 1e3, []
    was_on = gc.isenabled()
    gc.disable()
    try:
        start = last = clock()
        end = start + int(spin_s * 1e9)
        while last < end:
            now = clock()
            if now - last > threshold_ns:
                gaps.append((now - last) * 1e-3)
            last = now
    finally:
        if was_on:
            gc.enable()
    return HostGaps(spun_s=(last - start) * 1e-9, gaps_us=tuple(gaps))


def combined(*measurements: HostGaps) -> HostGaps:
    """Several measurements as one."""
    return HostGaps(spun_s=sum(m.spun_s for m in measurements),
                    gaps_us=tuple(g for m in measurements for g in m.gaps_us))


def host_lines(host: dict[str, Any] | None, mj_step: dict[str, float] | None) -> list[str]:
    """The host's interruptions and ``mj_step``'s own tail as the bench table's lines."""
    if not host:
        return []
    gap = host["gap_us"]
    lines = ["", f"the host ({host['spun_s']:.1f} s spinning on the clock, around the timed run):",
             f"  {host['rate_per_s']:.0f} interruptions a second longer than {host['threshold_us']:.0f} us"
             + (f", median {gap['median']:.1f} us (p90 {gap['p90']:.1f}, max {gap['max']:.0f})" if gap["median"] else "")
             + f", {100 * host['lost_fraction']:.2f} % of the time",
             f"  a cycle of the controller's median ({host['cycle_us']:.1f} us) is interrupted in "
             f"{100 * host['cycle_hit_chance']:.2f} % of cycles"
             + ("; 1 % or more: the closed loop's p99 is the host's" if host["p99_host_bound"] else "")]
    if mj_step:
        lines.append(f"  mj_step's own tail, the same host: p99 {mj_step['p99']:.1f} us, "
                     f"{mj_step['p99'] / mj_step['median']:.2f} x its median")
    return lines
