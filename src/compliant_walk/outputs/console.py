"""What a run prints on the terminal: a one-line progress display and the summary's key numbers."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any, TextIO


def progress_printer(stream: TextIO) -> Callable[[float, float, int, int], None]:
    """A progress callback that rewrites one terminal line: ``t = 12.3 / 38.0 s  steps 3/10``."""

    def progress(sim_time_s: float, duration_s: float, steps_done: int, steps_total: int) -> None:
        stream.write(f"\r  t = {sim_time_s:.1f} / {duration_s:.1f} s  steps {steps_done}/{steps_total}  ")
        stream.flush()

    return progress


def fmt(value: Any, unit: str = "", digits: int = 3) -> str:
    """A summary value for people: numbers with a unit, null as 'n/a'."""
    if value is None:
        return "n/a"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int | float):
        return f"{value:.{digits}g} {unit}".rstrip()
    return str(value)


def print_summary(out_dir: Path, steps_total: int) -> None:
    """The output directory and the key numbers of its summary.json, on stdout."""
    print(f"outputs: {out_dir}")
    try:
        summary = json.loads((out_dir / "summary.json").read_text())
    except (OSError, ValueError) as err:
        print(f"  (summary.json unreadable: {err})")
        return
    fell = summary.get("fell")
    fall = f" at t = {fmt(summary.get('fall_time'), 's')}" if fell else ""
    print(f"  fell:             {fmt(fell)}{fall}")
    done = summary.get("steps_completed", "n/a")
    # a walk steered by velocity commands has no planned count (steps_total 0)
    print(f"  steps completed:  {done}/{steps_total}" if steps_total > 0 else f"  steps completed:  {done} (commanded)")
    print(f"  simulated time:   {fmt(summary.get('sim_time'), 's', 4)}")
    print(f"  distance forward: {fmt(summary.get('distance_forward'), 'm')}")
    print(f"  CoM error RMS:    {fmt(summary.get('com_error_rms'), 'm')}")
    if summary.get("error"):
        print(f"  error:            {summary['error']}")
