"""The bench's tail of the controller's own cost (bench/tail.py): the per-cycle minimum over
replays removes what a busy host adds, and the shared share of the slowest 1 % tells a
cycle that is slow by what it computes from one a host slowed."""

from __future__ import annotations

import numpy as np
import pytest

from compliant_walk.bench.tail import replayed_tail, tail_lines

CYCLES = 5000


class FakeReplay:
    """Times of a controller whose every 50th cycle costs 3 x (its own tail), with the host's
    spikes drawn afresh for each replay."""

    def __init__(self, rng: np.random.Generator, host_spikes: bool):
        own = np.full(CYCLES, 40.0)
        own[::50] = 120.0
        spikes = np.where(rng.random(CYCLES) < 0.02, 200.0, 0.0) if host_spikes else 0.0
        self.times_us, self._all = [], own + spikes

    def up_to(self, row: int) -> None:
        self.times_us = list(self._all[:row + 1])


@pytest.mark.parametrize("host_spikes", [False, True])
def test_the_per_cycle_minimum_keeps_the_controllers_own_tail_and_drops_the_hosts(host_spikes):
    """With 2 % of cycles hit by a 200 us host spike in each replay, each replay's p99 is 240 us,
    but the minimum over 3 replays is the controller's own 120 us every 50th cycle (p99 / median
    3.0, exactly), and the two replays' slowest 1 % share few cycles; without the host's spikes
    they share all of them."""
    rng = np.random.default_rng(1)
    tail = replayed_tail(lambda: FakeReplay(rng, host_spikes), CYCLES, repeats=3)
    assert tail["cycles"] == CYCLES and tail["repeats"] == 3
    assert tail["least_median_us"] == 40.0 and tail["least_p99_us"] == pytest.approx(120.0, abs=1e-9)
    assert tail["least_p99_over_median"] == pytest.approx(3.0, abs=1e-9)
    if host_spikes:
        assert min(tail["p99_us"]) == pytest.approx(240.0, abs=1e-9)
        assert tail["top_shared"] < 0.2
    else:
        assert tail["top_shared"] == 1.0
    assert any("per-cycle minimum" in line for line in tail_lines(tail)) and tail_lines(None) == []
