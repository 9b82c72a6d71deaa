"""Where sweep runs execute: a local process pool (default) or a Ray cluster.

Both call :func:`~compliant_walk.experiments.sweep.worker.run_one` once per run and hand each
row to ``on_row`` as soon as it finishes. Worker processes live for the whole sweep, so the
controller's numba kernels load once per worker, not once per run. Ctrl-C stops the
workers and returns ``True`` (interrupted); the rows already handed over are kept.
"""

from __future__ import annotations

import os
import socket
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from multiprocessing import get_context
from typing import Any

from compliant_walk.experiments.sweep.worker import THREAD_ENV, init_worker, run_one

Task = tuple[int, dict, int, str, dict]
OnRow = Callable[[dict[str, Any]], None]
RAY_CONNECT_TIMEOUT_S = 3.0  # how long --ray ADDRESS may take to answer [s]
ATTEMPTS = 2  # a run whose worker process dies is tried this often before it becomes an error row


def error_row(task: Task, message: str) -> dict[str, Any]:
    """The row of a run that could not produce one itself (its worker died)."""
    index, params, seed, _, _ = task
    return {"run": index, "seed": seed, **params, "error": message, "success": False}


def _terminate(pool: ProcessPoolExecutor) -> None:
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        if proc.is_alive():
            proc.terminate()
    for proc in processes:
        proc.join(timeout=5)


def run_local(tasks: Sequence[Task], on_row: OnRow, workers: int) -> bool:
    """Run ``tasks`` on ``workers`` spawned processes; True when interrupted by Ctrl-C."""
    saved = {k: os.environ.get(k) for k in THREAD_ENV}
    os.environ.update(THREAD_ENV)  # spawned workers inherit it before numba loads
    attempts = {task[0]: 0 for task in tasks}
    pending = list(tasks)
    try:
        while pending:
            pool = ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn"), initializer=init_worker)
            retry: list[Task] = []
            try:
                futures = {pool.submit(run_one, task): task for task in pending}
                while futures:
                    done, _ = wait(futures, return_when=FIRST_COMPLETED)
                    for future in done:
                        task = futures.pop(future)
                        try:
                            on_row(future.result())
                        except BrokenProcessPool as err:
                            attempts[task[0]] += 1
                            if attempts[task[0]] >= ATTEMPTS:
                                on_row(error_row(task, f"worker process died ({err})"))
                            else:
                                retry.append(task)
            except KeyboardInterrupt:
                _terminate(pool)
                return True
            pool.shutdown(wait=True)
            pending = retry
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
    return False


def require_ray():
    """The ``ray`` module, or a :class:`ConfigError` (key ``--ray``) naming the extra that installs it."""
    try:
        import ray
    except ImportError:
        from compliant_walk.errors import ConfigError

        raise ConfigError("--ray needs Ray: pip install 'compliant-walk[sweep]'", key="--ray") from None
    return ray


def check_ray_address(address: str | None) -> None:
    """Raise a :class:`ConfigError` (key ``--ray``) before anything runs when Ray is not
    installed, or when ``address`` (``HOST:PORT`` or ``ray://HOST:PORT``; None or "" for a new
    local Ray, "auto" for the one ``RAY_ADDRESS`` or ``ray start`` names) is not of that form or
    no server answers there within ``RAY_CONNECT_TIMEOUT_S`` (Ray itself would wait minutes)."""
    from compliant_walk.errors import ConfigError

    require_ray()
    if not address or address == "auto":
        return
    host, sep, port = address.removeprefix("ray://").rpartition(":")
    if not sep or not host or not port.isdigit():
        raise ConfigError(f"{address!r} is not HOST:PORT (e.g. 127.0.0.1:6379, or ray://HOST:10001 for a Ray "
                          "client server); leave ADDRESS out to start a local Ray", key="--ray")
    try:
        socket.create_connection((host, int(port)), timeout=RAY_CONNECT_TIMEOUT_S).close()
    except OSError as err:
        raise ConfigError(f"no Ray cluster answers at {address} ({err}); start one there with "
                          f"`ray start --head --port {port}`, or leave ADDRESS out to start a local Ray",
                          key="--ray") from None


def start_ray(workers: int, address: str | None) -> bool:
    """Connect to Ray unless this process already is: a new local Ray with ``workers`` CPUs
    (``address`` None) or the cluster at ``address`` (checked first, :func:`check_ray_address`).
    True when this call started the connection (the caller then shuts it down)."""
    ray = require_ray()
    if ray.is_initialized():  # already connected (the suite's later batches): nothing to check again
        return False
    check_ray_address(address)
    kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False,
                              "runtime_env": {"env_vars": dict(THREAD_ENV)}}
    if not address:
        kwargs["num_cpus"] = workers
    ray.init(address=address or None, **kwargs)
    return True


def run_ray(tasks: Sequence[Task], on_row: OnRow, workers: int, address: str | None) -> bool:
    """Run ``tasks`` as Ray tasks: on a new local Ray with ``workers`` CPUs (``address`` None)
    or on the cluster at ``address``. True when interrupted by Ctrl-C."""
    started = start_ray(workers, address)
    import ray

    remote = ray.remote(num_cpus=1, max_retries=ATTEMPTS - 1)(run_one)
    refs = {remote.remote(task): task for task in tasks}
    try:
        while refs:
            ready, _ = ray.wait(list(refs), num_returns=1)
            for ref in ready:
                task = refs.pop(ref)
                try:
                    row = ray.get(ref)
                except Exception as err:  # the worker died or Ray failed the task
                    row = error_row(task, f"ray task failed: {type(err).__name__}: {str(err)[:300]}")
                on_row(row)
    except KeyboardInterrupt:
        for ref in refs:
            ray.cancel(ref, force=True)
        return True
    finally:
        if started:
            ray.shutdown()
    return False
