"""``compliant-walk reproduce``: the paper's experiments, their report and its paper-vs-ours table."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import compliant_walk.sim.closed_loop
from compliant_walk.cli import main
from compliant_walk.experiments.report import compare
from compliant_walk.experiments.reproduce import EXPERIMENTS, reproduce
from compliant_walk.outputs import render

TIMED = "rocker-along-static-time"  # the static walk along the board with the paper's touchdown timing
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
    """The files and table of a quick run; then, from the same run's logs (true values, not the
    report's numbers), the physics behind each row it reports (:func:`assert_quick_physics`)."""
    assert main(["reproduce", "--quick", "--out", str(tmp_path)]) == 0
    err = capsys.readouterr().err
    for k, e in enumerate(EXPERIMENTS, start=1):
        end = r"fell at t = [\d.]+ s" if e.scenario == TIMED else "no fall"
        assert re.search(rf"\[{k}/{len(EXPERIMENTS)}\] {e.scenario} \.\.\. done in \d+ s, {end}\n", err), err
    report = (tmp_path / "report.md").read_text()
    assert "Reduced run" in report and "3 to 6 steps" in report
    for row in ROWS:
        assert f"| {row} |" in report, row
    embedded = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", report)
    assert all((tmp_path / p).is_file() for p in embedded), [p for p in embedded if not (tmp_path / p).is_file()]
    for e in EXPERIMENTS:
        assert f"{e.scenario}/figures/com.png" in embedded and f"{e.scenario}/figures/topview.png" in embedded
        if render.pictures_available()[0]:
            assert f"{e.scenario}/figures/sequence.png" in embedded
        assert (tmp_path / e.scenario / "summary.json").is_file()
    assert_quick_physics(tmp_path, report)


def loaded_sole_height(log) -> float:
    """m: the highest mean true height of the sole corners carrying >= 20 N, over the run."""
    z, force = log["corner_pos_world"][:, :, 2], log["corner_force_true"]
    loaded = force >= 20.0
    count = loaded.sum(axis=1)
    return float(np.max(np.where(loaded, z, 0.0).sum(axis=1)[count > 0] / count[count > 0]))


def assert_quick_physics(out: Path, report: str) -> None:
    """Each row's claim, checked on the quick run's logs.

    * every run but the timed one: no fall, every planned step taken (3, and 6 for III-B);
    * III-A: the largest horizontal distance of the estimated from the desired CoM <= 3 cm
      (the paper's hardware error, the report's rule);
    * III-B: the board tips limit to limit at least once: its angle is within 0.5 deg of
      one stop (-5 deg) and later within 0.5 deg of the other (+5 deg);
    * III-C, both gaits: the robot climbs the board (axis 7 cm high): the loaded sole
      corners (>= 20 N) stand >= 4 cm high on average at some time, and the true CoM rises
      >= 4 cm above its start;
    * the static gait with the paper's touchdown timing (``touchdown = "time"``) does not
      climb: its loaded soles never stand 4 cm high, and it falls (the paper's failure);
    * the report's rows say so: III-A's CoM row and the no-fall rows agree, the static
      gait's rows say it climbed (where the paper's failed to), and the timed run's row that
      it did not, agreeing with the paper.
    """
    logs = {e.scenario: np.load(out / e.scenario / "log.npz") for e in EXPERIMENTS}
    timed = json.loads((out / TIMED / "summary.json").read_text())
    assert timed["fell"] and loaded_sole_height(logs[TIMED]) < 0.04, timed
    for e in EXPERIMENTS:
        if e.scenario == TIMED:
            continue
        summary = json.loads((out / e.scenario / "summary.json").read_text())
        assert not summary["fell"], f"{e.scenario} fell at t = {summary['fall_time']} s"
        assert summary["steps_completed"] == e.quick_steps, f"{e.scenario}: {summary['steps_completed']} steps"
    level = logs["level"]
    error = np.linalg.norm((level["com_desired"] - level["com_estimated"])[:, :2], axis=1).max()
    assert error <= 0.03, f"III-A: CoM error reached {error * 100:.2f} cm (limit 3 cm)"
    angle = logs["rocker-across"]["board_angle_deg"]
    low, high = np.flatnonzero(angle <= -4.5), np.flatnonzero(angle >= 4.5)
    assert low.size and high.size and (high.max() > low.min() or low.max() > high.min()), (
        f"III-B: the board did not tip limit to limit (it spanned {angle.min():.2f} to {angle.max():.2f} deg)")
    for name in ("rocker-along", "rocker-along-static"):
        log = logs[name]
        height = loaded_sole_height(log)
        rise = log["com_true_world"][:, 2].max() - log["com_true_world"][0, 2]
        assert height >= 0.04, f"{name}: the loaded soles stood at most {height * 100:.2f} cm high (need >= 4 cm)"
        assert rise >= 0.04, f"{name}: the true CoM rose only {rise * 100:.2f} cm (need >= 4 cm)"
    assert "| CoM steady-state error | III-A | 3 cm (hardware) | RMS" in report
    assert re.search(r"\| CoM steady-state error \| III-A \|[^\n]*\| agrees \|", report)
    for section in ("III-A", "III-B", "III-C"):
        assert re.search(rf"\| Fall or not \| {section} \| no fall \| no fall, \d+/\d+ steps \| agrees \|", report), section
    assert re.search(r"\| Static gait climbs along the axis \| III-C, static gait \| no \| yes: stood [\d.]+ cm high", report)
    assert re.search(r"\| Static gait climbs along the axis \| III-C, static gait, touchdown by time \| no \| "
                     r"no: highest ground stood on [\d.]+ cm, fell at t = [\d.]+ s \| agrees \|", report)
    assert "that timing is what differs" in report


def test_a_walk_like_the_papers_agrees_on_every_row() -> None:
    board = {"board_tip_count": 2, "board_angle_min_deg": -5.0, "board_angle_max_deg": 5.0, "lateral_drift": 0.02}
    rows = compare({"level": level_like(), "rocker-across": level_like(**board), "rocker-along": level_like(),
                    "rocker-along-static": level_like(steps_completed=2, max_terrain_height_reached=0.01),
                    TIMED: level_like(fell=True, fall_time=8.0, max_terrain_height_reached=0.0)})
    assert [r.verdict for r in rows] == ["agrees"] * len(rows)
    assert {r.quantity for r in rows} == set(ROWS)


def test_where_ours_differs_the_row_says_so_in_a_sentence() -> None:
    rows = compare({"level": level_like(com_error_max=0.05, corner_force_error_rms=40.0),
                    "rocker-across": level_like(fell=True, fall_time=12.3, steps_completed=4, board_tip_count=1,
                                                board_angle_min_deg=-5.0, board_angle_max_deg=5.2),
                    "rocker-along": level_like(),
                    "rocker-along-static": level_like(max_terrain_height_reached=0.08),
                    TIMED: level_like(max_terrain_height_reached=0.08)})
    by = {(r.quantity, r.experiment): r for r in rows}
    assert by["CoM steady-state error", "III-A"].verdict == "differs"
    assert "5.00 cm" in by["CoM steady-state error", "III-A"].remark
    assert by["Fall or not", "III-B"].verdict == "differs" and "fell at t = 12.3 s" in by["Fall or not", "III-B"].remark
    assert by["Board rocked", "III-B"].verdict == "differs" and "tipped limit to limit once" in by["Board rocked", "III-B"].remark
    assert by["Static gait climbs along the axis", "III-C, static gait"].verdict == "differs"
    assert "not what differs" in by["Static gait climbs along the axis", "III-C, static gait"].remark
    assert by["Static gait climbs along the axis", "III-C, static gait, touchdown by time"].verdict == "differs"
    assert by["Corner force tracking", "III-A (simulation)"].verdict == "differs"
    assert all(r.remark.endswith(".") for r in rows if r.verdict == "differs")


@pytest.mark.parametrize("drift_m, level_m, verdict", [
    (0.0116, 0.0014, "agrees"),   # the full run: 1.16 cm against level's 0.14 cm
    (0.0060, 0.0030, "differs"),  # more than 5 mm but only twice the level walk's
    (0.0040, 0.0, "differs"),     # under 5 mm
    (-0.0080, 0.0010, "agrees"),  # either way
])
def test_a_lateral_drift_counts_when_over_5_mm_and_3_times_the_level_walks(drift_m, level_m, verdict) -> None:
    rows = compare({"level": level_like(lateral_drift=level_m), "rocker-across": level_like(lateral_drift=drift_m)})
    (row,) = [r for r in rows if r.quantity == "Lateral drift"]
    assert row.verdict == verdict, row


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
