"""Ctrl-C with real signals: ``compliant-walk run`` in a subprocess, SIGINT at set moments.

stderr is a pseudo-terminal, so the command prints its progress line and says when it
writes the outputs; the test sends SIGINT once the output shows the moment it wants:
start-up (the output directory exists, the simulator and its kernels are being loaded),
mid-simulation (t >= 2 s) and while the outputs are written. Each run is 2 steps of
``level`` (about 10 s simulated).
"""

from __future__ import annotations

import json
import os
import pty
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
TIMEOUT_S = 240.0


def _default_sigint() -> None:
    """In the child: SIGINT as a terminal gives it, even where this test runs as a background
    job (which starts its children with SIGINT ignored)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


class Run:
    """``python -m compliant_walk run level --steps 2 --out OUT`` with stderr on a pty."""

    def __init__(self, out: Path):
        master, slave = pty.openpty()
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]))
        self.proc = subprocess.Popen([sys.executable, "-m", "compliant_walk", "run", "level", "--steps", "2",
                                      "--out", str(out)], stdout=subprocess.PIPE, stderr=slave, env=env,
                                     preexec_fn=_default_sigint)
        os.close(slave)
        self.master, self.err = master, ""

    def _read(self, wait_s: float) -> bool:
        """Read what is there within ``wait_s``; False at end of output."""
        ready, _, _ = select.select([self.master], [], [], wait_s)
        if not ready:
            return True
        try:
            chunk = os.read(self.master, 65536)
        except OSError:  # EIO: the child closed the terminal
            return False
        self.err += chunk.decode(errors="replace")
        return bool(chunk)

    def wait_for(self, condition, what: str) -> None:
        end = time.monotonic() + TIMEOUT_S
        while not condition():
            assert time.monotonic() < end, f"no {what} within {TIMEOUT_S} s; stderr: {self.err!r}"
            assert self._read(0.01) or condition(), f"ended before {what}; stderr: {self.err!r}"

    def interrupt(self) -> None:
        self.proc.send_signal(signal.SIGINT)

    def finish(self) -> int:
        end = time.monotonic() + TIMEOUT_S
        while self._read(0.1) and time.monotonic() < end:
            pass
        code = self.proc.wait(timeout=max(1.0, end - time.monotonic()))
        self.proc.stdout.close()
        os.close(self.master)
        return code


def assert_clean(err: str) -> None:
    assert "Traceback" not in err and "Fatal Python error" not in err, err


def assert_written_and_interrupted(out: Path) -> dict:
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True
    with np.load(out / "log.npz") as log:
        rows = len(log["time"])
        assert rows > 0 and all(len(log[k]) == rows for k in ("q", "tau_applied", "base_pos"))
    assert not list(out.glob(".*.tmp")), "no temporary files are left"
    return summary


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals and pty")
def test_ctrl_c_during_start_up_writes_nothing_and_says_so_in_one_line(tmp_path: Path) -> None:
    out = tmp_path / "out"
    run = Run(out)
    run.wait_for(out.exists, "output directory")  # probed: now loading the simulator and its kernels
    run.interrupt()
    code = run.finish()
    assert code == 130, run.err
    assert_clean(run.err)
    lines = [line for line in run.err.splitlines() if line.strip()]
    assert len(lines) == 1 and "interrupted" in lines[0] and "nothing written" in lines[0], run.err
    assert not out.exists()


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals and pty")
def test_ctrl_c_mid_simulation_writes_what_ran(tmp_path: Path) -> None:
    out = tmp_path / "out"
    run = Run(out)
    run.wait_for(lambda: "t = 2." in run.err, "progress past t = 2 s")
    run.interrupt()
    code = run.finish()
    assert code == 130, run.err
    assert_clean(run.err)
    summary = assert_written_and_interrupted(out)
    assert 2.0 <= summary["sim_time"] < 9.0
    assert "interrupted at t = " in run.err and (out / "figures").is_dir()


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals and pty")
def test_ctrl_c_twice_while_writing_finishes_the_files_in_hand(tmp_path: Path) -> None:
    out = tmp_path / "out"
    run = Run(out)
    run.wait_for(lambda: "writing the outputs" in run.err, "writing")
    run.interrupt()
    time.sleep(0.2)
    run.interrupt()
    code = run.finish()
    assert code == 130, run.err
    assert_clean(run.err)
    summary = assert_written_and_interrupted(out)
    assert summary["steps_completed"] == 2  # the simulation had finished
    assert "interrupted while writing the outputs" in run.err
    listed = run.err.split("complete in", 1)[1]
    assert "log.npz" in listed and "summary.json" in listed
    assert ("figures" in listed) == (out / "figures").exists()


def test_deferral_leaves_an_ignored_sigint_ignored() -> None:
    from compliant_walk.sim.interrupts import deferred_interrupts

    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with deferred_interrupts() as request:
            assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
            os.kill(os.getpid(), signal.SIGINT)
        assert not request.requested
    finally:
        signal.signal(signal.SIGINT, previous)
    with deferred_interrupts() as request:  # with a handler: a SIGINT is a request, no exception
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.01)
    assert request.requested and signal.getsignal(signal.SIGINT) is previous


def _import_error_from_a_ctrl_c() -> ImportError:
    try:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as interrupt:  # what pybind11 does when a module's init is interrupted
            raise ImportError("initialization failed") from interrupt
    except ImportError as err:
        return err


def test_an_error_raised_by_a_ctrl_c_counts_as_one(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    """A Ctrl-C during the import of a C extension (mujoco's) surfaces as ImportError: the
    command still exits 130 with one line and nothing written."""
    import types

    from compliant_walk.cli import main
    from compliant_walk.sim.interrupts import caused_by_interrupt

    assert caused_by_interrupt(_import_error_from_a_ctrl_c()) and not caused_by_interrupt(ValueError("x"))

    def simulate(scenario, *, progress=None):
        raise _import_error_from_a_ctrl_c()

    module = types.ModuleType("compliant_walk.sim.closed_loop")
    module.simulate = simulate
    monkeypatch.setitem(sys.modules, "compliant_walk.sim.closed_loop", module)
    out = tmp_path / "a" / "out"
    assert main(["run", "level", "--out", str(out)]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["compliant-walk: interrupted before the simulation had a result; nothing written"]
    assert not (tmp_path / "a").exists()
