"""``compliant-walk view``: the marks it draws, the perturbation reaching the plant on every
physics step, bad input and no display (exit 2, nothing written), and the viewer itself
under Xvfb (a virtual X display) for a second or two: paced, dragged, outputs written.

The Xvfb tests skip where Xvfb is not installed (Debian: ``apt-get install xvfb``; ``.ci/run``
installs it where apt-get works).
"""

from __future__ import annotations

import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import mujoco
import numpy as np
import pytest

from compliant_walk.cli import main
from compliant_walk.controller.interface.diagnostics import Diagnostics
from compliant_walk.viewer.marks import draw_marks, marks_of

TESTS = Path(__file__).resolve().parent
SRC = TESTS.parent / "src"
XVFB = shutil.which("Xvfb")
needs_xvfb = pytest.mark.skipif(XVFB is None, reason="Xvfb is not installed (Debian: apt-get install xvfb)")


def _foot(x: float, y: float) -> np.ndarray:
    return np.array([[x + dx, y + dy, 0.0] for dx in (-0.1, 0.15) for dy in (-0.05, 0.05)])


def test_marks_put_the_references_on_the_supporting_soles_as_the_log_does() -> None:
    corners_world = np.vstack([_foot(1.0, 0.15), _foot(1.2, -0.15)])
    supporting = np.array([True] * 4 + [False] * 4)
    # the controller's frame G is offset from the world by (5, 5, 5): only differences to the
    # support's origin carry over
    corners_g = corners_world + 5.0
    diag = Diagnostics(corners_g=corners_g, supporting_corners=supporting,
                       com_desired_g=corners_g[:4].mean(axis=0) + [0.02, -0.03, 0.7],
                       com_estimated_g=corners_g[:4].mean(axis=0) + [0.0, 0.0, 0.7],
                       cop_from_com=np.array([0.01, 0.01, -0.7]))
    marks = marks_of(diag, corners_world, np.array([1.03, 0.16, 0.0]))
    origin = corners_world[:4].mean(axis=0)
    assert marks.polygon.shape == (4, 3)
    def rounded(points: np.ndarray) -> set[tuple[float, ...]]:
        return {tuple(np.round(p, 9)) for p in points}

    assert rounded(marks.polygon[:, :2]) == rounded(corners_world[:4, :2])
    np.testing.assert_allclose(marks.com_desired, origin + [0.02, -0.03, 0.7])
    np.testing.assert_allclose(marks.cop_desired[:2], origin[:2] + [0.01, 0.01])
    np.testing.assert_allclose(marks.cop_measured[:2], [1.03, 0.16])
    scene_model = mujoco.MjModel.from_xml_string("<mujoco/>")
    scene = mujoco.MjvScene(scene_model, 50)
    draw_marks(scene, marks)
    # 4 edges, the CoM sphere, its line and ground ring, the two CoP discs
    assert scene.ngeom == 4 + 3 + 2
    draw_marks(scene, marks_of(diag, corners_world, np.full(3, np.nan)))  # no contact: no measured CoP
    assert scene.ngeom == 4 + 3 + 1


def test_a_disturbance_acts_on_every_physics_step_and_keeps_the_scenario_pushes() -> None:
    from compliant_walk.plant.plant import MujocoPlant, Push
    from compliant_walk.scenarios import load_scenario
    from compliant_walk.sim.closed_loop import plant_options

    scenario = load_scenario("stand")
    plant = MujocoPlant(plant_options(scenario), pushes=(Push(0.0, 1.0, (30.0, 0.0, 0.0)),))
    seen = []

    def disturbance(model: mujoco.MjModel, data: mujoco.MjData) -> None:
        seen.append(data.xfrc_applied[plant.trunk_id, :3].copy())  # the push is there already
        data.xfrc_applied[plant.trunk_id, 1] += 50.0

    plant.disturbance = disturbance
    substeps = scenario.sim.substeps
    for _ in range(3):
        plant.step(substeps)
    assert len(seen) == 3 * substeps
    np.testing.assert_allclose(seen, [[30.0, 0.0, 0.0]] * len(seen))  # zeroed, the push put back, every step


def test_view_without_a_display_says_so_in_one_line_and_writes_nothing(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    out = tmp_path / "out"
    if not sys.platform.startswith("linux"):
        pytest.skip("the display check is the X11/Wayland one")
    assert main(["view", "stand", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "display" in err[0] and "run stand --video" in err[0]
    assert not out.exists()


@pytest.mark.parametrize("args, names", [(["--speed", "0"], "--speed"), (["--speed", "50"], "--speed"),
                                         (["--duration", "-1"], "--duration"), (["--steps", "-2"], "--steps"),
                                         (["no-such-scenario"], "no-such-scenario")])
def test_view_rejects_bad_input_before_anything_runs(
        args: list[str], names: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert main(["view", *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert names in err and err.count("\n") == 1
    assert not out.exists()


@pytest.fixture(scope="module")
def display() -> str:
    """A virtual X display for this module's tests: Xvfb on the first free number from one
    drawn at random in [100, 900) (a number another program holds makes that Xvfb exit)."""
    if XVFB is None:
        pytest.skip("Xvfb is not installed (Debian: apt-get install xvfb)")
    first = random.randrange(100, 900)
    for number in range(first, first + 20):
        proc = subprocess.Popen([XVFB, f":{number}", "-screen", "0", "1280x800x24", "-nolisten", "tcp"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        socket = Path(f"/tmp/.X11-unix/X{number}")
        deadline = time.monotonic() + 20.0
        while proc.poll() is None and not socket.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        if proc.poll() is None and socket.exists():
            break
        proc.kill()
        proc.wait()
    else:
        pytest.skip("Xvfb did not start on any of 20 display numbers")
    yield f":{number}"
    proc.terminate()
    proc.wait(timeout=10)


def _env(display: str) -> dict[str, str]:
    return dict(os.environ, DISPLAY=display, MUJOCO_GL="glfw",
                PYTHONPATH=os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]))


@needs_xvfb
def test_view_runs_paced_under_xvfb_and_writes_the_outputs_when_it_closes(display: str, tmp_path: Path) -> None:
    out = tmp_path / "view"
    proc = subprocess.run([sys.executable, "-m", "compliant_walk", "view", "stand", "--speed", "0.5",
                           "--duration", "0.8", "--out", str(out)], capture_output=True, text=True,
                          env=_env(display), timeout=180)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert (out / "log.npz").exists() and (out / "figures").is_dir()
    assert summary["stopped_early"] is True and summary["fell"] is False
    assert summary["sim_time"] == pytest.approx(0.8, abs=0.003)
    # paced at half real time: 0.8 simulated seconds take at least 1.6 s of wall time
    assert summary["real_time_factor"] <= 0.5 * 1.03
    assert "--duration reached at t = 0.80 s" in proc.stderr


@needs_xvfb
def test_at_the_scenario_end_the_window_stays_until_closed_and_ctrl_c_writes_the_outputs(
        display: str, tmp_path: Path) -> None:
    out, short = tmp_path / "view", tmp_path / "short.toml"
    short.write_text('name = "short"\n[gait]\nsteps = 0\n[sim]\nduration = 0.5\n')
    proc = subprocess.Popen([sys.executable, "-m", "compliant_walk", "view", str(short), "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env(display))
    try:
        line = ""
        while "the run ended at t = 0.50 s; close the window" not in line:
            line = proc.stderr.readline()
            assert line, "the viewer exited before the scenario ended"
        time.sleep(0.5)
        assert proc.poll() is None  # still showing the last state
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["stopped_early"] is False and summary["fell"] is False


@needs_xvfb
def test_dragging_the_trunk_in_the_viewer_pushes_the_plant_on_every_physics_step(display: str) -> None:
    rows = {}
    for pull in ("0", "0.08"):
        proc = subprocess.run([sys.executable, str(TESTS / "view_drag.py"), pull], capture_output=True, text=True,
                              env=_env(display), timeout=180)
        assert proc.returncode == 0, proc.stderr
        rows[pull] = json.loads(proc.stdout.strip().splitlines()[-1])
    still, dragged = rows["0"], rows["0.08"]
    assert still["steps"] == 2 * still["cycles"] and still["forced"] == 0 and still["y_shift_m"] < 1e-6
    # 0.4 s of drag is 400 physics steps; the grab and the release reach the loop at the next
    # refresh (about 1/60 s of wall time apart), so each end may be late by up to a refresh or two
    refresh_steps = dragged["steps"] / dragged["refreshes"]
    assert abs(dragged["forced"] - 400) <= 2 * refresh_steps
    assert dragged["y_shift_m"] > 0.01
    assert still["refreshes"] > 20
