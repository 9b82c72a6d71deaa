"""The tail of the controller's own cost, apart from the host's: the same run's sensor
readings replayed through fresh controllers a few times, every cycle timed.

A cycle that is slow because of what it computes (a phase's set-up, a daqp fallback) is slow
in every replay; one that a busy host slowed is slow in one replay only. So the per-cycle
minimum over the replays is the controller's own cost, and how many of one replay's slowest
1 % of cycles are among another's says how much of the closed loop's tail is the host's
(docs/benchmarks.md, "The p99 and the host"). The closed loop itself, timed in identical runs,
gives the same per-cycle minimum with the caches the physics step leaves (:func:`closed_loop_tail`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

TOP_SHARE = 0.01  # the tail compared: the slowest 1 % of cycles


def slowest(times_us: np.ndarray, share: float = TOP_SHARE) -> np.ndarray:
    """A mask of the ``share`` of cycles that took longest (ceil(share n) of them; ties by order)."""
    mask = np.zeros(times_us.size, dtype=bool)
    mask[np.argsort(times_us, kind="stable")[times_us.size - math.ceil(share * times_us.size):]] = True
    return mask


def per_cycle_least(times_us: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The runs (k, n) [us], cut to the shortest's n cycles, and their per-cycle minimum (n,)."""
    n = min(len(t) for t in times_us)
    runs = np.vstack([np.asarray(t[:n], dtype=float) for t in times_us])
    return runs, runs.min(axis=0)


def replayed_tail(replay_factory: Callable[[], Any], cycles: int, repeats: int = 3) -> dict[str, Any]:
    """``replay_factory()``: a fresh replay of the run's readings, with ``up_to(row)`` and its
    ``times_us`` (the bench's); ``cycles``: how many readings. Returns each replay's median and
    p99 [us], the per-cycle minimum's median and p99 [us] and its p99 / median, and the share of
    the first replay's slowest 1 % of cycles that are also among the second's."""
    times = []
    for _ in range(max(repeats, 2)):
        replay = replay_factory()
        replay.up_to(cycles - 1)
        times.append(np.asarray(replay.times_us, dtype=float))
    runs, least = per_cycle_least(times)
    tops = [slowest(t) for t in runs[:2]]
    return {"repeats": len(times), "cycles": runs.shape[1],
            "median_us": [float(np.median(t)) for t in runs], "p99_us": [float(np.percentile(t, 99)) for t in runs],
            "least_median_us": float(np.median(least)), "least_p99_us": float(np.percentile(least, 99)),
            "least_p99_over_median": float(np.percentile(least, 99) / np.median(least)),
            "top_shared": float((tops[0] & tops[1]).sum() / max(tops[0].sum(), 1))}


def closed_loop_tail(controller_us: list[np.ndarray], mj_step_us: list[np.ndarray]) -> dict[str, Any]:
    """The same closed loop timed in several identical runs (the run is deterministic: cycle k
    computes the same thing in each): the per-cycle minimum of the controller's cost and of
    ``mj_step``'s [us], with caches as the loop leaves them, the host's interruptions mostly
    left out; its p99 over the minimum's ``mj_step`` median."""
    _, least = per_cycle_least(controller_us)
    step = float(np.median(per_cycle_least(mj_step_us)[1]))
    p99 = float(np.percentile(least, 99))
    return {"runs": len(controller_us), "cycles": least.size, "least_median_us": float(np.median(least)), "least_p99_us": p99,
            "mj_step_least_median_us": step, "ratio_least_p99_to_mj_step": p99 / step if step > 0 else None,
            "p99_us": [float(np.percentile(np.asarray(t, dtype=float), 99)) for t in controller_us]}


def loop_tail_lines(loop: dict[str, Any] | None) -> list[str]:
    """The closed loop's own tail as the bench table's lines."""
    if not loop:
        return []
    p99s = ", ".join(f"{p:.1f}" for p in loop["p99_us"])
    if loop["ratio_least_p99_to_mj_step"] is None:
        return ["", f"the closed loop's own tail: not measured, the {loop['runs']} timed runs' torques differ "
                f"(each run's p99 {p99s} us)"]
    return ["", f"the closed loop's own tail (the timed run and {loop['runs'] - 1} identical runs, per-cycle minimum):",
            f"  each run's p99 {p99s} us; the minimum's median {loop['least_median_us']:.1f} us, "
            f"p99 {loop['least_p99_us']:.1f} us, {loop['ratio_least_p99_to_mj_step']:.2f} x mj_step "
            f"({loop['mj_step_least_median_us']:.1f} us, its minimum's median)"]


def tail_lines(tail: dict[str, Any] | None) -> list[str]:
    """The tail as the bench table's lines."""
    if not tail:
        return []
    medians = ", ".join(f"{m:.1f}" for m in tail["median_us"])
    p99s = ", ".join(f"{p:.1f}" for p in tail["p99_us"])
    return ["", f"the controller's own tail ({tail['repeats']} replays of the run's readings, fresh controllers):",
            f"  each replay: median {medians} us, p99 {p99s} us",
            f"  per-cycle minimum: median {tail['least_median_us']:.1f} us, p99 {tail['least_p99_us']:.1f} us "
            f"(p99 / median {tail['least_p99_over_median']:.2f})",
            f"  slowest 1 % of cycles shared by two replays: {100 * tail['top_shared']:.0f} % "
            "(the rest of the closed loop's tail is the host's)"]
