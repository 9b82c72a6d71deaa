"""The bench's measure of the host's interruptions (bench/host.py), on a scripted clock."""

from __future__ import annotations

import math

import numpy as np
import pytest

from compliant_walk.bench.host import HostGaps, combined, gaps_in, host_lines, measure_host


def scripted_clock(tick_ns: int, every: int, pause_ns: int):
    """A clock [ns] that advances ``tick_ns`` a reading and, every ``every``-th reading, ``pause_ns`` more."""
    state = {"t": 0, "n": 0}

    def clock() -> int:
        state["n"] += 1
        state["t"] += tick_ns + (pause_ns if state["n"] % every == 0 else 0)
        return state["t"]
    return clock


def test_gaps_are_the_pauses_longer_than_the_threshold() -> None:
    """Readings 0.1 us apart with a 30 us and a 4 us pause: only the 30 us one (to 1e-9 us) counts at 5 us."""
    stamps = np.array([0, 100, 200, 30_200, 30_300, 34_300, 34_400])
    np.testing.assert_allclose(gaps_in(stamps, 5.0), [30.0], atol=1e-9)


def test_a_spin_on_a_clock_paused_every_thousand_readings_counts_each_pause() -> None:
    """0.1 us a reading, 40 us more every 1000th: over 0.2 s of clock, one pause per 140 us of
    clock, each 40.1 us long (to 1e-6 us), rate 1/140 us to 1 %."""
    host = measure_host(spin_s=0.2, clock=scripted_clock(100, 1000, 40_000))
    assert host.gaps_us and all(g == pytest.approx(40.1, abs=1e-6) for g in host.gaps_us)
    assert host.rate_per_s == pytest.approx(1e6 / 140.0, rel=0.01)
    assert host.lost_fraction == pytest.approx(40.1 / 140.0, rel=0.01)


def test_the_chance_a_cycle_is_interrupted_follows_the_rate() -> None:
    """500 interruptions a second: a 20 us cycle is hit with 1 - exp(-0.01) (to 1e-12); the p99
    of a 25 us one (1.2 %) is called the host's, of a 10 us one (0.5 %) not."""
    host = HostGaps(spun_s=2.0, gaps_us=(25.0,) * 1000)
    assert host.hit_chance(20.0) == pytest.approx(1.0 - math.exp(-0.01), abs=1e-12)
    assert host.summary(25.0)["p99_host_bound"] and not host.summary(10.0)["p99_host_bound"]
    both = combined(host, HostGaps(spun_s=1.0, gaps_us=()))
    assert both.rate_per_s == pytest.approx(1000 / 3.0)


def test_the_bench_table_says_when_the_p99_is_the_hosts() -> None:
    """The printed lines give the rate, the gap sizes and mj_step's own tail."""
    host = HostGaps(spun_s=2.0, gaps_us=(20.0, 30.0) * 500).summary(25.0)
    text = "\n".join(host_lines(host, {"median": 15.0, "p99": 37.5, "max": 90.0}))
    assert "500 interruptions a second" in text and "median 25.0 us" in text
    assert "the closed loop's p99 is the host's" in text and "2.50 x its median" in text


def test_a_spin_must_last() -> None:
    with pytest.raises(ValueError, match="spun_s must be > 0"):
        HostGaps(spun_s=0.0, gaps_us=())


def test_a_missed_p99_is_called_the_hosts_only_when_the_loops_own_meets_the_limit() -> None:
    from compliant_walk.bench.bench import LOOP_P99_BUDGET, P99_BUDGET, _why

    missed = {"met": False, "value": 4.6}
    own_met = {"budgets": {LOOP_P99_BUDGET: {"met": True, "value": 2.1}}}
    own_missed = {"budgets": {LOOP_P99_BUDGET: {"met": False, "value": 4.2}}}
    assert _why(own_met, P99_BUDGET, missed) == ": the host's interruptions; the closed loop's own p99 is 2.1"
    assert _why(own_missed, P99_BUDGET, missed) == "" and _why(own_met, P99_BUDGET, {"met": True, "value": 3.0}) == ""
    assert _why(own_met, "controller max <= 1000 us", missed) == ""


def test_the_loops_own_tail_is_the_per_cycle_minimum_and_not_taken_from_differing_runs() -> None:
    """Three runs, each slowed in a different cycle by 50 us: the minimum is the undisturbed
    cost (10 us in every cycle, 2 x a 5 us mj_step); runs that differ print no minimum."""
    from compliant_walk.bench.tail import closed_loop_tail, loop_tail_lines

    runs = [np.full(300, 10.0) for _ in range(3)]
    for k, run in enumerate(runs):
        run[k * 100:k * 100 + 3] += 50.0  # 1 % of each run's cycles
    loop = closed_loop_tail(runs, [np.full(300, 5.0)] * 3)
    assert loop["least_p99_us"] == 10.0 and loop["ratio_least_p99_to_mj_step"] == 2.0
    assert all(p > 10.0 for p in loop["p99_us"])
    assert "2.00 x mj_step" in "\n".join(loop_tail_lines(loop))
    loop["ratio_least_p99_to_mj_step"] = None
    assert "not measured" in "\n".join(loop_tail_lines(loop))
