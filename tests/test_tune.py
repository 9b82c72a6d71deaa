"""``compliant-walk tune``: the score of a run, the search space and its bounds, a tiny real
tuning (2 gains, 2 generations of 2 on a 0.4 s stand) that is logged, scored and written
correctly, resumed where a run was lost and continued to a larger budget, and bad input
(exit 2, nothing written)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from compliant_walk.cli import main
from compliant_walk.controller.params.config import ControllerConfig
from compliant_walk.errors import ConfigError
from compliant_walk.experiments.tune.objective import Objective, run_cost
from compliant_walk.experiments.tune.space import DEFAULT_GAINS, parse_gains, tunable_names

pytest.importorskip("cma")

SRC = Path(__file__).resolve().parents[1] / "src"
WALK = {"fell": False, "steps_completed": 2, "steps_planned": 2, "error": None,
        "com_error_rms": 0.004, "torque_jump_max": 5.0, "foot_slip_max": 0.001}


def test_a_fall_costs_more_than_any_walk_and_each_metric_counts_over_its_scale() -> None:
    o = Objective()
    assert run_cost(WALK) == pytest.approx(0.004 / 0.01 + 5.0 / 10.0 + 0.001 / 0.005)
    worst_walk = run_cost({**WALK, "com_error_rms": 1.0, "torque_jump_max": 1e4, "foot_slip_max": None})
    assert worst_walk == pytest.approx(3 * o.term_cap)
    fell_late = run_cost({**WALK, "fell": True, "steps_completed": 1})
    fell_early = run_cost({**WALK, "fell": True, "steps_completed": 0})
    assert worst_walk < o.fall_cost <= fell_late < fell_early == pytest.approx(1.1 * o.fall_cost)
    assert run_cost({**WALK, "error": "RuntimeError: x"}) >= o.fall_cost
    assert run_cost({**WALK, "steps_completed": 1}) >= o.fall_cost  # a walk that stopped short is no walk


def test_gains_default_to_half_and_twice_their_value_and_map_to_the_unit_interval_and_back() -> None:
    gains = parse_gains([], [], ControllerConfig())
    assert [g.key for g in gains] == list(DEFAULT_GAINS)
    kp = gains[0]
    assert (kp.lo, kp.hi, kp.log) == (20.0, 80.0, True)
    assert kp.value(kp.unit(40.0)) == pytest.approx(40.0) and kp.value(0.5) == pytest.approx(40.0)
    swing, = parse_gains(["swing_kp[3]"], ["swing_kp[3]=0:300"], ControllerConfig())
    assert (swing.lo, swing.hi, swing.log) == (0.0, 300.0, False) and swing.value(0.5) == 150.0
    assert "swing_kd[4]" in tunable_names() and "com_profile" not in tunable_names()


@pytest.mark.parametrize("names, bounds, says", [
    (["com_kp"], [], "valid: com_height_m"),
    (["com_kp_xy"], ["com_kp_xy=10:500"], "valid range [0.0, 400.0]"),
    (["com_kp_xy"], ["com_kp_xy=50:20"], "LO < HI"),
    (["com_kp_xy"], ["com_kd_xy=1:2"], "add it to --gains"),
    (["com_kp_xy"], ["com_kp_xy=1-2"], "KEY=LO:HI"),
    (["com_kp_xy", "com_kp_xy"], [], "named twice"),
])
def test_bad_gains_and_bounds_name_the_option_and_what_is_valid(names, bounds, says) -> None:
    with pytest.raises(ConfigError, match=None) as err:
        parse_gains(names, bounds, ControllerConfig())
    assert says in str(err.value) and "--" in str(err.value)


@pytest.fixture(scope="module")
def short(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("tune") / "short.toml"
    path.write_text('name = "short"\n[gait]\nsteps = 0\n[sim]\nduration = 0.4\n')
    return path


def _rows(out: Path) -> list[dict]:
    return [json.loads(line) for line in (out / "evaluations.jsonl").read_text().splitlines()]


def test_a_tiny_tuning_is_logged_scored_written_resumed_and_continued(short: Path, tmp_path: Path,
                                                                     capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "tune"
    args = ["tune", str(short), "--gains", "com_kp_xy,com_kd_xy", "--popsize", "2", "--workers", "2", "--out", str(out)]
    assert main([*args, "--budget", "4"]) == 0
    rows = _rows(out)
    assert [r["eval"] for r in sorted(rows, key=lambda r: r["eval"])] == [0, 1, 2, 3, 4]
    for row in rows:  # the logged cost is the objective of the logged summary fields
        assert row["cost"] == pytest.approx(run_cost(row)) and row["walked"] is True
    before = next(r for r in rows if r["eval"] == 0)
    assert before["gains"] == {"com_kp_xy": 40.0, "com_kd_xy": 12.0}
    best = min(rows, key=lambda r: (r["cost"], r["eval"]))
    assert best["cost"] <= before["cost"]
    tuned = tomllib.loads((out / "tuned-short.toml").read_text())
    assert tuned["name"] == "short-tuned" and tuned["controller"] == best["gains"]
    report = (out / "tune.md").read_text()
    assert f"{before['cost']:.4g}" in report and f"{best['cost']:.4g}" in report
    assert (out / "tune.png").stat().st_size > 1000

    # a run lost from the last generation (as if interrupted): resume runs it alone, and gets it again
    lines = (out / "evaluations.jsonl").read_text().splitlines()
    lost = json.loads(lines[-1])
    (out / "evaluations.jsonl").write_text("\n".join(lines[:-1]) + "\n" + lines[-1][:25])  # and a cut-off line
    capsys.readouterr()
    assert main([*args, "--budget", "4", "--resume"]) == 0
    again = [r for r in _rows_lenient(out) if r["eval"] == lost["eval"]]
    assert len(again) == 1
    assert {k: v for k, v in again[0].items() if k != "wall_time_s"} == {k: v for k, v in lost.items() if k != "wall_time_s"}

    # a larger budget continues with a third generation
    assert main([*args, "--budget", "6", "--resume"]) == 0
    rows = _rows_lenient(out)
    assert sorted(r["eval"] for r in rows) == [0, 1, 2, 3, 4, 5, 6]
    assert {r["generation"] for r in rows if r["eval"] in (5, 6)} == {3}
    assert "generation 3/3" in capsys.readouterr().err


def _rows_lenient(out: Path) -> list[dict]:
    rows = []
    for line in (out / "evaluations.jsonl").read_text().splitlines():
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return rows


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_ctrl_c_keeps_every_finished_run_and_resume_finishes_the_tuning(short: Path, tmp_path: Path) -> None:
    out = tmp_path / "tune"
    args = ["tune", str(short), "--gains", "com_kp_xy,com_kd_xy", "--popsize", "2", "--workers", "1", "--out", str(out)]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.Popen([sys.executable, "-m", "compliant_walk", *args, "--budget", "20"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    try:
        line = ""
        while "generation 1/10" not in line:
            line = proc.stderr.readline()
            assert line, "tune ended before its first generation"
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert "--resume continues" in err
    kept = _rows_lenient(out)
    assert {0, 1, 2} <= {r["eval"] for r in kept}
    assert "Interrupted" in (out / "tune.md").read_text()
    assert main([*args, "--budget", "4", "--resume"]) == 0
    rows = _rows_lenient(out)
    assert sorted(r["eval"] for r in rows)[:5] == [0, 1, 2, 3, 4]
    assert all(any(r == k for r in rows) for k in kept)  # what was kept stays as it was


@pytest.mark.parametrize("extra, says", [
    (["--gains", "no_such_gain"], "not a tunable [controller] gain"),
    (["--bound", "com_kp_xy=0:1000"], "valid range"),
    (["--budget", "0"], "--budget"),
    (["--popsize", "1"], "--popsize"),
    (["--workers", "0"], "--workers"),
    (["--steps", "-1"], "gait.steps"),
    (["--resume"], "nothing to resume"),
])
def test_bad_input_is_one_clear_error_and_writes_nothing(extra: list[str], says: str, short: Path, tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert main(["tune", str(short), "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert says in err and err.count("\n") == 1
    assert not out.exists()


def test_an_unknown_scenario_and_a_changed_resume_are_bad_input(short: Path, tmp_path: Path,
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tune", "no-such-scenario", "--out", str(tmp_path / "a")]) == 2
    assert "no-such-scenario" in capsys.readouterr().err
    out = tmp_path / "b"
    out.mkdir()
    (out / "tune.json").write_text(json.dumps({"scenarios": [str(short)], "seed": 7}))
    assert main(["tune", str(short), "--out", str(out)]) == 2
    assert "--resume continues it" in capsys.readouterr().err
    assert main(["tune", str(short), "--out", str(out), "--resume"]) == 2
    assert "settings differ in: gains, popsize, seed, sigma;" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == ["tune.json"]
