"""``compliant-walk push-limit``: the capture-point bound's geometry, the push timing, and one
real (short) bisection of a standing forward push."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from compliant_walk.cli import main
from compliant_walk.experiments.push_bound import model_mass_kg, push_bound, ray_to_polygon_edge
from compliant_walk.experiments.push_limit import PushDirection, PushPhase, push_limit, push_time_s
from compliant_walk.scenarios import load_scenario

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


def test_model_mass_is_the_robot_total():
    assert model_mass_kg() == pytest.approx(62.25, abs=0.01)
    assert model_mass_kg(load_scenario("level").robot) == pytest.approx(62.25, abs=0.01)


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
    assert limit.failed_ns is None or limit.failed_ns == min(failed)
    assert limit.ratio == pytest.approx(limit.survived_ns / bound.bound_ns)
    assert limit.to_json()["bound_parts"]["mass_kg"] == pytest.approx(62.25, abs=0.01)


def test_cli_bad_duration_is_exit_2(tmp_path, capsys):
    assert main(["push-limit", "--duration", "0", "--out", str(tmp_path / "o")]) == 2
    assert "--duration" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_cli_writes_json(tmp_path):
    out = tmp_path / "o"
    assert main(["push-limit", "--phase", "standing", "--direction", "left", "--depth", "0", "--out", str(out)]) == 0
    (entry,) = json.loads((out / "push_limits.json").read_text())
    assert entry["phase"] == "standing" and entry["direction"] == "left" and entry["bound_ns"] > 0
