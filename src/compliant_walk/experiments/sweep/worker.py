"""One sweep run in a worker process: build the scenario, simulate it, flatten its summary.

Nothing heavy is imported at module level, so a spawned worker can set its thread limits
before numba and MuJoCo load; :func:`init_worker` then imports (and so compiles or loads
from cache) the simulator once per worker, not once per run.
"""

from __future__ import annotations

import os
import signal
import time
import traceback
from typing import Any

THREAD_ENV = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


def init_worker(ignore_sigint: bool = True) -> None:
    """Limit the worker to one thread, leave Ctrl-C to the parent, load the simulator once."""
    os.environ.update(THREAD_ENV)
    if ignore_sigint:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    import compliant_walk.outputs.run_files  # noqa: F401
    import compliant_walk.sim.closed_loop  # noqa: F401


def flatten(summary: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested summary fields as dotted columns: ``controller_time_us.median``."""
    out: dict[str, Any] = {}
    for key, value in summary.items():
        if isinstance(value, dict):
            out.update(flatten(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def is_success(row: dict[str, Any]) -> bool:
    """A run succeeded: no error, no fall, every planned step completed."""
    planned = row.get("steps_planned") or 0
    return (not row.get("error") and row.get("fell") is False
            and int(row.get("steps_completed") or 0) >= int(planned))


def run_one(task: tuple[int, dict, int, str, dict]) -> dict[str, Any]:
    """Simulate one run; return its row (``run``, ``seed``, the parameters, every summary field).

    ``task`` is (run index, varied values, seed, scenario path, scenario data). A run that
    raises is a row with ``error`` set, never an exception.
    """
    index, params, seed, scenario_path, data = task
    row: dict[str, Any] = {"run": index, "seed": seed, **params}
    wall0, cpu0 = time.perf_counter(), time.process_time()
    try:
        from compliant_walk.outputs.run_files import run_summary
        from compliant_walk.scenarios import scenario_from_dict
        from compliant_walk.sim.closed_loop import simulate

        result = simulate(scenario_from_dict(data, scenario_path))
        row.update(flatten(run_summary(result)))
    except Exception as exc:  # a crash is a result of this run, not of the sweep
        row["error"] = f"{type(exc).__name__}: {exc}"
        row["traceback"] = traceback.format_exc(limit=3)[-500:]
    row["wall_time_s"] = round(time.perf_counter() - wall0, 3)
    row["cpu_time_s"] = round(time.process_time() - cpu0, 3)  # this process's CPU time: wall minus waiting for a core
    row["success"] = is_success(row)
    row["pid"] = os.getpid()
    return row
