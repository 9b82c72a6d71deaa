"""A scenario's ``[[command]]`` schedule (scenarios/schema.py, loader.py): what it needs (the
dynamic gait, no steps or goal of its own, a sim.duration) and the clear errors, naming the
file, the key and the valid range, for everything else."""

from __future__ import annotations

import pytest

from compliant_walk.cli import main
from compliant_walk.errors import ConfigError
from compliant_walk.scenarios import load_scenario
from compliant_walk.scenarios.loader import scenario_from_dict

GOOD = '[gait]\nmode = "dynamic"\n[sim]\nduration = 6.0\n'


def _file(tmp_path, text: str):
    path = tmp_path / "steer.toml"
    path.write_text(text)
    return path


def test_a_schedule_walks_the_dynamic_gait_until_sim_duration_without_steps():
    scenario = scenario_from_dict({"gait": {"mode": "dynamic"}, "sim": {"duration": 6.0},
                                   "command": [{"time": 0.0, "velocity": [0.3, 0.0, 0.0]},
                                               {"time": 4.0, "velocity": [0.0, 0.0, 0.0]}]})
    assert scenario.gait.steps == 0 and scenario.gait.goal is None
    assert [(c.time, c.velocity) for c in scenario.commands] == [(0.0, (0.3, 0.0, 0.0)), (4.0, (0.0, 0.0, 0.0))]


def test_the_shipped_dynamic_commands_schedule_loads():
    scenario = load_scenario("dynamic-commands")
    assert [c.velocity for c in scenario.commands] == [(0.5, 0.0, 0.0), (0.0, 0.2, 0.0), (0.0, 0.0, 20.0),
                                                       (-0.2, 0.0, 0.0), (0.0, 0.0, 0.0)]
    assert scenario.sim.duration and not scenario.plant.lock_hip_yaw


@pytest.mark.parametrize("text, key, words", [
    (GOOD + "[[command]]\nvelocity = [0.3, 0.0, 0.0]\n", "command[0].time", "required"),
    (GOOD + "[[command]]\ntime = 0.0\n", "command[0].velocity", "required"),
    (GOOD + "[[command]]\ntime = 0.0\nvelocity = [0.3, 0.0]\n", "command[0].velocity", "3 numbers"),
    (GOOD + "[[command]]\ntime = 0.0\nvelocity = [0.3, 0.0, 0.0]\nspeed = 1\n", "command[0].speed", "unknown key"),
    (GOOD + "[command]\ntime = 0.0\n", "command", "[[command]]"),
    (GOOD + "[[command]]\ntime = 0.0\nvelocity = [0.9, 0.0, 0.0]\n", "command[0].velocity", "vx_m_s [-0.267, 0.533]"),
    (GOOD + "[[command]]\ntime = 0.0\nvelocity = [0.0, 0.5, 0.0]\n", "command[0].velocity", "vy_m_s"),
    (GOOD + "[[command]]\ntime = 0.0\nvelocity = [0.0, 0.0, 10.0]\n", "command[0].velocity", "lock_hip_yaw"),
    (GOOD + "[[command]]\ntime = 0.0\nvelocity = [0.5, 0.2, 0.0]\n", "command[0].velocity", "does not reach"),
    (GOOD + "[[command]]\ntime = 2.0\nvelocity = [0.3, 0.0, 0.0]\n[[command]]\ntime = 1.0\nvelocity = [0.0, 0.0, 0.0]\n",
     "command[1].time", "increase"),
    (GOOD + "[[command]]\ntime = 7.0\nvelocity = [0.3, 0.0, 0.0]\n", "command[0].time", "(-1, 6) s"),
    ('[gait]\nmode = "dynamic"\n[[command]]\ntime = 0.0\nvelocity = [0.3, 0.0, 0.0]\n', "sim.duration", "required"),
    ('[sim]\nduration = 6.0\n[[command]]\ntime = 0.0\nvelocity = [0.3, 0.0, 0.0]\n', "gait.mode", '"dynamic"'),
    ('[gait]\nmode = "dynamic"\nsteps = 4\n[sim]\nduration = 6.0\n[[command]]\ntime = 0.0\nvelocity = [0.3, 0.0, 0.0]\n',
     "gait.steps", "leave steps and goal out"),
])
def test_a_bad_schedule_is_a_clear_error_naming_the_file_and_key(tmp_path, text, key, words):
    with pytest.raises(ConfigError) as info:
        load_scenario(_file(tmp_path, text))
    assert info.value.key == key and words in str(info.value) and "steer.toml" in str(info.value)


def test_run_rejects_a_bad_schedule_before_anything_runs(tmp_path, capsys):
    path = _file(tmp_path, GOOD + "[[command]]\ntime = 0.0\nvelocity = [0.9, 0.0, 0.0]\n")
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "command[0].velocity" in err and "steer.toml" in err and not out.exists()


def test_describe_documents_the_command_keys(capsys):
    assert main(["describe"]) == 0
    out = capsys.readouterr().out
    assert "command.time" in out and "command.velocity" in out
