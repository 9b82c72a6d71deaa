"""``compliant-walk sweep``: the sweep file's validation, the plan, results.csv, --resume,
sweep.md, and small real sweeps on the local process pool and on a local Ray instance."""

from __future__ import annotations

import csv
import os
from pathlib import Path

import pytest

from compliant_walk.cli import main
from compliant_walk.errors import ConfigError
from compliant_walk.experiments.sweep.config import load_sweep
from compliant_walk.experiments.sweep.plan import plan_runs
from compliant_walk.experiments.sweep.report import wilson_interval
from compliant_walk.experiments.sweep.runner import execute
from compliant_walk.experiments.sweep.worker import run_one

SMALL = """scenario = "stand"
runs = {runs}
seed = 3
[vary]
"sim.duration" = {{ grid = [0.3] }}
"plant.mass_scale" = {{ uniform = [0.95, 1.05] }}
"""


def write(tmp_path: Path, text: str, name: str = "sweep.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def rows_of(out: Path) -> list[dict[str, str]]:
    with (out / "results.csv").open(newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.mark.parametrize("vary, key", [
    ('"plant.mass_scal" = { uniform = [0.9, 1.1] }', "plant.mass_scal"),
    ('"plant.mass_scale" = { uniform = [0.9, 2.5] }', "plant.mass_scale"),
    ('"gait.step_length" = { grid = [0.1, 0.9] }', "gait.step_length"),
    ('"plant.friction" = { choice = [0.5, -1.0] }', "plant.friction"),
    ('"plant.joint_noise" = { normal = [-0.1, 0.01] }', "plant.joint_noise"),
    ('"plant.com_offset[3]" = { uniform = [0.0, 0.01] }', "plant.com_offset[3]"),
    ('"plant.friction" = { triangle = [0.5, 1.0] }', "plant.friction"),
])
def test_a_bad_key_or_value_is_exit_2_naming_the_file_and_key_and_nothing_runs(tmp_path, capsys, vary, key):
    sweep = write(tmp_path, f'scenario = "level"\nruns = 2\n[vary]\n{vary}\n')
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert str(sweep) in err and f"'{key}'" in err
    assert not out.exists()


def test_unknown_top_level_key_and_unknown_scenario(tmp_path):
    with pytest.raises(ConfigError, match="'run'"):
        load_sweep(write(tmp_path, 'scenario = "level"\nrun = 2\n'))
    with pytest.raises(ConfigError, match="'scenario'"):
        load_sweep(write(tmp_path, 'scenario = "no-such-walk"\n'))


def test_grid_points_times_runs_draws_and_normal_draws_clipped_to_the_range(tmp_path):
    config = load_sweep(write(tmp_path, """scenario = "level"
runs = 4
[vary]
"gait.step_length" = { grid = [0.1, 0.2, 0.3] }
"plant.joint_noise" = { normal = [0.0, 0.01] }
"plant.friction" = { choice = [0.5, 1.0] }
"""))
    runs = plan_runs(config)
    assert len(runs) == 12
    assert [r.params["gait.step_length"] for r in runs[:5]] == [0.1] * 4 + [0.2]
    assert all(0.0 <= r.params["plant.joint_noise"] <= 0.05 for r in runs)  # the key's range
    assert any(r.params["plant.joint_noise"] == 0.0 for r in runs)  # negative draws were clipped
    assert {r.params["plant.friction"] for r in runs} <= {0.5, 1.0}
    assert len({r.seed for r in runs}) == 12
    assert plan_runs(config) == runs  # the same file plans the same runs (what --resume relies on)
    grid_only = load_sweep(write(tmp_path, 'scenario = "level"\nruns = 5\n[vary]\n"gait.steps" = { grid = [1, 2] }\n'))
    assert len(plan_runs(grid_only)) == 2


def test_a_key_whose_name_has_digits_is_swept(tmp_path):
    """`dcm_ki_per_s2` and the like (units with digits) are keys like any other."""
    config = load_sweep(write(tmp_path, 'scenario = "dynamic"\nruns = 1\n[vary]\n'
                                        '"controller.dcm_ki_per_s2" = { grid = [4.5, 6.0] }\n'))
    assert [r.params["controller.dcm_ki_per_s2"] for r in plan_runs(config)] == [4.5, 6.0]


def test_wilson_interval():
    lo, hi = wilson_interval(95, 100)
    assert lo == pytest.approx(0.8883, abs=1e-3) and hi == pytest.approx(0.9785, abs=1e-3)
    assert wilson_interval(0, 0) == (0.0, 1.0)
    assert wilson_interval(10, 10)[1] == pytest.approx(1.0)


def test_a_run_that_raises_is_a_row_with_its_error():
    row = run_one((7, {"x": 1}, 5, "bad.toml", {"gait": {"steps": -3}}))
    assert row["run"] == 7 and row["success"] is False
    assert "ConfigError" in row["error"]


@pytest.fixture(scope="module")
def pool_sweep(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("sweep")
    sweep = write(tmp, SMALL.format(runs=3))
    out = tmp / "out"
    assert main(["sweep", str(sweep), "--out", str(out), "--workers", "2"]) == 0
    return sweep, out


def test_process_pool_sweep_writes_a_row_per_run_and_the_report(pool_sweep):
    _, out = pool_sweep
    rows = rows_of(out)
    assert sorted(int(r["run"]) for r in rows) == [0, 1, 2]
    assert all(r["success"] == "True" and r["fell"] == "False" and r["error"] == "" for r in rows)
    assert all(0.95 <= float(r["plant.mass_scale"]) <= 1.05 for r in rows)
    assert all(float(r["sim_time"]) == pytest.approx(0.3, abs=0.01) for r in rows)
    assert {"controller_time_us.median", "com_error_rms", "seed"} <= set(rows[0])
    report = (out / "sweep.md").read_text()
    assert "Success: 3/3" in report and "Wilson" in report
    assert (out / "success_plant.mass_scale.png").stat().st_size > 1000


def test_resume_skips_finished_runs_and_a_second_sweep_needs_resume(pool_sweep, tmp_path, capsys):
    sweep, first = pool_sweep
    out = tmp_path / "out"
    out.mkdir()
    lines = (first / "results.csv").read_text().splitlines(keepends=True)
    (out / "results.csv").write_text("".join(lines[:2]) + lines[2][:20])  # run 2 lost, one row cut off by a kill
    (out / "sweep.toml").write_text(sweep.read_text())
    assert main(["sweep", str(sweep), "--out", str(out)]) == 2
    assert "--resume" in capsys.readouterr().err
    outcome = execute(load_sweep(sweep), out, workers=1, resume=True, show_progress=False)
    assert (outcome.skipped, outcome.ran, outcome.exit_code) == (1, 2, 0)
    rows = rows_of(out)
    assert sorted(int(r["run"]) for r in rows) == [0, 1, 2]
    assert [r["seed"] for r in sorted(rows, key=lambda r: int(r["run"]))] == \
        [r["seed"] for r in sorted(rows_of(first), key=lambda r: int(r["run"]))]
    other = write(tmp_path, SMALL.format(runs=4), "other.toml")
    with pytest.raises(ConfigError, match="different sweep"):
        execute(load_sweep(other), out, resume=True)


def test_sweep_on_a_local_ray_instance(tmp_path):
    pytest.importorskip("ray")
    sweep = write(tmp_path, SMALL.format(runs=2))
    out = tmp_path / "out"
    outcome = execute(load_sweep(sweep), out, workers=1, use_ray=True, show_progress=False)
    assert outcome.exit_code == 0 and outcome.ran == 2
    rows = rows_of(out)
    assert sorted(int(r["run"]) for r in rows) == [0, 1]
    assert all(r["success"] == "True" for r in rows)
    import ray

    assert not ray.is_initialized()  # the sweep shut down the Ray it started


def test_sweep_joins_a_running_ray_cluster_by_its_address(tmp_path):
    """`ray start --head --block` in its own process group (so that only this cluster is
    stopped afterwards), then `sweep --ray HOST:PORT` runs on it."""
    import shutil
    import signal
    import socket
    import subprocess
    import sys
    import tempfile
    import time

    pytest.importorskip("ray")
    ray_cli = shutil.which("ray") or str(Path(sys.executable).with_name("ray"))
    with socket.socket() as s:  # a free port
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    temp = tempfile.mkdtemp(prefix="cw-ray-")  # short: Ray's socket paths must fit 107 characters
    env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0"}
    head = subprocess.Popen([ray_cli, "start", "--head", "--block", f"--port={port}", "--num-cpus=1",
                             "--include-dashboard=false", f"--temp-dir={temp}"], env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                assert head.poll() is None, "ray start --head exited"
                time.sleep(0.5)
        sweep = write(tmp_path, SMALL.format(runs=2))
        out = tmp_path / "out"
        assert main(["sweep", str(sweep), f"--ray=127.0.0.1:{port}", "--out", str(out)]) == 0
        rows = rows_of(out)
        assert sorted(int(r["run"]) for r in rows) == [0, 1] and all(r["success"] == "True" for r in rows)
    finally:
        os.killpg(head.pid, signal.SIGKILL)  # the cluster's processes share the group (SIGTERM's stop takes 30 s)
        head.wait(timeout=60)
        shutil.rmtree(temp, ignore_errors=True)


def test_a_ray_address_where_nothing_answers_is_a_clear_error_before_anything_is_written(tmp_path, capsys):
    pytest.importorskip("ray")
    import socket

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    sweep = write(tmp_path, SMALL.format(runs=2))
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), f"--ray=127.0.0.1:{port}", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"no Ray cluster answers at 127.0.0.1:{port}" in err and "ray start --head" in err
    assert main(["sweep", str(sweep), "--ray=nonsense", "--out", str(out)]) == 2
    assert "is not HOST:PORT" in capsys.readouterr().err
    assert not out.exists()


def test_ctrl_c_exits_130_keeping_the_finished_rows_and_resume_completes(tmp_path):
    """SIGINT to the whole process group, as a terminal's Ctrl-C: the workers ignore it, the
    parent stops them, keeps the rows of finished runs and exits 130."""
    import os
    import signal
    import subprocess
    import sys
    import time

    sweep = write(tmp_path, SMALL.format(runs=30))
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1] / "src")}
    cmd = [sys.executable, "-m", "compliant_walk", "sweep", str(sweep), "--out", str(out), "--workers", "2"]
    proc = subprocess.Popen(cmd, env=env, start_new_session=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if (out / "results.csv").exists() and len((out / "results.csv").read_text().splitlines()) >= 3:
            break
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "--resume" in err
    kept = rows_of(out)
    assert 2 <= len(kept) < 30 and all(r["success"] == "True" for r in kept)
    assert "interrupted" in (out / "sweep.md").read_text()
