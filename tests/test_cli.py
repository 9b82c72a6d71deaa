"""The ``compliant-walk`` command, run in-process through ``main()`` and once as a subprocess.

Most tests replace the simulator by a stand-in (``fake_simulate``) so that they test the
command's own logic: validation before anything is written, exit codes, progress, outputs.
One test runs the real simulator for 2 steps once ``compliant_walk.sim.closed_loop`` exists.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import types
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from compliant_walk.cli import main
from compliant_walk.scenarios import Scenario


@dataclass
class FakeResult:
    """The fields of compliant_walk.sim.closed_loop.RunResult the CLI and write_run use."""

    scenario: Scenario
    log: dict[str, np.ndarray] = field(default_factory=lambda: {"time": np.arange(3) * 0.002})
    fell: bool = False
    fall_time: float | None = None
    steps_completed: int = 0
    sim_time: float = 0.004
    wall_time_s: float = 0.01
    interrupted: bool = False
    error: str | None = None


@pytest.fixture
def fake_simulate(monkeypatch: pytest.MonkeyPatch) -> dict[str, Any]:
    """Stand-ins for simulate, summarize and write_figures; set ``outcome`` to change the result."""
    state: dict[str, Any] = {"outcome": {}, "calls": []}

    def simulate(scenario: Scenario, *, progress: Any = None) -> FakeResult:
        state["calls"].append(scenario)
        if progress is not None:
            progress(0.5, 1.0, 0, scenario.gait.steps)
        return FakeResult(scenario=scenario, steps_completed=scenario.gait.steps, **state["outcome"])

    def summarize(result: FakeResult) -> dict[str, Any]:
        return {"scenario": result.scenario.name, "fell": result.fell, "fall_time": result.fall_time,
                "steps_completed": result.steps_completed, "sim_time": result.sim_time,
                "distance_forward": 0.4, "com_error_rms": float("nan")}

    def write_figures(log: dict[str, np.ndarray], out_dir: Path, title: str = "") -> None:
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / "com.png").write_bytes(b"png")

    for name, attrs in (("compliant_walk.sim.closed_loop", {"simulate": simulate}),
                        ("compliant_walk.analysis.metrics", {"summarize": summarize}),
                        ("compliant_walk.analysis.figures", {"write_figures": write_figures})):
        module = types.ModuleType(name)
        for key, value in attrs.items():
            setattr(module, key, value)
        monkeypatch.setitem(sys.modules, name, module)
    return state


def test_scenarios_lists_level_and_stand_one_line_each(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenarios"]) == 0
    lines = capsys.readouterr().out.splitlines()
    names = [line.split()[0] for line in lines]
    assert "level" in names and "stand" in names
    assert any(line.startswith("level") and "paper III-A" in line for line in lines)


def test_python_dash_m_compliant_walk_lists_the_scenarios() -> None:
    proc = subprocess.run([sys.executable, "-m", "compliant_walk", "scenarios"], capture_output=True, text=True,
                          timeout=60, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "level" in proc.stdout and "stand" in proc.stdout


def test_describe_documents_every_section_with_ranges(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["describe"]) == 0
    out = capsys.readouterr().out
    for text in ("gait.step_length", "[-0.2, 0.52] m", "terrain.max_slope_deg", "plant.friction",
                 "push.force", "sim.control_period", "controller.com_kp_xy"):
        assert text in out


def test_no_command_is_bad_usage(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([]) == 2
    assert "usage" in capsys.readouterr().err


@pytest.mark.parametrize(("text", "key"), [
    ("[gait]\nstep_length = 0.9\n", "gait.step_length"),
    ("[gait]\ndouble_support = 1.0\nsingle_support = 0.75\n", "gait.single_support"),  # a combination
    ('[gait]\nmode = "quasi-dynamic"\nstep_width = 0.4\n', "gait.step_width"),      # per mode
    ('[gait]\nmode = "quasi-dynamic"\nsingle_support = 0.6\ndouble_support = 1.0\n', "gait.double_support"),
    ("[gait]\nsteps = \"ten\"\n", "gait.steps"),
    ("[gait]\nspeed = 1\n", "gait.speed"),
    ('[terrain]\ntype = "rocker"\nlength = -1.2\n', "terrain.length"),
    ('[terrain]\ntype = "rocker"\nmax_slope_deg = 45\n', "terrain.max_slope_deg"),
    ('[terrain]\ntype = "rocker"\naxis = "diagonal"\n', "terrain.axis"),
    ("[sim]\ncontrol_period = 0.0025\n", "sim.control_period"),
])
def test_a_bad_scenario_file_exits_2_naming_the_key_and_writes_nothing(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], fake_simulate: dict[str, Any], text: str, key: str) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    out = tmp_path / "out"
    assert main(["run", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("compliant-walk: error: ") and "bad.toml" in err and f"'{key}'" in err
    assert not out.exists() and fake_simulate["calls"] == []


def test_a_negative_step_count_and_an_unknown_name_exit_2(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], fake_simulate: dict[str, Any]) -> None:
    out = tmp_path / "out"
    assert main(["run", "level", "--steps", "-1", "--out", str(out)]) == 2
    assert "gait.steps" in capsys.readouterr().err
    assert main(["run", "no-such-scenario", "--out", str(out)]) == 2
    assert "level" in capsys.readouterr().err
    assert main(["run", "level", "--steps", "two", "--out", str(out)]) == 2
    assert not out.exists() and fake_simulate["calls"] == []


def test_a_completed_run_exits_0_and_writes_summary_log_and_figures(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], fake_simulate: dict[str, Any]) -> None:
    out = tmp_path / "out"
    assert main(["run", "level", "--steps", "2", "--out", str(out)]) == 0
    assert fake_simulate["calls"][0].gait.steps == 2
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"] == "level" and summary["com_error_rms"] is None  # NaN becomes null
    assert summary["interrupted"] is False and summary["error"] is None
    with np.load(out / "log.npz") as log:
        np.testing.assert_allclose(log["time"], [0.0, 0.002, 0.004], atol=1e-15)
    assert (out / "figures" / "com.png").is_file()
    captured = capsys.readouterr()
    assert str(out) in captured.out and "distance forward: 0.4 m" in captured.out
    assert captured.err == ""  # not a terminal: no progress line


@pytest.mark.parametrize(("outcome", "code"), [
    ({"fell": True, "fall_time": 3.2}, 1),
    ({"error": "SolverError: infeasible"}, 1),
    ({"interrupted": True}, 130),
])
def test_a_fall_a_failure_or_an_interrupt_still_writes_summary_and_log(
        tmp_path: Path, fake_simulate: dict[str, Any], outcome: dict[str, Any], code: int) -> None:
    fake_simulate["outcome"] = outcome
    out = tmp_path / "out"
    assert main(["run", "stand", "--out", str(out)]) == code
    summary = json.loads((out / "summary.json").read_text())
    assert summary["fell"] is outcome.get("fell", False)
    assert summary["error"] == outcome.get("error") and summary["interrupted"] is outcome.get("interrupted", False)
    assert (out / "log.npz").is_file()


def test_progress_is_one_updating_line_on_a_terminal(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], fake_simulate: dict[str, Any],
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert main(["run", "level", "--steps", "3", "--out", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err
    assert "\r  t = 0.5 / 1.0 s  steps 0/3" in err and err.endswith("\n")


def test_a_real_two_step_run_writes_its_outputs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    code = main(["run", "level", "--steps", "2", "--out", str(out)])
    assert code in (0, 1), capsys.readouterr().err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"] == "level" and "fell" in summary
    with np.load(out / "log.npz") as log:
        assert "time" in log.files and log["time"].size > 0
    assert list((out / "figures").glob("*.png"))
    assert code == 0, f"the robot fell in 2 steps of level walking: {summary}"


def test_a_reader_that_stops_early_ends_the_command_quietly() -> None:
    """`compliant-walk describe | head -1`: once its reader closes the pipe, the command stops
    with exit 1 and no traceback on stderr (describe writes about 30 kB; the pipe is made to
    hold 4 kB, so the command is still writing when the reader closes it)."""
    fcntl = pytest.importorskip("fcntl")
    if not hasattr(fcntl, "F_SETPIPE_SZ"):
        pytest.skip("the pipe's size cannot be set here (Linux only)")
    read_end, write_end = os.pipe()
    fcntl.fcntl(write_end, fcntl.F_SETPIPE_SZ, 4096)
    proc = subprocess.Popen([sys.executable, "-m", "compliant_walk", "describe"], stdout=write_end, stderr=subprocess.PIPE)
    os.close(write_end)
    assert proc.stderr is not None
    with os.fdopen(read_end, "rb") as reader:
        assert reader.readline().startswith(b"Scenario file keys")
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 1
    assert "Traceback" not in err and "BrokenPipe" not in err, err
