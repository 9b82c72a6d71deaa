"""``DIR/results.csv``: one row per finished run, appended and flushed as each run ends.

The columns are fixed when the file is created: ``run``, ``seed``, the varied keys,
``success``, every summary field (nested ones as dotted names), then ``error``,
``summary_error``, ``traceback``, ``wall_time_s``, ``cpu_time_s`` (the worker's CPU time for
the run), ``pid`` and ``extra`` (JSON of any field a newer summary has that the header
lacks). ``--resume`` reads the finished run indices back and appends.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any

from compliant_walk.errors import ConfigError
from compliant_walk.experiments.sweep.worker import flatten

RESULTS_FILE = "results.csv"
SWEEP_COPY = "sweep.toml"
TAIL_COLUMNS = ("error", "summary_error", "traceback", "wall_time_s", "cpu_time_s", "pid", "extra")


def summary_columns(scenario: Any) -> list[str]:
    """Every summary field of a run of ``scenario``, flattened, in summary.json's order."""
    from compliant_walk.analysis.metrics import BOARD_METRICS, summarize

    empty = SimpleNamespace(scenario=scenario, log={}, fell=False, fall_time=None, steps_completed=0,
                            sim_time=0.0, wall_time_s=0.0, interrupted=False, error=None)
    names = list(flatten(summarize(empty)))
    return names + [name for name in BOARD_METRICS if name not in names]


def header(param_keys: list[str], scenario: Any) -> list[str]:
    """The columns of results.csv."""
    cols = ["run", "seed", *param_keys, "success"]
    cols += [c for c in summary_columns(scenario) if c not in cols and c not in TAIL_COLUMNS]
    return cols + list(TAIL_COLUMNS)


def _cell(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, float) and not math.isfinite(value):
        return ""
    if isinstance(value, list | tuple | dict):
        return json.dumps(value)
    return value


class ResultsFile:
    """results.csv, open for appending; ``write`` flushes each row to disk."""

    def __init__(self, path: Path, columns: list[str]):
        self.path = path
        self.columns = columns
        new = not path.exists() or path.stat().st_size == 0
        self._fh = path.open("a", newline="")
        self._writer = csv.DictWriter(self._fh, fieldnames=columns, extrasaction="ignore")
        if new:
            self._writer.writeheader()
            self._fh.flush()

    def write(self, row: dict[str, Any]) -> None:
        extra = {k: v for k, v in row.items() if k not in self.columns}
        cells = {k: _cell(v) for k, v in row.items() if k in self.columns}
        if extra:
            cells["extra"] = json.dumps(extra, default=str)
        self._writer.writerow(cells)
        self._fh.flush()

    def close(self) -> None:
        self._fh.close()


def _drop_partial_line(path: Path) -> None:
    """A row cut off by a kill (no final newline) is removed, so appending stays valid CSV."""
    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        path.write_bytes(data[: data.rfind(b"\n") + 1])


def read_rows(path: Path) -> list[dict[str, str]]:
    """The rows of a results.csv, as strings."""
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def prepare(out_dir: Path, sweep_text: str, columns: list[str], resume: bool) -> tuple[ResultsFile, set[int]]:
    """Open ``out_dir/results.csv``; with ``resume``, also the indices of the runs already in it.

    Raises:
        ConfigError: results.csv exists without ``resume``; or ``resume`` into a directory
            written by a different sweep file.
    """
    path = out_dir / RESULTS_FILE
    copy = out_dir / SWEEP_COPY
    done: set[int] = set()
    if path.exists() and path.stat().st_size > 0:
        if not resume:
            raise ConfigError(f"{path} exists; pass --resume to continue that sweep, or another --out", key="--out")
        if copy.exists() and copy.read_text() != sweep_text:
            raise ConfigError(f"{out_dir} holds a different sweep ({copy} differs from this sweep file); "
                              "--resume continues only the same sweep", key="--resume")
        _drop_partial_line(path)
        rows = read_rows(path)
        with path.open(newline="") as fh:
            columns = next(csv.reader(fh))
        done = {int(r["run"]) for r in rows if r.get("run", "").isdigit()}
    out_dir.mkdir(parents=True, exist_ok=True)
    copy.write_text(sweep_text)
    return ResultsFile(path, columns), done
