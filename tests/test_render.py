"""Pictures of a run: the picture sequence, the video, and runs that go on without OpenGL."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from compliant_walk.cli import main
from compliant_walk.outputs import render
from compliant_walk.outputs.run_files import write_run
from compliant_walk.scenarios import load_scenario
from compliant_walk.sim.closed_loop import RunResult, simulate

available, why_not = render.pictures_available()
needs_pictures = pytest.mark.skipif(not available, reason=f"pictures unavailable here: {why_not}")


@pytest.fixture(scope="module")
def one_step() -> RunResult:
    """A real level walk of 1 step (about 6.5 s simulated)."""
    result = simulate(load_scenario("level").with_steps(1))
    assert result.error is None and not result.fell
    return result


def first_seconds(log: dict[str, np.ndarray], seconds: float) -> dict[str, np.ndarray]:
    """The rows of ``log`` up to ``seconds`` of simulated time (per-run metadata dropped)."""
    n = int(np.searchsorted(log["time"], seconds, side="right"))
    rows = log["time"].shape[0]
    return {k: v[:n] for k, v in log.items() if np.ndim(v) > 0 and v.shape[0] == rows}


def test_pictures_available_answers_yes_or_no_with_a_reason_and_is_cached() -> None:
    ok, why = render.pictures_available()
    assert isinstance(ok, bool) and isinstance(why, str)
    assert ok or "OpenGL" in why
    assert render.pictures_available() is render.pictures_available()
    assert os.environ.get("MUJOCO_GL")  # set (to egl) unless the environment chose a backend


def test_frame_times_are_every_2_s_and_stretched_beyond_40_frames() -> None:
    times, interval = render.sequence_times(6.45)
    assert interval == 2.0 and times.tolist() == [0.0, 2.0, 4.0, 6.0]
    times, interval = render.sequence_times(37.5)  # a 10-step walk: every 2 s, in two rows
    assert interval == 2.0 and len(times) == 19 and times[-1] == 36.0
    assert render.sequence_size(19, 160, 240) == (10 * 160 + 9 * render.SEQUENCE_GAP_PX,
                                                   2 * 240 + render.SEQUENCE_GAP_PX + render.SEQUENCE_TITLE_PX)
    assert len(render.sequence_times(3600.0)[0]) <= render.SEQUENCE_MAX_FRAMES
    assert render.video_frame_count(2.0, 30) == 61


@needs_pictures
def test_a_sequence_of_a_one_step_walk_is_one_png_of_four_lit_frames(one_step: RunResult, tmp_path: Path) -> None:
    path = render.render_sequence(one_step.scenario, one_step.log, tmp_path / "seq.png", width=160, height=240)
    with Image.open(path) as image:
        assert image.size == render.sequence_size(4, 160, 240)  # t = 0, 2, 4, 6 s of a 6.45 s run
        pixels = np.asarray(image.convert("RGB"))
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 100  # shaded 3-D scene, not a blank canvas
    trunk_blue = (pixels[..., 2].astype(int) - pixels[..., 0]) > 60  # the robot's blue-violet trunk
    frames = np.split(trunk_blue[render.SEQUENCE_TITLE_PX:, :], np.arange(1, 4) * (160 + render.SEQUENCE_GAP_PX), axis=1)
    assert all(f.sum() > 200 for f in frames), "every frame shows the trunk"


@needs_pictures
def test_run_with_video_writes_sequence_and_a_30_fps_mp4_that_reads_back(tmp_path: Path) -> None:
    pytest.importorskip("imageio_ffmpeg")
    import imageio_ffmpeg

    out = tmp_path / "out"
    assert main(["run", "level", "--steps", "1", "--video", "--out", str(out)]) == 0
    assert (out / "figures" / "sequence.png").is_file()
    video = out / "video.mp4"
    assert video.stat().st_size > 10_000
    frames = imageio_ffmpeg.read_frames(str(video))
    meta = next(frames)
    assert meta["size"] == (640, 480) and meta["fps"] == pytest.approx(30.0, abs=1e-6)
    count = sum(1 for _ in frames)
    duration = json.loads((out / "summary.json").read_text())["sim_time"]
    assert abs(count - 30 * duration) <= 2, f"{count} frames for {duration:.2f} s at 30 fps"
    assert not list(out.glob(".*part*"))  # the unfinished file was renamed, nothing left behind


@needs_pictures
def test_a_short_video_has_one_frame_per_thirtieth_of_a_second_within_2_frames(
        one_step: RunResult, tmp_path: Path) -> None:
    pytest.importorskip("imageio_ffmpeg")
    import imageio_ffmpeg

    path = render.render_video(one_step.scenario, first_seconds(one_step.log, 2.0), tmp_path / "v.mp4",
                               width=321, height=240)  # odd width: rounded down to 320 for H.264
    frames = imageio_ffmpeg.read_frames(str(path))
    assert next(frames)["size"] == (320, 240)
    assert abs(sum(1 for _ in frames) - 60) <= 2


def test_without_opengl_a_run_writes_its_outputs_and_says_in_one_line_that_pictures_were_skipped(
        one_step: RunResult, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(render, "pictures_available", lambda: (False, "no OpenGL"))
    out = write_run(one_step, tmp_path / "run", video=True)
    assert (out / "summary.json").is_file() and (out / "log.npz").is_file()
    assert (out / "figures" / "com.png").is_file()
    assert not (out / "figures" / "sequence.png").exists() and not (out / "video.mp4").exists()
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "skipped" in err and "no OpenGL" in err


def test_a_rendering_failure_is_one_warning_line_and_loses_nothing(
        one_step: RunResult, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    def broken(*args: Any, **kwargs: Any) -> None:
        raise RuntimeError("GL context lost\nmore detail")

    monkeypatch.setattr(render, "pictures_available", lambda: (True, ""))
    monkeypatch.setattr(render, "render_sequence", broken)
    out = write_run(one_step, tmp_path / "run")
    assert (out / "summary.json").is_file() and (out / "figures" / "topview.png").is_file()
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "sequence.png not written" in err and "GL context lost" in err


def test_without_imageio_ffmpeg_the_video_error_names_the_extra_to_install(
        one_step: RunResult, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import now raises ImportError
    with pytest.raises(render.PicturesUnavailable, match=r"pip install 'compliant-walk\[video\]'"):
        render.render_video(one_step.scenario, one_step.log, tmp_path / "v.mp4")
    assert not (tmp_path / "v.mp4").exists()


def test_a_log_without_poses_renders_nothing_and_says_nothing() -> None:
    assert not render.has_poses({"time": np.arange(3) * 0.002})
    assert not render.has_poses({k: np.zeros((0, 3)) for k in render.POSE_KEYS})
    assert render.has_poses({k: np.zeros((1, 3)) for k in render.POSE_KEYS})
