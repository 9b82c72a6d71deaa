"""``compliant-walk sweep``: plan the runs, execute them, append results.csv, write sweep.md.

Exit codes: 0 every planned run has a row (a fall is a result), 1 some run raised an
error (its row says which), 2 bad input (nothing written), 130 interrupted (the rows of
finished runs are kept; ``--resume`` continues).
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from compliant_walk.experiments.sweep.config import SweepConfig, build_scenario, load_sweep
from compliant_walk.experiments.sweep.executor import check_ray_address, run_local, run_ray
from compliant_walk.experiments.sweep.plan import plan_runs, run_data
from compliant_walk.experiments.sweep.progress import Progress
from compliant_walk.experiments.sweep.report import write_report
from compliant_walk.experiments.sweep.results import RESULTS_FILE, header, prepare, read_rows

EXIT_OK, EXIT_FAILED, EXIT_INTERRUPTED = 0, 1, 130


@dataclass(frozen=True)
class SweepOutcome:
    """What a sweep did: runs planned, run now, interrupted, errors, wall time [s]."""

    out_dir: Path
    planned: int
    ran: int
    skipped: int
    interrupted: bool
    errors: int
    wall_s: float

    @property
    def exit_code(self) -> int:
        if self.interrupted:
            return EXIT_INTERRUPTED
        return EXIT_FAILED if self.errors else EXIT_OK


def default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1))


def execute(config: SweepConfig, out_dir: Path, *, workers: int | None = None, use_ray: bool = False,
            ray_address: str | None = None, resume: bool = False, show_progress: bool | None = None,
            report: bool = True) -> SweepOutcome:
    """Run the sweep ``config`` into ``out_dir``; see the module docstring.

    Raises:
        ConfigError: before anything is written (results.csv exists without ``resume``, or
            ``resume`` of a different sweep, or ``--ray`` without Ray installed or with an
            address where no Ray answers).
    """
    if use_ray:
        check_ray_address(ray_address)
    workers = workers or default_workers()
    runs = plan_runs(config)
    base = build_scenario(config.source, config.scenario_path, config.base)
    columns = header([v.key for v in config.vary], base)
    results, done = prepare(out_dir, Path(config.source).read_text(), columns, resume)
    tasks = [(r.index, r.params, r.seed, config.scenario_path, run_data(config, r)) for r in runs if r.index not in done]
    progress = Progress(len(runs), len(runs) - len(tasks), enabled=show_progress)
    errors = 0

    def on_row(row: dict) -> None:
        nonlocal errors
        results.write(row)
        errors += bool(row.get("error"))
        progress.update(bool(row.get("success")))

    t0 = time.perf_counter()
    try:
        if not tasks:
            interrupted = False
        elif use_ray:
            interrupted = run_ray(tasks, on_row, workers, ray_address)
        else:
            interrupted = run_local(tasks, on_row, min(workers, len(tasks)))
    except KeyboardInterrupt:
        interrupted = True
    finally:
        results.close()
        progress.close()
    wall = time.perf_counter() - t0
    if report:
        write_report(out_dir, config, read_rows(out_dir / RESULTS_FILE), planned=len(runs), interrupted=interrupted)
    return SweepOutcome(out_dir=out_dir, planned=len(runs), ran=progress.done - (len(runs) - len(tasks)),
                        skipped=len(runs) - len(tasks), interrupted=interrupted, errors=errors, wall_s=wall)


def run_sweep_file(path: str | Path, out_dir: Path, **kwargs) -> SweepOutcome:
    """Load and validate the sweep file, then :func:`execute` it."""
    return execute(load_sweep(path), out_dir, **kwargs)


def print_outcome(outcome: SweepOutcome, stream=sys.stdout) -> None:
    rate = outcome.ran / outcome.wall_s * 60.0 if outcome.wall_s > 0 and outcome.ran else 0.0
    print(f"outputs: {outcome.out_dir}", file=stream)
    print(f"  runs: {outcome.ran} run now, {outcome.skipped} already done, {outcome.planned} planned; "
          f"{outcome.errors} raised an error", file=stream)
    print(f"  wall time {outcome.wall_s:.1f} s ({rate:.1f} runs/min)", file=stream)
