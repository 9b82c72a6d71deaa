"""write_run: summary and log first and always valid, figures last and allowed to fail."""

from __future__ import annotations

import json
import sys
import types
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from compliant_walk.outputs.run_files import default_out_dir, to_jsonable, write_run
from compliant_walk.scenarios import Scenario, load_scenario


@dataclass
class FakeResult:
    """The fields of compliant_walk.sim.closed_loop.RunResult that write_run reads."""

    scenario: Scenario
    log: dict[str, np.ndarray] = field(default_factory=lambda: {"time": np.linspace(0.0, 1.0, 5),
                                                                "com/true": np.zeros((5, 3))})
    fell: bool = True
    fall_time: float | None = 0.8
    steps_completed: int = 1
    sim_time: float = 1.0
    wall_time_s: float = 0.1
    interrupted: bool = False
    error: str | None = None


def install(monkeypatch: pytest.MonkeyPatch, name: str, **attrs: Any) -> None:
    module = types.ModuleType(name)
    for key, value in attrs.items():
        setattr(module, key, value)
    monkeypatch.setitem(sys.modules, name, module)


def broken(*args: Any, **kwargs: Any) -> None:
    raise RuntimeError("no OpenGL\nsecond line")


def test_summary_and_log_survive_a_figure_failure_with_a_one_line_warning(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    install(monkeypatch, "compliant_walk.analysis.metrics",
            summarize=lambda r: {"scenario": r.scenario.name, "fell": r.fell, "cop_margin_min": np.float64("inf"),
                                 "controller_time_us": {"median": np.float32(12.5), "p99": np.int64(40)}})
    install(monkeypatch, "compliant_walk.analysis.figures", write_figures=broken)
    out = write_run(FakeResult(load_scenario("level")), tmp_path / "run")
    summary = json.loads((out / "summary.json").read_text())
    assert summary == {"scenario": "level", "fell": True, "cop_margin_min": None,
                       "controller_time_us": {"median": 12.5, "p99": 40}, "interrupted": False, "error": None,
                       "stopped_early": False}
    with np.load(out / "log.npz") as log:
        assert sorted(log.files) == ["com/true", "time"]
        np.testing.assert_allclose(log["time"], np.linspace(0.0, 1.0, 5), atol=1e-15)
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "warning" in err and "no OpenGL" in err
    assert not list(out.glob(".*.tmp"))  # no temporary files left behind


def test_a_failing_summary_falls_back_to_the_run_results_own_fields(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    install(monkeypatch, "compliant_walk.analysis.metrics", summarize=broken)
    install(monkeypatch, "compliant_walk.analysis.figures", write_figures=lambda log, out, title="": None)
    out = write_run(FakeResult(load_scenario("stand"), error="ValueError: boom"), tmp_path / "run")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"] == "stand" and summary["fell"] is True and summary["fall_time"] == 0.8
    assert summary["error"] == "ValueError: boom" and "RuntimeError: no OpenGL" in summary["summary_error"]


def test_json_values_are_plain_and_nan_is_null() -> None:
    value = {"a": np.array([1.0, np.nan]), "b": (np.bool_(True), None), 3: float("-inf")}
    assert to_jsonable(value) == {"a": [1.0, None], "b": [True, None], "3": None}


def test_the_default_out_dir_is_runs_scenario_timestamp_and_never_reused(tmp_path: Path) -> None:
    now = datetime(2024, 5, 6, 7, 8, 9)
    first = default_out_dir("level", root=tmp_path, now=now)
    assert first == tmp_path / "level-20240506-070809"
    first.mkdir()
    assert default_out_dir("level", root=tmp_path, now=now) == tmp_path / "level-20240506-070809-2"
    assert default_out_dir("level", now=now) == Path("runs") / "level-20240506-070809"
