"""Blind walks on the shipped terrain scenarios, the controller's ground estimate against the
plant's truth, and the paper's touchdown timing (``[controller] touchdown = "time"``).

Shortened walks (``with_steps``) keep the suite fast; README, "Terrain", has the full runs.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from compliant_walk.analysis.figures_ground import ground_truth_and_estimate
from compliant_walk.controller.interface.enums import Support
from compliant_walk.controller.params.config import ControllerConfig
from compliant_walk.controller.params.contact_params import TouchdownMode, TouchdownParams
from compliant_walk.controller.swing.contact_estimation import contact_ends_swing, waits_for_contact
from compliant_walk.controller.swing.ground_estimate import GroundEstimate, sole_plane
from compliant_walk.errors import ConfigError
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

HEIGHT_TOL_M = 0.01   # the controller's ground height under a foot, against the truth
SLOPE_TOL_DEG = 0.5   # its slope along x


def corners(x: float, z: float, slope_deg: float = 0.0) -> np.ndarray:
    """A sole's four corners (0.25 m by 0.15 m) centred at (x, 0, z) on a plane rising along x."""
    dx = np.array([0.15, 0.15, -0.10, -0.10]) - 0.025
    dy = np.array([0.075, -0.075, -0.075, 0.075])
    return np.column_stack([x + dx, dy, z + dx * math.tan(math.radians(slope_deg))])


def test_the_sole_plane_of_corners_on_a_slope_is_that_slope() -> None:
    z, sx, sy = sole_plane(corners(0.3, 0.1, 8.0))
    assert z == pytest.approx(0.1, abs=1e-12) and sx == pytest.approx(8.0, abs=1e-9) and sy == pytest.approx(0.0, abs=1e-9)


def test_the_ground_estimate_chains_the_step_between_the_feet_at_each_lift_off() -> None:
    """Left lands 10 cm up on a 5 deg slope (the right still on the start's ground): once the
    left carries a quarter of the load and is at rest, at the next lift-off its ground is
    0.1 m up, 5 deg, from the corners of that cycle."""
    g = GroundEstimate()
    both = np.vstack([corners(0.3, 0.0), corners(0.0, 0.0)])
    landed = np.vstack([corners(0.3, -0.6), corners(0.0, -0.7)])  # in G: 0.1 m apart
    landed[:4] = corners(0.3, -0.6, 5.0)
    force = np.r_[np.full(4, 10.0), np.full(4, 100.0)]
    g.update(0.0, Support.RIGHT, both, force)        # the left swings
    g.update(1.0, Support.DOUBLE, landed, force)      # it landed, not yet loaded: no snapshot
    g.update(1.1, Support.DOUBLE, landed, np.r_[np.full(4, 60.0), np.full(4, 60.0)])
    assert np.isnan(g.value[0, 3])                    # made at the lift-off, not before
    g.update(1.2, Support.LEFT, landed, force)       # the right lifts
    height, sx, sy, t = g.value[0]
    assert (height, sx, sy, t) == pytest.approx((0.1, 5.0, 0.0, 1.1), abs=1e-9)
    assert g.value[1, 0] == 0.0 and np.isnan(g.value[1, 3])


@pytest.mark.parametrize(("name", "steps"), [("stairs-up", 4), ("ramp-up", 5), ("ramp-down", 5)])
def test_the_controllers_ground_under_each_foot_follows_the_terrain_blind(name: str, steps: int) -> None:
    """Every landed foot's ground height within 1 cm of the terrain's under its sole centre and
    its slope along x within 0.5 deg of the plane through its true corners; the walk does not fall, and its last estimate is
    off level ground (the terrain was reached)."""
    result = simulate(load_scenario(name).with_steps(steps))
    assert not result.fell and result.error is None
    data = ground_truth_and_estimate(result.log)
    assert len(data) >= steps - 1
    assert np.max(np.abs(data[:, 3] - data[:, 4])) <= HEIGHT_TOL_M
    assert np.max(np.abs(data[:, 5] - data[:, 6])) <= SLOPE_TOL_DEG
    assert abs(data[-1, 4]) >= 0.015


@pytest.mark.parametrize(("name", "steps"), [("ramp-up-dynamic", 8), ("rough-dynamic", 8), ("slippery", 14)])
def test_the_dynamic_gait_walks_the_shipped_terrain_without_falling(name: str, steps: int) -> None:
    """No fall, no error, every step taken (slippery: the whole walk, across the patch)."""
    scenario = load_scenario(name).with_steps(steps)
    result = simulate(scenario)
    assert not result.fell and result.error is None and result.steps_completed == steps
    if name == "slippery":
        zone = scenario.terrain.patches.zones[0]
        assert result.log["com_true_world"][-1, 0] > zone.position + zone.length


def test_touchdown_time_is_read_from_the_controller_table_and_ends_a_swing_only_by_time() -> None:
    cfg = ControllerConfig.from_flat({"touchdown": "time"})
    assert cfg.touchdown.mode is TouchdownMode.TIME
    assert not contact_ends_swing(cfg.touchdown) and not waits_for_contact(cfg.touchdown)
    default = TouchdownParams()
    assert default.mode is TouchdownMode.CONTACT and contact_ends_swing(default) and waits_for_contact(default)
    assert not contact_ends_swing(TouchdownParams(early=False))
    with pytest.raises(ConfigError) as info:
        ControllerConfig.from_flat({"touchdown": "sensor"})
    assert info.value.key == "controller.touchdown" and '"contact", "time"' in str(info.value)


def test_with_the_papers_timing_a_swing_that_meets_the_ground_early_goes_on_to_its_time() -> None:
    """rocker-along-static's first swing lands on the board early: with touchdown = "time" the
    single support ends only when its time is up (within a control period), with the
    observer's touchdown later than that without it."""
    base = load_scenario("rocker-along-static").with_steps(3)
    timed = load_scenario("rocker-along-static-time").with_steps(3)
    assert timed.controller.touchdown.mode is TouchdownMode.TIME
    ends = {}
    for label, scenario in (("contact", base), ("time", timed)):
        log = simulate(scenario).log
        support, t = log["support"], log["time"]
        single = np.flatnonzero(support != Support.DOUBLE)
        starts = single[np.r_[True, np.diff(single) > 1]]
        stops = single[np.r_[np.diff(single) > 1, True]]
        ends[label] = [t[b] - t[a] for a, b in zip(starts, stops, strict=True)]
    duration = timed.gait.single_support_s
    period = timed.sim.control_period
    assert all(abs(d - duration) <= 2 * period for d in ends["time"][:2])
    assert min(ends["contact"][:2]) < duration - 0.05
