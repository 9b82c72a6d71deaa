"""The evaluation log of a tuning, ``DIR/evaluations.jsonl``: one JSON object per finished run,
appended and flushed as each run ends, and the settings it belongs to, ``DIR/tune.json``.

Each line holds the evaluation's number (0: the suite's own gains; 1, 2, ...: CMA-ES's
candidates in the order it asked for them), its generation, the scenario, the gains, the
run's cost and the summary fields the cost is made of. ``--resume`` reads the lines back (a
last line cut off by a crash is dropped), replays CMA-ES from them and runs only what is
missing; the settings must be the same (only ``--budget``, ``--workers`` and ``--ray`` may
change).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from compliant_walk.errors import ConfigError

LOG_FILE = "evaluations.jsonl"
SETTINGS_FILE = "tune.json"
#: Summary fields kept per run (the cost is computed from them).
KEPT = ("fell", "fall_time", "steps_completed", "steps_planned", "sim_time", "com_error_rms", "torque_jump_max",
        "foot_slip_max", "error", "wall_time_s")


def check_out_dir(out_dir: Path, settings: Mapping[str, Any], resume: bool) -> None:
    """Before anything is written: with ``resume``, ``out_dir`` must hold a tuning of the same
    settings; without, none at all.

    Raises:
        ConfigError: naming ``--out`` and what differs.
    """
    settings_path = Path(out_dir) / SETTINGS_FILE
    if resume:
        if not settings_path.is_file():
            raise ConfigError(f"nothing to resume: no {SETTINGS_FILE} there", source=f"--out {out_dir}")
        try:
            saved = json.loads(settings_path.read_text())
        except (OSError, ValueError) as err:
            raise ConfigError(f"{SETTINGS_FILE} is unreadable ({err})", source=f"--out {out_dir}") from None
        changed = sorted(k for k in set(saved) | set(settings) if saved.get(k) != settings.get(k))
        if changed:
            raise ConfigError(f"--resume continues the tuning of {settings_path}, whose settings differ in: "
                              f"{', '.join(changed)}; give the same ones, or another --out", source=f"--out {out_dir}")
    elif settings_path.exists() or (Path(out_dir) / LOG_FILE).exists():
        raise ConfigError(f"holds a tuning already ({SETTINGS_FILE}); --resume continues it, or choose another --out",
                          source=f"--out {out_dir}")


class EvaluationLog:
    """The runs logged so far, by (evaluation, scenario), and the file to append to."""

    def __init__(self, out_dir: Path, settings: Mapping[str, Any], resume: bool):
        check_out_dir(out_dir, settings, resume)
        self.path, settings_path = Path(out_dir) / LOG_FILE, Path(out_dir) / SETTINGS_FILE
        self.rows: dict[tuple[int, str], dict[str, Any]] = {}
        if resume:
            for row in self._read():
                self.rows[(int(row["eval"]), str(row["scenario"]))] = row
        else:
            settings_path.write_text(json.dumps(dict(settings), indent=2) + "\n")
        if self.path.is_file() and self.path.stat().st_size and not self.path.read_bytes().endswith(b"\n"):
            with self.path.open("a") as fh:  # end the cut-off line, so the next run starts its own
                fh.write("\n")
        self._file = self.path.open("a")

    def _read(self) -> list[dict[str, Any]]:
        if not self.path.is_file():
            return []
        rows = []
        for line in self.path.read_text().splitlines():
            try:
                rows.append(json.loads(line))
            except json.JSONDecodeError:  # a line cut off mid-write: that run is run again
                continue
        return rows

    def get(self, evaluation: int, scenario: str) -> dict[str, Any] | None:
        return self.rows.get((evaluation, scenario))

    def append(self, row: Mapping[str, Any]) -> None:
        """Log one run (flushed to disk at once)."""
        row = dict(row)
        self.rows[(int(row["eval"]), str(row["scenario"]))] = row
        self._file.write(json.dumps(row, allow_nan=False) + "\n")
        self._file.flush()

    def close(self) -> None:
        self._file.close()
