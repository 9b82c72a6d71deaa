"""The run's end on the command line: the summary lines and the figures a short log allows."""

import json

import numpy as np

from compliant_walk.analysis.odometry import has_odometry
from compliant_walk.outputs.console import print_summary


def _summary(tmp_path, **fields):
    (tmp_path / "summary.json").write_text(json.dumps({"fell": False, "sim_time": 25.0, **fields}))
    return tmp_path


def test_a_planned_walk_prints_its_steps_out_of_the_plan(tmp_path, capsys):
    print_summary(_summary(tmp_path, steps_completed=7), steps_total=10)
    assert "steps completed:  7/10" in capsys.readouterr().out


def test_a_commanded_walk_prints_its_steps_without_a_planned_count(tmp_path, capsys):
    print_summary(_summary(tmp_path, steps_completed=29), steps_total=0)
    out = capsys.readouterr().out
    assert "steps completed:  29 (commanded)" in out and "/0" not in out


def _odometry_log(rows):
    return {"time": np.arange(rows) * 0.002, "com_odometry": np.zeros((rows, 3)),
            "com_true_world": np.zeros((rows, 3)), "corner_pos_world": np.zeros((rows, 8, 3))}


def test_a_log_of_one_cycle_has_no_odometry_path_and_one_of_two_has():
    assert not has_odometry(_odometry_log(1))  # a fall in the first cycle: no odometry figure
    assert has_odometry(_odometry_log(2))
    assert not has_odometry({"time": np.zeros(5)})
