"""Pictures of a run, re-posed offline from its log: a picture sequence and a video.

``render_sequence`` writes frames every 2 s side by side, as in the paper's Figs. 4, 11 and
14 (a side view, looking along +y, tracking the robot's x); ``render_video`` writes an
H.264 video at 30 fps from a camera that follows the true CoM in a 3/4 view.

The plant model (robot + terrain) is rebuilt from the scenario; each picture sets the
simulator state from one log row (base position and quaternion, joint angles, board tilt)
and renders it offscreen with MuJoCo's Renderer. On machines without a display, MuJoCo
needs ``MUJOCO_GL=egl`` (Mesa's CPU renderer works); this module sets it unless the
environment says otherwise, once mujoco is imported (see :func:`_use_gl_from_env`), so that
a machine without EGL can still import mujoco and simulate.
"""

from __future__ import annotations

import importlib
import math
import os
import sys
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from compliant_walk.outputs.render_scene import FOLLOW_VIEW, POSE_KEYS, SIDE_VIEW, Log, Poser, View, has_poses

__all__ = ["POSE_KEYS", "PicturesUnavailable", "has_poses", "pictures_available", "render_sequence", "render_video",
           "sequence_size", "sequence_times", "video_frame_count"]

SEQUENCE_MAX_FRAMES = 40
SEQUENCE_PER_ROW = 10
"""Most frames in a picture sequence; longer runs get a longer interval."""

SEQUENCE_GAP_PX = 4
"""White gap between two frames of a sequence [px]."""

SEQUENCE_TITLE_PX = 36
"""Height of the title band above the frames [px]."""

VIDEO_EXTRA_HINT = "pip install 'compliant-walk[video]'"

_availability: tuple[bool, str] | None = None


class PicturesUnavailable(RuntimeError):
    """Offscreen rendering or video encoding cannot work here; the message says why."""


def _use_gl_from_env() -> None:
    """Default ``MUJOCO_GL`` to ``egl`` and make MuJoCo's GL backend follow it.

    mujoco reads ``MUJOCO_GL`` once, when it is first imported, which in this package is
    long before any picture is taken; the module that picks the backend is reloaded if the
    value it read differs from the environment's. Raises whatever the backend's import raises.
    """
    os.environ.setdefault("MUJOCO_GL", "egl")
    try:
        from mujoco.rendering.classic import gl_context
    except ImportError:  # an older layout: nothing to fix
        return
    wanted = os.environ["MUJOCO_GL"].lower().strip()
    if getattr(gl_context, "_MUJOCO_GL", wanted) != wanted:
        importlib.reload(gl_context)


def _first_line(err: BaseException | Warning | str, limit: int = 120) -> str:
    text = (str(err).splitlines() or [""])[0]
    return text if len(text) <= limit else text[: limit - 3] + "..."


def pictures_available() -> tuple[bool, str]:
    """(True, "") if an offscreen renderer can be created here, else (False, why). Cached.

    Warnings the GL libraries raise on the way (GLFW without a display) are folded into the reason.
    """
    global _availability
    if _availability is None:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                _use_gl_from_env()
                renderer = mujoco.Renderer(mujoco.MjModel.from_xml_string("<mujoco/>"), 8, 8)
                try:
                    renderer.render()
                finally:
                    renderer.close()
                _availability = (True, "")
            except Exception as err:  # any failure to get an OpenGL context means no pictures
                backend = os.environ.get("MUJOCO_GL", "")
                hint = "" if backend == "egl" else "; MUJOCO_GL=egl may work"
                said = f"{_first_line(caught[0].message)}; " if caught else ""
                _availability = (False, f"no OpenGL for offscreen rendering (MUJOCO_GL={backend!r}: {said}"
                                        f"{type(err).__name__}: {_first_line(err)}{hint})")
    return _availability


def _frames(poser: Poser, rows: list[int], view: View, width: int, height: int, shadows: bool) -> Iterator[np.ndarray]:
    """Rendered RGB frames (height, width, 3) of the given log rows; closes its renderer."""
    _use_gl_from_env()
    renderer = mujoco.Renderer(poser.model, height, width)
    try:
        for i in rows:
            poser.pose(i)
            renderer.update_scene(poser.data, view.camera(poser.tracked(i)))
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = shadows
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False  # ghost legs in the floor
            yield renderer.render()
    finally:
        renderer.close()


def sequence_times(duration_s: float, interval_s: float = 2.0,
                   max_frames: int = SEQUENCE_MAX_FRAMES) -> tuple[np.ndarray, float]:
    """Frame times 0, interval, 2 interval ... <= ``duration_s`` [s], and the interval used [s].

    The interval is multiplied by the smallest whole number that keeps the frames at
    ``max_frames`` or fewer.
    """
    if interval_s <= 0:
        raise ValueError(f"interval_s must be > 0, got {interval_s}")
    n = math.floor(max(duration_s, 0.0) / interval_s + 1e-9) + 1
    interval = interval_s * math.ceil(n / max_frames)
    return np.arange(math.floor(max(duration_s, 0.0) / interval + 1e-9) + 1) * interval, interval


def sequence_size(n_frames: int, width: int, height: int) -> tuple[int, int]:
    """(width, height) of a picture sequence PNG of ``n_frames`` frames [px], in rows of
    at most :data:`SEQUENCE_PER_ROW` frames."""
    cols = min(n_frames, SEQUENCE_PER_ROW)
    rows = math.ceil(n_frames / SEQUENCE_PER_ROW)
    return cols * width + (cols - 1) * SEQUENCE_GAP_PX, rows * height + (rows - 1) * SEQUENCE_GAP_PX + SEQUENCE_TITLE_PX


def _fmt_s(t: float) -> str:
    return f"{t:.0f} s" if abs(t - round(t)) < 1e-6 else f"{t:.1f} s"


def render_sequence(scenario: Any, log: Log, out_png: Path, interval_s: float = 2.0, width: int = 320,
                    height: int = 480, *, shadows: bool = True) -> Path:
    """Write a picture sequence: frames every ``interval_s`` [s] side by side, each labelled with its time.

    At most :data:`SEQUENCE_MAX_FRAMES` frames: a longer run gets a longer interval, and
    the title says so. Each frame is ``width`` x ``height`` px; the PNG's size is
    :func:`sequence_size`. Returns ``out_png``.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    poser = Poser(scenario, log, width, height)
    t0 = float(poser.time[0])
    times, interval = sequence_times(float(poser.time[-1]) - t0, interval_s)
    rows = [poser.index_at(t0 + t) for t in times]
    frames = list(_frames(poser, rows, SIDE_VIEW, width, height, shadows))
    total_w, total_h = sequence_size(len(frames), width, height)
    grid = np.full((total_h - SEQUENCE_TITLE_PX, total_w, 3), 255, dtype=np.uint8)
    for k, frame in enumerate(frames):  # rows of SEQUENCE_PER_ROW frames, read left to right, top to bottom
        r, c = divmod(k, SEQUENCE_PER_ROW)
        y, x = r * (height + SEQUENCE_GAP_PX), c * (width + SEQUENCE_GAP_PX)
        grid[y:y + height, x:x + width] = frame
    dpi = 100
    fig = Figure(figsize=(total_w / dpi, total_h / dpi), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.0, 0.0, 1.0, (total_h - SEQUENCE_TITLE_PX) / total_h))
    ax.imshow(grid, interpolation="nearest", aspect="auto")
    ax.set_axis_off()
    name = getattr(scenario, "name", "run")
    every = f"every {_fmt_s(interval)}"
    if interval > interval_s + 1e-9:
        every += f" (not {_fmt_s(interval_s)}: at most {SEQUENCE_MAX_FRAMES} frames)"
    fig.text(0.5, 1.0 - 0.5 * SEQUENCE_TITLE_PX / total_h, f"{name}: side view, {every}, left to right, top to bottom",
             ha="center", va="center", fontsize=12)
    label = {"ha": "left", "va": "top", "fontsize": max(7.0, 11.0 * min(1.0, width / 320)),
             "bbox": {"facecolor": "white", "alpha": 0.75, "edgecolor": "none", "pad": 2}}
    for k, t in enumerate(times):  # each frame shows the first log row at or after t (2 ms cycles)
        r, c = divmod(k, SEQUENCE_PER_ROW)
        top = total_h - SEQUENCE_TITLE_PX - r * (height + SEQUENCE_GAP_PX)
        fig.text((c * (width + SEQUENCE_GAP_PX) + 6) / total_w, (top - 6) / total_h, f"t = {_fmt_s(float(t))}", **label)
    out_png = Path(out_png)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_png, dpi=dpi)
    return out_png


def _video_writer() -> Any:
    """``imageio_ffmpeg``, or :class:`PicturesUnavailable` naming the extra to install."""
    try:
        import imageio_ffmpeg
    except ImportError as err:
        raise PicturesUnavailable(f"video needs imageio-ffmpeg, which is not installed: {VIDEO_EXTRA_HINT}") from err
    return imageio_ffmpeg


def video_frame_count(duration_s: float, fps: float) -> int:
    """Frames of a video of a run lasting ``duration_s`` [s] at ``fps`` [1/s]: one at t = 0, then every 1/fps."""
    return math.floor(max(duration_s, 0.0) * fps + 1e-9) + 1


def render_video(scenario: Any, log: Log, out_mp4: Path, fps: int = 30, width: int = 640, height: int = 480, *,
                 shadows: bool = False) -> Path:
    """Write an H.264 video of the run at ``fps`` frames per simulated second, following the true CoM.

    ``width`` and ``height`` [px] are rounded down to even numbers (H.264). Shadows are off
    by default: about 4 times faster (measured on 2 cores). Progress is printed only when
    stderr is a terminal. Returns ``out_mp4``; raises :class:`PicturesUnavailable` without
    imageio-ffmpeg.
    """
    ffmpeg = _video_writer()
    width, height = max(2, width - width % 2), max(2, height - height % 2)
    poser = Poser(scenario, log, width, height)
    t0 = float(poser.time[0])
    n = video_frame_count(float(poser.time[-1]) - t0, fps)
    rows = [poser.index_at(t0 + k / fps) for k in range(n)]
    out_mp4 = Path(out_mp4)
    out_mp4.parent.mkdir(parents=True, exist_ok=True)
    partial = out_mp4.with_name(f".{out_mp4.stem}.part{out_mp4.suffix}")  # renamed once complete
    tty = sys.stderr.isatty()
    writer = ffmpeg.write_frames(str(partial), (width, height), fps=fps, codec="libx264", pix_fmt_in="rgb24",
                                 macro_block_size=2, ffmpeg_log_level="error", quality=6)
    writer.send(None)
    frames = _frames(poser, rows, FOLLOW_VIEW, width, height, shadows)
    try:
        for k, frame in enumerate(frames):
            writer.send(np.ascontiguousarray(frame))
            if tty and (k % fps == 0 or k == n - 1):
                sys.stderr.write(f"\r  video: frame {k + 1}/{n}  ")
                sys.stderr.flush()
        writer.close()  # waits for ffmpeg to finish the file
        partial.replace(out_mp4)
    finally:
        frames.close()  # closes the renderer now, also when the writer failed
        writer.close()
        partial.unlink(missing_ok=True)
        if tty:
            sys.stderr.write("\n")
    return out_mp4
