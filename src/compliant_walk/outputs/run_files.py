"""Writing a run's outputs: ``log.npz``, ``summary.json``, ``figures/`` and pictures.

The log and then the summary are written first, each atomically (to a temporary name, then
renamed), so that a summary never stands without its log and a run that fails or is
interrupted while plotting still leaves two valid files. A Ctrl-C while writing finishes the
file in hand, skips what remains and rewrites the summary with ``interrupted: true`` (see
:func:`write_run`). Figures come next, then the pictures rendered from the log
(``figures/sequence.png`` and, on request, ``video.mp4``); a failure in either is reported
in one line on stderr and does not lose the rest. Where no OpenGL is available the pictures
are skipped with one line saying why.
"""

from __future__ import annotations

import json
import math
import os
import sys
import tempfile
from collections.abc import Mapping
from datetime import datetime
from pathlib import Path
from typing import Any

import numpy as np

from compliant_walk.errors import ConfigError
from compliant_walk.sim.interrupts import InterruptRequest, deferred_interrupts

SUMMARY_FILE = "summary.json"
LOG_FILE = "log.npz"
FIGURES_DIR = "figures"
SEQUENCE_FILE = "sequence.png"
VIDEO_FILE = "video.mp4"
RUNS_DIR = Path("runs")


def default_out_dir(scenario_name: str, *, root: Path = RUNS_DIR, now: datetime | None = None) -> Path:
    """``runs/<scenario>-<YYYYmmdd-HHMMSS>/``; a ``-2``, ``-3``... suffix if that already exists."""
    stamp = (now or datetime.now()).strftime("%Y%m%d-%H%M%S")
    base = root / f"{scenario_name}-{stamp}"
    candidate, n = base, 1
    while candidate.exists():
        n += 1
        candidate = base.with_name(f"{base.name}-{n}")
    return candidate


def chosen_out_dir(out: str | Path | None, default_name: str) -> Path:
    """A command's output directory: ``--out`` as given, else :func:`default_out_dir` of
    ``default_name``.

    Raises:
        ConfigError: it names something that exists and is not a directory.
    """
    out_dir = Path(out) if out is not None else default_out_dir(default_name)
    if out_dir.exists() and not out_dir.is_dir():
        raise ConfigError("exists and is not a directory", source=f"--out {out_dir}")
    return out_dir


def prepare_out_dir(out_dir: Path) -> list[Path]:
    """Create ``out_dir`` (and missing parents) and prove a file can be written in it, before
    a run starts (``os.access`` alone says yes to root on a read-only directory, so a probe
    file is created and removed). Returns the directories it created, deepest first, for
    :func:`remove_created`.

    Raises:
        OSError: it cannot be created or written (a parent is a file, no permission, ...).
    """
    out_dir = Path(out_dir)
    created, path = [], out_dir
    while not path.exists() and path != path.parent:
        created.append(path)
        path = path.parent
    if out_dir.exists() and not out_dir.is_dir():
        raise NotADirectoryError(f"{out_dir} exists and is not a directory")
    out_dir.mkdir(parents=True, exist_ok=True)
    fd, probe = tempfile.mkstemp(dir=out_dir, prefix=".write-probe.")
    os.close(fd)
    os.unlink(probe)
    return created


def remove_created(created: list[Path]) -> None:
    """Remove the directories :func:`prepare_out_dir` created, where still empty (nothing written)."""
    for path in created:
        try:
            path.rmdir()
        except OSError:
            return


def to_jsonable(value: Any) -> Any:
    """``value`` with numpy scalars and arrays made plain, and NaN / infinities made None (JSON null)."""
    if isinstance(value, Mapping):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        value = float(value)
        return value if math.isfinite(value) else None
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    return str(value)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _atomic_write(path: Path, write: Any, mode: str = "w") -> None:
    """Call ``write(file)`` on a temporary file next to ``path``, then rename it to ``path``."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, mode) as fh:
            write(fh)
        os.chmod(tmp, 0o644 & ~_umask())  # mkstemp makes it private; outputs are ordinary files
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _fallback_summary(result: Any) -> dict[str, Any]:
    """The fields a RunResult carries itself, for when the metrics cannot be computed."""
    return {
        "scenario": result.scenario.name,
        "fell": result.fell,
        "fall_time": result.fall_time,
        "steps_completed": result.steps_completed,
        "sim_time": result.sim_time,
    }


def run_summary(result: Any) -> dict[str, Any]:
    """The summary of a run: the metrics of :func:`compliant_walk.analysis.metrics.summarize`.

    Adds ``interrupted`` and ``error`` (null unless the run stopped early) and ``stopped_early``
    (true when ``compliant-walk view``'s window closed before the scenario ended). If the metrics
    themselves fail (for example an empty log after an early crash), the RunResult's own
    fields are returned with ``summary_error`` saying why.
    """
    try:
        from compliant_walk.analysis.metrics import summarize

        summary = dict(summarize(result))
    except Exception as err:  # a summary of what is known beats none
        summary = _fallback_summary(result)
        summary["summary_error"] = f"{type(err).__name__}: {err}"
    summary.setdefault("interrupted", bool(result.interrupted))
    summary.setdefault("error", result.error)
    summary.setdefault("stopped_early", bool(getattr(result, "stopped_early", False)))  # the viewer closed first
    return to_jsonable(summary)


def write_summary(summary: Mapping[str, Any], out_dir: Path) -> Path:
    """Write ``summary.json`` (indent 2, NaN as null) into ``out_dir``; return its path."""
    path = Path(out_dir) / SUMMARY_FILE
    text = json.dumps(to_jsonable(summary), indent=2, allow_nan=False) + "\n"
    _atomic_write(path, lambda fh: fh.write(text))
    return path


def write_log(log: Mapping[str, Any], out_dir: Path) -> Path:
    """Write ``log.npz`` (compressed, one array per named series) into ``out_dir``; return its path."""
    path = Path(out_dir) / LOG_FILE
    arrays = {str(k): np.asarray(v) for k, v in log.items()}
    _atomic_write(path, lambda fh: np.savez_compressed(fh, **arrays), mode="wb")
    return path


def _warn(what: str, err: BaseException) -> None:
    """One line on stderr: ``what`` was not written, and the first line of why."""
    first_line = (str(err).splitlines() or [""])[0]
    print(f"compliant-walk: warning: {what} not written ({type(err).__name__}: {first_line})", file=sys.stderr)


def write_figures_safely(result: Any, out_dir: Path) -> Path | None:
    """Write ``figures/``; on failure print one warning line to stderr and return None."""
    fig_dir = Path(out_dir) / FIGURES_DIR
    scenario = result.scenario
    title = f"{scenario.name}: {scenario.description}" if scenario.description else scenario.name
    try:
        from compliant_walk.analysis.figures import write_figures

        write_figures(result.log, fig_dir, title=title)
    except Exception as err:  # figures are optional, the numbers are not
        _warn("figures", err)
        return None
    return fig_dir


def write_pictures_safely(result: Any, out_dir: Path, *, video: bool = False,
                          sequence_size_px: tuple[int, int] | None = None,
                          stop: InterruptRequest | None = None) -> list[Path]:
    """Render ``figures/sequence.png`` and, if ``video``, ``video.mp4``; return the paths written.

    Nothing is rendered (silently) when the log holds no pose to render. Without OpenGL one
    line on stderr says that the pictures were skipped and why; a failure of either picture
    is reported in one line and does not stop the other. ``sequence_size_px`` is a frame's
    (width, height) [px] in the sequence (default 320 x 480). The video is skipped once
    ``stop`` is requested.
    """
    from compliant_walk.outputs import render

    if not render.has_poses(result.log):
        return []
    available, why = render.pictures_available()
    if not available:
        names = f"{FIGURES_DIR}/{SEQUENCE_FILE}" + (f", {VIDEO_FILE}" if video else "")
        print(f"compliant-walk: pictures skipped ({names}): {why}", file=sys.stderr)
        return []
    written: list[Path] = []
    width, height = sequence_size_px or (320, 480)
    try:
        written.append(render.render_sequence(result.scenario, result.log, Path(out_dir) / FIGURES_DIR / SEQUENCE_FILE,
                                              width=width, height=height))
    except Exception as err:  # pictures are optional, the numbers are not
        _warn(f"{FIGURES_DIR}/{SEQUENCE_FILE}", err)
    if video and not (stop and stop.requested):
        try:
            written.append(render.render_video(result.scenario, result.log, Path(out_dir) / VIDEO_FILE))
        except Exception as err:
            _warn(VIDEO_FILE, err)
    return written


class WritingInterrupted(KeyboardInterrupt):
    """Ctrl-C came while a run's outputs were written; ``written`` names the files (and
    ``figures/``) that are complete in ``out_dir``, the summary among them with ``interrupted: true``."""

    def __init__(self, out_dir: Path, written: list[str]):
        super().__init__(f"interrupted while writing the outputs to {out_dir}")
        self.out_dir, self.written = out_dir, written


def present_outputs(out_dir: Path) -> list[str]:
    """The output files (and ``figures/``) that exist in ``out_dir``, in writing order."""
    names = (LOG_FILE, SUMMARY_FILE, FIGURES_DIR, VIDEO_FILE)
    return [n for n in names if (Path(out_dir) / n).exists()]


def write_run(result: Any, out_dir: Path, *, video: bool = False,
              sequence_size_px: tuple[int, int] | None = None) -> Path:
    """Write a run's outputs into ``out_dir`` (created if needed) and return ``out_dir``.

    Order: ``log.npz``, ``summary.json``, ``figures/``, then ``figures/sequence.png`` and,
    with ``video``, ``video.mp4`` (see :func:`write_pictures_safely`). A Ctrl-C meanwhile
    does not interrupt a file: the one in hand is finished, the rest skipped, the summary
    (re)written with ``interrupted: true``, and then :class:`WritingInterrupted` (a
    KeyboardInterrupt) is raised.

    Args:
        result: a :class:`compliant_walk.sim.closed_loop.RunResult`.
        out_dir: output directory.
        video: also render ``video.mp4`` (30 fps; needs imageio-ffmpeg, the "video" extra).
        sequence_size_px: (width, height) of one frame of the picture sequence [px].
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with deferred_interrupts() as stop:
        write_log(result.log, out_dir)
        summary = run_summary(result)
        summary["interrupted"] = bool(summary.get("interrupted")) or stop.requested
        write_summary(summary, out_dir)
        if not stop.requested:
            write_figures_safely(result, out_dir)
        if not stop.requested:
            write_pictures_safely(result, out_dir, video=video, sequence_size_px=sequence_size_px, stop=stop)
        if stop.requested and not summary["interrupted"]:
            summary["interrupted"] = True
            write_summary(summary, out_dir)
    if stop.requested:
        raise WritingInterrupted(out_dir, present_outputs(out_dir))
    return out_dir
