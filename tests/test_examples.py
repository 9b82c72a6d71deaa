"""The scripts under examples/ run as shipped and do what they say."""

from __future__ import annotations

import runpy
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_the_own_loop_example_walks_its_four_steps_and_stands(capsys):
    script = EXAMPLES / "own_loop.py"
    assert len(script.read_text().splitlines()) <= 25  # short enough to read at a glance
    ran = runpy.run_path(str(script), run_name="__main__")
    data, controller = ran["data"], ran["controller"]
    assert controller.finished and controller.steps_completed == 4
    assert controller.safe_since_s is None  # never in safe mode
    assert data.time < 20.0  # ended on controller.finished (the plan: 16 s and 1 s of standing), not the 30 s cap
    # 4 steps of 0.2 m: the trunk ends over the closed-up feet, 0.6-0.8 m ahead of its start
    # (0.69 m measured), standing: trunk at least 0.7 m high, within 5 cm of the start sideways
    x, y, z = data.qpos[:3]
    assert 0.6 < x < 0.8 and abs(y) < 0.05 and z > 0.7
    assert "trunk at x = " in capsys.readouterr().out
