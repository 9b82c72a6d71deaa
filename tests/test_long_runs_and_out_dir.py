"""A long plan and an unwritable ``--out``: the checks that come before a run, and a log that
grows with what ran.

The command-line tests use the stand-in simulator of test_cli.py (``fake_simulate``); the
log tests run the real closed loop for a few seconds of simulated time.
"""

from __future__ import annotations

import dataclasses
import os
import tracemalloc
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from compliant_walk.cli import main
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim import closed_loop
from compliant_walk.sim.loop_log import BLOCK_ROWS
from compliant_walk.sim.run_length import LONG_RUN_S, log_size_mb, run_duration_s
from compliant_walk.sim.run_log import ROW_FIELDS, RunLog
from test_cli import fake_simulate  # noqa: F401  (a fixture)

TIMING = ("controller_time_us", "controller_block_us", "physics_step_us")


def test_an_out_under_a_regular_file_is_bad_input_before_the_simulation(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], fake_simulate: dict[str, Any]) -> None:  # noqa: F811
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    for out in (blocker / "run", blocker / "deeper" / "run"):
        assert main(["run", "level", "--steps", "1", "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert err.startswith("compliant-walk: error: --out ") and "cannot write there" in err
        assert len(err.strip().splitlines()) == 1
    assert main(["reproduce", "--quick", "--out", str(blocker / "rep")]) == 2
    assert "cannot write there" in capsys.readouterr().err
    assert fake_simulate["calls"] == [] and blocker.read_text() == "not a directory"


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root writes into read-only directories")
def test_an_out_in_a_read_only_directory_is_bad_input_before_the_simulation(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], fake_simulate: dict[str, Any]) -> None:  # noqa: F811
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        assert main(["run", "level", "--out", str(locked / "run")]) == 2
        assert main(["run", "level", "--out", str(locked)]) == 2  # exists, but no file can be made in it
    finally:
        locked.chmod(0o700)
    assert "cannot write there" in capsys.readouterr().err and fake_simulate["calls"] == []


def test_a_plan_over_an_hour_warns_with_memory_and_time(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], fake_simulate: dict[str, Any]) -> None:  # noqa: F811
    scenario = load_scenario("level").with_steps(10000)
    duration = run_duration_s(scenario)
    assert duration > LONG_RUN_S
    assert main(["run", "level", "--steps", "10000", "--out", str(tmp_path / "out")]) == 0
    warning = [line for line in capsys.readouterr().err.splitlines() if "warning" in line]
    assert len(warning) == 1 and f"{duration:.0f} s" in warning[0] and f"{log_size_mb(scenario):.0f} MB" in warning[0]
    assert 9000 < log_size_mb(scenario) < 12000  # about 600 bytes a row, 17.5 million rows
    assert main(["run", "level", "--steps", "10", "--out", str(tmp_path / "short")]) == 0
    assert "warning" not in capsys.readouterr().err


def test_a_plan_longer_than_a_run_may_last_is_bad_input(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], fake_simulate: dict[str, Any]) -> None:  # noqa: F811
    slow = tmp_path / "slow.toml"
    slow.write_text("[gait]\nsteps = 10000\ndouble_support = 3.0\nsingle_support = 2.0\n")
    out = tmp_path / "out"
    assert main(["run", str(slow), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "'gait.steps'" in err and "36000 s" in err and "at most 7199 steps" in err
    long = tmp_path / "long.toml"
    long.write_text("[sim]\nduration = 40000.0\n")
    assert main(["run", str(long), "--out", str(out)]) == 2
    assert "'sim.duration'" in capsys.readouterr().err
    assert not out.exists() and fake_simulate["calls"] == []


def test_the_log_grows_in_chunks_and_keeps_the_rows_bit_for_bit(monkeypatch: pytest.MonkeyPatch) -> None:
    """A 3 s stand logged in chunks of 700 rows (each holding one 500-row block) equals the
    run logged in one chunk, in every row of every field."""
    base = load_scenario("stand")
    scenario = dataclasses.replace(base, sim=dataclasses.replace(base.sim, duration=3.0))
    whole = closed_loop.simulate(scenario)
    monkeypatch.setattr(closed_loop, "CHUNK_ROWS", 700)
    chunked = closed_loop.simulate(scenario)
    assert len(whole.log["time"]) == 1500 == len(chunked.log["time"])
    assert set(whole.log) == set(chunked.log)
    for key, value in whole.log.items():
        assert chunked.log[key].dtype == value.dtype and chunked.log[key].shape == value.shape, key
        if key not in TIMING:
            assert chunked.log[key].tobytes() == value.tobytes(), key


def test_a_log_allocates_as_rows_arrive() -> None:
    log = RunLog(1000)
    assert log.allocated_rows == 0
    for rows in range(0, 5000, BLOCK_ROWS):
        log.window(BLOCK_ROWS)
        log.rows = rows + BLOCK_ROWS
        assert log.allocated_rows <= log.rows + 1000
    assert all(len(v) == 5000 for k, v in log.arrays().items() if k in ROW_FIELDS)


def test_a_10000_step_plan_allocates_only_what_ran() -> None:
    """The 35,000 s plan, cut after 200 cycles: the run's numpy allocations peak below 100 MB
    (the whole log would be about 10 GB)."""
    scenario = load_scenario("level").with_steps(10000)
    cut_at, peak = 200, []

    def instrument(controller):
        tracemalloc.start()
        step, calls = controller.step, []

        def counted(reading):
            if len(calls) == cut_at:
                peak.append(tracemalloc.get_traced_memory()[1])
                tracemalloc.stop()
                raise KeyboardInterrupt
            calls.append(1)
            return step(reading)
        controller.step = counted

    result = closed_loop.simulate(scenario, on_controller=instrument)
    assert result.interrupted and len(result.log["time"]) == cut_at
    assert peak and peak[0] < 100e6, f"{peak[0] / 1e6:.0f} MB"
    assert np.all(np.diff(result.log["time"]) > 0)
