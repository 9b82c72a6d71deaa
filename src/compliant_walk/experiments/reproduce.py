"""``compliant-walk reproduce``: the paper's experiments (section III), their outputs and a report.

Runs III-A ``level``, III-B ``rocker-across``, III-C ``rocker-along``, the static-gait
variant ``rocker-along-static`` and the same with the paper's touchdown timing,
``rocker-along-static-time``; writes each run's outputs (summary.json, log.npz,
figures/ with sequence.png) into ``DIR/<scenario>/`` and ``DIR/report.md`` with every
figure and a table, paper against ours (:mod:`compliant_walk.experiments.report`). Progress goes to
stderr, one line per experiment::

    [2/5] rocker-across ... done in 12 s, no fall

Exit code: 0 if every experiment ran (a fall is a result, not a failure), 1 if one could
not be run or its simulation raised, 130 if interrupted (the report then covers what ran).
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from compliant_walk.errors import ConfigError
from compliant_walk.sim.interrupts import deferred_interrupts

QUICK_STEPS = 3
"""Steps per experiment with ``--quick`` (the paper's walks have 10 to 12), unless the
experiment needs more to show what its rows judge (:attr:`Experiment.quick_steps`)."""

QUICK_SEQUENCE_PX = (160, 240)
"""(width, height) of one picture-sequence frame with ``--quick`` [px]."""

EXIT_OK, EXIT_FAILED, EXIT_INTERRUPTED = 0, 1, 130


@dataclass(frozen=True)
class Experiment:
    """One of the paper's experiments: its section, our scenario, and what it is.

    ``quick_steps``: steps with ``--quick``, the fewest that still show the physics its
    report rows judge (the board across the walk tips only once the CoM crosses its axis,
    at t = 18.5 s, during the fifth step's transfer: 6 steps).
    """

    section: str
    scenario: str
    title: str
    quick_steps: int = QUICK_STEPS


EXPERIMENTS: tuple[Experiment, ...] = (
    Experiment("III-A", "level", "Blind static walk on level ground"),
    Experiment("III-B", "rocker-across", "Blind static walk across a rocker board (at right angles to its axis)",
               quick_steps=6),
    Experiment("III-C", "rocker-along", "Blind quasi-dynamic walk along the rocker board's axis"),
    Experiment("III-C, static gait", "rocker-along-static", "The same walk along the axis with the static gait"),
    Experiment("III-C, static gait, touchdown by time", "rocker-along-static-time",
               "The static walk along the axis with the paper's touchdown timing (a swing ends when its time is up)"),
)
"""The experiments, in the paper's order."""


@dataclass
class Outcome:
    """What one experiment gave: its summary.json (None if it could not run) and wall time [s]."""

    experiment: Experiment
    out_dir: Path
    summary: dict[str, Any] | None
    wall_s: float
    steps_planned: int | None = None
    error: str | None = None
    interrupted: bool = False


def _describe(summary: dict[str, Any] | None, error: str | None) -> str:
    """The end of a progress line: 'no fall', 'fell at t = 3.2 s', or 'FAILED: why'."""
    if error:
        return f"FAILED: {error}"
    if summary is None:
        return "no summary"
    if summary.get("fell"):
        t = summary.get("fall_time")
        return "fell" + (f" at t = {t:.1f} s" if isinstance(t, int | float) else "")
    return "no fall"


def run_experiment(experiment: Experiment, out_dir: Path, *, quick: bool, video: bool, stream: TextIO) -> Outcome:
    """Simulate one experiment and write its outputs into ``out_dir``; never raises but for Ctrl-C."""
    from compliant_walk.outputs.run_files import SUMMARY_FILE, WritingInterrupted, write_run
    from compliant_walk.scenarios import load_scenario
    from compliant_walk.sim.closed_loop import simulate

    t0 = time.perf_counter()
    tty = stream.isatty()
    try:
        scenario = load_scenario(experiment.scenario)
        if quick:
            scenario = scenario.with_steps(experiment.quick_steps)
    except ConfigError as err:
        return Outcome(experiment, out_dir, None, time.perf_counter() - t0, error=str(err))

    def progress(sim_time_s: float, duration_s: float, steps_done: int, steps_total: int) -> None:
        stream.write(f"\r  t = {sim_time_s:.1f} / {duration_s:.1f} s  steps {steps_done}/{steps_total}  ")
        stream.flush()

    try:
        result = simulate(scenario, progress=progress if tty else None)
    except Exception as err:  # a scenario the plant or controller cannot build
        result, error = None, f"{type(err).__name__}: {err}"
    else:
        error = result.error
    finally:
        if tty:
            stream.write("\n")
    if result is None:
        return Outcome(experiment, out_dir, None, time.perf_counter() - t0, scenario.gait.steps, error)
    interrupted = bool(result.interrupted)
    try:
        try:
            write_run(result, out_dir, video=video and not quick, sequence_size_px=QUICK_SEQUENCE_PX if quick else None)
        except WritingInterrupted:  # the summary and the log are whole; the rest was skipped
            interrupted = True
        summary = json.loads((out_dir / SUMMARY_FILE).read_text())
    except (OSError, ValueError) as err:
        return Outcome(experiment, out_dir, None, time.perf_counter() - t0, scenario.gait.steps,
                       f"cannot write the outputs: {err}")
    return Outcome(experiment, out_dir, summary, time.perf_counter() - t0, scenario.gait.steps, error, interrupted)


def reproduce(out_dir: Path, *, quick: bool = False, video: bool = False, stream: TextIO | None = None,
              experiments: tuple[Experiment, ...] = EXPERIMENTS) -> int:
    """Run ``experiments`` into ``out_dir``/<scenario>/, write ``out_dir``/report.md; return the exit code.

    Args:
        out_dir: output directory (created if needed).
        quick: a reduced version for tests: :attr:`Experiment.quick_steps` steps each, smaller pictures, no video.
        video: also write each experiment's video.mp4 (ignored with ``quick``).
        stream: where progress goes (default: stderr).
    """
    from compliant_walk.experiments.report import write_report

    stream = stream if stream is not None else sys.stderr
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    outcomes: list[Outcome] = []
    interrupted = False
    for k, experiment in enumerate(experiments, start=1):
        label = f"[{k}/{len(experiments)}] {experiment.scenario}"
        if stream.isatty():
            stream.write(f"{label} ({experiment.section}) ...\n")
        try:
            outcome = run_experiment(experiment, out_dir / experiment.scenario, quick=quick, video=video, stream=stream)
        except KeyboardInterrupt:
            stream.write(f"\n{label} ... interrupted\n")
            interrupted = True
            break
        outcomes.append(outcome)
        stream.write(f"{label} ... done in {outcome.wall_s:.0f} s, {_describe(outcome.summary, outcome.error)}\n")
        stream.flush()
        if outcome.interrupted:
            interrupted = True
            break
    with deferred_interrupts() as late:  # the report is written whole, a Ctrl-C or not
        report = write_report(out_dir, outcomes, quick=quick, complete=not interrupted)
    interrupted = interrupted or late.requested
    print(f"report: {report}")
    if interrupted:
        return EXIT_INTERRUPTED
    return EXIT_FAILED if any(o.error for o in outcomes) else EXIT_OK
