"""``compliant-walk push-limit``: the capture-point bound's geometry, the push timing, and one
real (short) bisection of a standing forward push."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from compliant_walk.cli import main
from compliant_walk.experiments.push_bound import model_mass_kg, ray_to_polygon_edge
from compliant_walk.experiments.push_limit import PushDirection, PushPhase, push_limit, push_time_s

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0], [0.0, 2.0]])  # counter-clockwise


def test_ray_to_the_support_edge():
    assert ray_to_polygon_edge(np.array([0.25, 0.5]), np.array([1.0, 0.0]), SQUARE) == pytest.approx(0.75)
    assert ray_to_polygon_edge(np.array([0.25, 0.5]), np.array([0.0, -1.0]), SQUARE) == pytest.approx(0.5)
    diag = np.array([1.0, 1.0]) / math.sqrt(2)
    assert ray_to_polygon_edge(np.array([0.5, 0.5]), diag, SQUARE) == pytest.approx(0.5 * math.sqrt(2))
    assert ray_to_polygon_edge(np.array([2.0, 0.5]), np.array([1.0, 0.0]), SQUARE) == 0.0  # outside


def test_push_time_is_the_middle_of_the_second_phase_of_its_kind():
    time = np.arange(10) * 1.0
    support = np.array([0, 0, 2, 2, 0, 0, 0, 1, 1, 0])
    log = {"time": time, "support": support}
    assert push_time_s(log, PushPhase.DOUBLE) == pytest.approx(5.0)
    assert push_time_s(log, PushPhase.SINGLE) == pytest.approx(7.5)


def test_model_mass_is_the_robot_total():
    assert model_mass_kg() == pytest.approx(62.25, abs=0.01)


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
