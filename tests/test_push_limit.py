"""``compliant-walk push-limit``: the capture-point bound's geometry, the push timing, one
real (short) bisection of a standing forward push, and the 0.7 target in every phase and
direction (slow)."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from compliant_walk.cli import main
from compliant_walk.experiments.push_bound import PushBound, model_mass_kg, push_bound, ray_to_polygon_edge
from compliant_walk.experiments.push_limit import (
    CHECK_SHARES,
    STAND_PUSH_S,
    SURVIVE_S,
    PushDirection,
    PushLimit,
    PushPhase,
    base_scenario,
    push_limit,
    push_time_s,
    survives,
)
from compliant_walk.experiments.push_report import limits_table, write_limits
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import simulate

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0], [0.0, 2.0]])  # counter-clockwise


def test_ray_to_the_support_edge():
    assert ray_to_polygon_edge(np.array([0.25, 0.5]), np.array([1.0, 0.0]), SQUARE) == pytest.approx(0.75)
    assert ray_to_polygon_edge(np.array([0.25, 0.5]), np.array([0.0, -1.0]), SQUARE) == pytest.approx(0.5)
    diag = np.array([1.0, 1.0]) / math.sqrt(2)
    assert ray_to_polygon_edge(np.array([0.5, 0.5]), diag, SQUARE) == pytest.approx(0.5 * math.sqrt(2))
    assert ray_to_polygon_edge(np.array([2.0, 0.5]), np.array([1.0, 0.0]), SQUARE) == 0.0  # outside


def _moving_log(speed_m_s: float) -> dict:
    """A 1 s log at 2 ms: one 0.25 x 0.15 m sole (corners at z = 0) loaded, the CoM 0.76 m
    above its centre and moving along x at ``speed_m_s``."""
    time = np.arange(500) * 0.002
    com = np.zeros((500, 3))
    com[:, 0], com[:, 2] = speed_m_s * (time - 0.5), 0.76
    corners = np.array([[0.125, 0.075, 0.0], [0.125, -0.075, 0.0], [-0.125, -0.075, 0.0], [-0.125, 0.075, 0.0]] * 2)
    force = np.zeros((500, 8))
    force[:, :4] = 150.0
    return {"time": time, "com_true_world": com, "corner_pos_world": np.repeat(corners[None], 500, axis=0),
            "corner_force_true": force}


@pytest.mark.parametrize("speed_m_s", [0.0, 0.1, -0.2])
def test_the_bound_is_measured_from_the_capture_point(speed_m_s):
    """d = 0.125 m - v / omega forward (v / omega closer to the toes when moving toward them);
    the CoM's own distance stays 0.125 m beside it."""
    bound = push_bound(_moving_log(speed_m_s), 0.5, np.array([1.0, 0.0]), 62.25, gravity_m_s2=9.81)
    omega = math.sqrt(9.81 / 0.76)
    assert bound.com_speed_m_s == pytest.approx(speed_m_s, abs=1e-9)
    assert bound.distance_m == pytest.approx(0.125 - speed_m_s / omega, abs=1e-9)
    assert bound.distance_from_com_m == pytest.approx(0.125, abs=1e-9)
    assert bound.bound_ns == pytest.approx(62.25 * omega * bound.distance_m)
    assert bound.com_bound_ns == pytest.approx(62.25 * omega * 0.125)


def test_push_time_is_the_middle_of_the_second_phase_of_its_kind():
    time = np.arange(10) * 1.0
    support = np.array([0, 0, 2, 2, 0, 0, 0, 1, 1, 0])
    log = {"time": time, "support": support}
    assert push_time_s(log, PushPhase.DOUBLE) == pytest.approx(5.0)
    assert push_time_s(log, PushPhase.SINGLE) == pytest.approx(7.5)


def test_first_and_closing_push_times_are_the_middles_of_the_first_and_last_phases():
    """The closing double support is taken as long as the first (the log's last double
    support runs on into the final stance): times exact to 1e-9 s."""
    time = np.arange(14) * 1.0
    support = np.array([0, 0, 2, 2, 0, 1, 1, 1, 0, 2, 0, 0, 0, 0])
    log = {"time": time, "support": support}
    assert push_time_s(log, PushPhase.FIRST_DOUBLE) == pytest.approx(0.5)
    assert push_time_s(log, PushPhase.FIRST_SINGLE) == pytest.approx(2.5)
    assert push_time_s(log, PushPhase.CLOSING_SINGLE) == pytest.approx(9.0)
    assert push_time_s(log, PushPhase.CLOSING_DOUBLE) == pytest.approx(10.5)


def test_model_mass_is_the_robot_total():
    assert model_mass_kg() == pytest.approx(62.25, abs=0.01)
    assert model_mass_kg(load_scenario("level").robot) == pytest.approx(62.25, abs=0.01)


def _limit(trials: tuple[tuple[float, bool], ...]) -> PushLimit:
    survived = max((j for j, ok in trials if ok), default=0.0)
    return PushLimit("dynamic", PushPhase.DOUBLE, PushDirection.FORWARD, 0.1, 1.5, survived, None,
                     PushBound(62.25, 0.64, 3.9, 0.2, 48.6), trials)


def test_a_push_that_falls_below_the_bisections_limit_marks_it_not_monotone():
    """Trials 20 ok, 30 fell, 25 ok, then the checks 6.25 ok, 12.5 fell, 18.75 ok: the bisection's
    25 N s is not what every smaller push held; that is 6.25 N s (exact arithmetic)."""
    limit = _limit(((20.0, True), (30.0, False), (25.0, True), (6.25, True), (12.5, False), (18.75, True)))
    assert limit.survived_ns == 25.0
    assert limit.held_all_ns == 6.25
    assert not limit.monotone
    assert "NOT monotone" in limit.line() and limit.to_json()["held_all_impulse_ns"] == 6.25
    monotone = _limit(((20.0, True), (30.0, False), (25.0, True), (6.25, True), (12.5, True), (18.75, True)))
    assert monotone.monotone and monotone.held_all_ns == 25.0 and "NOT" not in monotone.line()


def test_the_table_and_figure_show_where_a_smaller_push_fell(tmp_path):
    limit = _limit(((20.0, True), (30.0, False), (25.0, True), (6.25, True), (12.5, False), (18.75, True)))
    assert "25.0 / 48.6 = 0.51" in limits_table([limit]) and "all held up to 6.2" in limits_table([limit])
    write_limits([limit], tmp_path, plot=True)
    assert (tmp_path / "push_limits.png").stat().st_size > 0 and (tmp_path / "push_limits.md").exists()


def test_a_standing_forward_push_bisection_against_its_bound():
    limit = push_limit("level", PushPhase.STANDING, PushDirection.FORWARD, 0.1, depth=1)
    bound = limit.bound
    assert bound.com_height_m == pytest.approx(0.76, abs=0.02)
    assert bound.omega_1_s == pytest.approx(math.sqrt(9.81 / bound.com_height_m))
    assert 0.05 < bound.distance_m < 0.2  # inside a 0.25 m long sole
    assert bound.bound_ns == pytest.approx(bound.mass_kg * bound.omega_1_s * bound.distance_m)
    survived = [j for j, ok in limit.trials if ok]
    failed = [j for j, ok in limit.trials if not ok]
    assert limit.survived_ns == max(survived, default=0.0)
    assert limit.failed_ns is None or limit.failed_ns in failed
    checked = [j for j, _ in limit.trials[-len(CHECK_SHARES):]]  # the monotonicity checks, after the bisection
    assert checked == pytest.approx([share * limit.survived_ns for share in CHECK_SHARES], abs=1e-12)
    assert limit.held_all_ns <= limit.survived_ns
    assert limit.monotone == (limit.held_all_ns == limit.survived_ns)
    assert limit.ratio == pytest.approx(limit.survived_ns / bound.bound_ns)
    assert limit.to_json()["bound_parts"]["mass_kg"] == pytest.approx(62.25, abs=0.01)


PUSH_TARGET = 0.7  # the largest survived impulse / the capture-point bound m omega d
# README "Pushes": the bound m omega d [N s] of each phase and direction on `level`
README_BOUNDS_NS = {
    (PushPhase.STANDING, PushDirection.FORWARD): 28.0, (PushPhase.STANDING, PushDirection.BACKWARD): 28.0,
    (PushPhase.STANDING, PushDirection.LEFT): 50.3, (PushPhase.STANDING, PushDirection.RIGHT): 50.3,
    (PushPhase.DOUBLE, PushDirection.FORWARD): 27.7, (PushPhase.DOUBLE, PushDirection.BACKWARD): 51.0,
    (PushPhase.DOUBLE, PushDirection.LEFT): 40.1, (PushPhase.DOUBLE, PushDirection.RIGHT): 37.8,
    (PushPhase.SINGLE, PushDirection.FORWARD): 19.2, (PushPhase.SINGLE, PushDirection.BACKWARD): 36.7,
    (PushPhase.SINGLE, PushDirection.LEFT): 10.8, (PushPhase.SINGLE, PushDirection.RIGHT): 22.7,
}
_references: dict[PushPhase, tuple] = {}


def _unpushed(phase: PushPhase):
    """The scenario pushed in ``phase``, the push time [s] and the unpushed run's log (once per phase)."""
    if phase not in _references:
        scenario = base_scenario("level", phase)
        if phase is PushPhase.STANDING:
            scenario = dataclasses.replace(scenario, sim=dataclasses.replace(scenario.sim, duration=STAND_PUSH_S + SURVIVE_S))
        reference = simulate(scenario)
        assert not reference.fell and reference.error is None
        _references[phase] = (scenario, push_time_s(reference.log, phase), reference.log)
    return _references[phase]


@pytest.mark.slow
@pytest.mark.parametrize(("phase", "direction"), list(README_BOUNDS_NS), ids=lambda v: v.value)
def test_every_phase_and_direction_survives_0_7_of_its_capture_point_bound(phase, direction):
    """The README's claim: every case reaches the 0.7 target. A 0.1 s push of 0.7 m omega d on
    the trunk is survived (no fall for 2 s after it); the bound is the README's within 3 %."""
    scenario, at_s, log = _unpushed(phase)
    bound = push_bound(log, at_s, direction.unit, model_mass_kg(scenario.robot))
    assert bound.bound_ns == pytest.approx(README_BOUNDS_NS[phase, direction], rel=0.03)
    impulse_ns = PUSH_TARGET * bound.bound_ns
    assert survives(scenario, at_s, direction, impulse_ns, 0.1), (
        f"{phase.value} {direction.value}: fell after a {impulse_ns:.1f} N s push (0.7 of {bound.bound_ns:.1f} N s)")


def test_cli_bad_duration_is_exit_2(tmp_path, capsys):
    assert main(["push-limit", "--duration", "0", "--out", str(tmp_path / "o")]) == 2
    assert "--duration" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_cli_writes_json(tmp_path):
    out = tmp_path / "o"
    assert main(["push-limit", "--phase", "standing", "--direction", "left", "--depth", "0", "--out", str(out)]) == 0
    (entry,) = json.loads((out / "push_limits.json").read_text())
    assert entry["phase"] == "standing" and entry["direction"] == "left" and entry["bound_ns"] > 0


def test_a_table_of_pushes_told_to_the_controller_says_so():
    told = dataclasses.replace(_limit(((20.0, True), (30.0, False))), known_push=True)
    assert "told to the controller" in limits_table([told]) and told.line().startswith("(known)")
    assert told.to_json()["known_push"] is True
    assert "told" not in limits_table([_limit(((20.0, True), (30.0, False)))])


def test_cli_a_known_push_on_the_static_stand_is_exit_2(tmp_path, capsys):
    """`stand`, pushed standing, walks the static gait: there is no DCM law to tell."""
    assert main(["push-limit", "--phase", "standing", "--known-push", "--out", str(tmp_path / "o")]) == 2
    assert "push.known" in capsys.readouterr().err
