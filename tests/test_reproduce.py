"""``compliant-walk reproduce``: the paper's experiments, their report and its paper-vs-ours table."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest

import compliant_walk.sim.closed_loop
from compliant_walk.cli import main
from compliant_walk.experiments.report import compare
from compliant_walk.experiments.reproduce import EXPERIMENTS, reproduce
from compliant_walk.outputs import render

ROWS = ("CoM steady-state error", "Fall or not", "Board rocked", "Lateral drift", "Static gait climbs along the axis",
        "Corner force tracking")


def level_like(**changes: Any) -> dict[str, Any]:
    """A summary of a walk that went well, with ``changes``."""
    summary = {"fell": False, "fall_time": None, "steps_completed": 10, "steps_planned": 10, "com_error_rms": 0.005,
               "com_error_max": 0.012, "corner_force_error_rms": 9.0, "lateral_drift": 0.001,
               "max_terrain_height_reached": 0.0}
    return summary | changes


def test_reproduce_quick_writes_a_report_embedding_every_figure_and_the_paper_table(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["reproduce", "--quick", "--out", str(tmp_path)]) == 0
    err = capsys.readouterr().err
    for k, e in enumerate(EXPERIMENTS, start=1):
        assert re.search(rf"\[{k}/4\] {e.scenario} \.\.\. done in \d+ s, (no fall|fell)", err), err
    report = (tmp_path / "report.md").read_text()
    assert "Reduced run" in report and "3 steps" in report
    for row in ROWS:
        assert f"| {row} |" in report, row
    assert re.search(r"\| (agrees|differs|n/a) \|", report)
    embedded = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", report)
    assert all((tmp_path / p).is_file() for p in embedded), [p for p in embedded if not (tmp_path / p).is_file()]
    for e in EXPERIMENTS:
        assert f"{e.scenario}/figures/com.png" in embedded and f"{e.scenario}/figures/topview.png" in embedded
        if render.pictures_available()[0]:
            assert f"{e.scenario}/figures/sequence.png" in embedded
        assert (tmp_path / e.scenario / "summary.json").is_file()


def test_a_walk_like_the_papers_agrees_on_every_row() -> None:
    board = {"board_tip_count": 2, "board_angle_min_deg": -5.0, "board_angle_max_deg": 5.0, "lateral_drift": 0.02}
    rows = compare({"level": level_like(), "rocker-across": level_like(**board), "rocker-along": level_like(),
                    "rocker-along-static": level_like(steps_completed=2, max_terrain_height_reached=0.01)})
    assert [r.verdict for r in rows] == ["agrees"] * len(rows)
    assert {r.quantity for r in rows} == set(ROWS)


def test_where_ours_differs_the_row_says_so_in_a_sentence() -> None:
    rows = compare({"level": level_like(com_error_max=0.05, corner_force_error_rms=40.0),
                    "rocker-across": level_like(fell=True, fall_time=12.3, steps_completed=4, board_tip_count=1,
                                                board_angle_min_deg=-5.0, board_angle_max_deg=5.2),
                    "rocker-along": level_like(),
                    "rocker-along-static": level_like(max_terrain_height_reached=0.08)})
    by = {(r.quantity, r.experiment): r for r in rows}
    assert by["CoM steady-state error", "III-A"].verdict == "differs"
    assert "5.00 cm" in by["CoM steady-state error", "III-A"].remark
    assert by["Fall or not", "III-B"].verdict == "differs" and "fell at t = 12.3 s" in by["Fall or not", "III-B"].remark
    assert by["Board rocked", "III-B"].verdict == "differs" and "tipped limit to limit once" in by["Board rocked", "III-B"].remark
    assert by["Static gait climbs along the axis", "III-C, static gait"].verdict == "differs"
    assert by["Corner force tracking", "III-A (simulation)"].verdict == "differs"
    assert all(r.remark.endswith(".") for r in rows if r.verdict == "differs")


def test_an_experiment_that_did_not_run_is_n_a() -> None:
    rows = compare({"level": level_like()})
    assert {r.verdict for r in rows if r.experiment.startswith(("III-B", "III-C"))} == {"n/a"}


def test_a_run_that_raises_exits_1_and_still_writes_the_report(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    def broken(scenario: Any, *, progress: Any = None) -> None:
        raise RuntimeError("solver exploded")

    monkeypatch.setattr(compliant_walk.sim.closed_loop, "simulate", broken)
    assert reproduce(tmp_path, quick=True, experiments=EXPERIMENTS[:1]) == 1
    assert "[1/1] level ... done in 0 s, FAILED: RuntimeError: solver exploded" in capsys.readouterr().err
    report = (tmp_path / "report.md").read_text()
    assert "**The run failed:** RuntimeError: solver exploded" in report
    assert "| Fall or not | III-A | no fall | not run | n/a |" in report


def test_an_out_path_that_is_a_file_exits_2_and_runs_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    taken = tmp_path / "taken"
    taken.write_text("not a directory")
    assert main(["reproduce", "--quick", "--out", str(taken)]) == 2
    assert "not a directory" in capsys.readouterr().err and taken.read_text() == "not a directory"
