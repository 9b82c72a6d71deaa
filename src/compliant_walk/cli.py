"""The ``compliant-walk`` command: a thin layer over the Python API.

    compliant-walk run [SCENARIO] [--steps N] [--out DIR] [--video]
    compliant-walk reproduce [--out DIR] [--quick] [--video]
    compliant-walk scenarios
    compliant-walk describe
    compliant-walk robot check ROBOT
    compliant-walk bench [SCENARIO] [--json FILE]
    compliant-walk sweep SWEEP.toml [--workers N] [--ray [ADDRESS]] [--out DIR] [--resume]
    compliant-walk push-limit [SCENARIO] [--phase P] [--direction D] [--duration S] [--all] [--step-recovery on|off]
                              [--known-push] [--out DIR]
    compliant-walk robustness [--set half|hardware] [--ideal-actuator] [--runs N] [--workers N] [--ray [ADDRESS]] [--out DIR]
    compliant-walk tune SCENARIO... [--gains A,B] [--bound K=LO:HI] [--budget N] [--workers N] [--ray [ADDRESS]]
                       [--out DIR] [--resume]
    compliant-walk view [SCENARIO] [--speed X] [--duration S] [--steps N] [--out DIR]

The same from Python::

    from compliant_walk.scenarios import load_scenario
    from compliant_walk.sim.closed_loop import simulate
    from compliant_walk.outputs.run_files import write_run

    result = simulate(load_scenario("level"))
    write_run(result, Path("runs/level"))   # summary.json, log.npz, figures/ (+ sequence.png)
    write_run(result, Path("runs/level"), video=True)   # ... and video.mp4

Exit codes of ``run``: 0 the run completed without a fall, 1 the robot fell or the run
failed (outputs are still written), 2 bad input, including an ``--out`` that cannot be
written (checked before the simulation; nothing is written), 130 interrupted (Ctrl-C at
any moment: what ran is written with ``interrupted: true`` in summary.json, or, before the
simulation has a result, nothing is written).
Exit codes of ``reproduce``: 0 every experiment ran (a fall is a result), 1 one failed,
2 bad input, 130 interrupted (see :mod:`compliant_walk.experiments.reproduce`).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from compliant_walk.bench.command import add_bench_command
from compliant_walk.errors import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK, ConfigError
from compliant_walk.experiments.commands import add_study_commands
from compliant_walk.outputs.console import progress_printer
from compliant_walk.scenarios.commands import add_scenario_commands
from compliant_walk.viewer.command import add_view_command

PROG = "compliant-walk"


def _error(message: str) -> int:
    print(f"{PROG}: error: {message}", file=sys.stderr)
    return EXIT_BAD_INPUT


def _out_dir_error(out_dir: Path, err: OSError) -> int:
    reason = err.strerror or str(err)
    return _error(f"--out {out_dir}: cannot write there ({reason}); choose another directory")


def cmd_run(args: argparse.Namespace) -> int:
    """Validate the scenario and the output directory, simulate, write the outputs; see the
    module docstring for exit codes. A Ctrl-C at any point exits 130: before the simulation
    has a result with nothing written (the directory it made removed), after it with what
    ran written and ``interrupted: true`` in summary.json."""
    from compliant_walk.outputs.run_files import chosen_out_dir, prepare_out_dir, remove_created
    from compliant_walk.scenarios import load_scenario_with_steps
    from compliant_walk.sim.interrupts import caused_by_interrupt, deferred_interrupts
    from compliant_walk.sim.robot_check import check_or_error
    from compliant_walk.sim.run_length import check_run_length, long_run_warning

    try:
        scenario = load_scenario_with_steps(args.scenario, args.steps)
        duration = check_run_length(scenario)
        out_dir = chosen_out_dir(args.out, scenario.name)
        robot = check_or_error(scenario.robot)  # as `robot check`: exit 2 where the robot cannot walk
    except ConfigError as err:
        return _error(str(err))
    for line in (*robot.fixes, *robot.warnings):
        print(f"{PROG}: robot {scenario.robot.name}: {line}", file=sys.stderr)
    with deferred_interrupts() as probing:  # a Ctrl-C while the directory is made and probed: removed again
        try:
            created = prepare_out_dir(out_dir)
        except OSError as err:
            return _out_dir_error(out_dir, err)
    if probing.requested:
        return _interrupted_at_start_up(created)
    warning = long_run_warning(scenario, duration)
    if warning:
        print(f"{PROG}: {warning}", file=sys.stderr)
    tty = sys.stderr.isatty()
    result = None
    try:
        if not _load_simulator():
            return _interrupted_at_start_up(created)
        from compliant_walk.sim.closed_loop import simulate

        result = simulate(scenario, progress=progress_printer(sys.stderr) if tty else None)
    except ConfigError as err:  # a scenario the plant or controller cannot build: still bad input
        remove_created(created)
        if tty:
            sys.stderr.write("\n")
        return _error(str(err))
    except Exception as err:  # a Ctrl-C that a C extension turned into another error, or a bug
        if not caused_by_interrupt(err):
            raise
        return _interrupted_at_start_up(created)
    except KeyboardInterrupt:
        if result is None:  # start-up (imports, kernel compilation) or building the run
            return _interrupted_at_start_up(created)
        result.interrupted = True  # after the simulation returned: write what ran
    with deferred_interrupts() as stop:  # from here on a Ctrl-C stops nothing halfway
        if tty:
            sys.stderr.write(f"\n  writing the outputs to {out_dir} ...\n")
        code = _write_outputs(result, out_dir, args, scenario.gait.steps)
    if stop.requested and code != EXIT_INTERRUPTED:  # after the outputs were complete
        print(f"{PROG}: interrupted; the outputs in {out_dir} are complete", file=sys.stderr)
        return EXIT_INTERRUPTED
    return code


def _load_simulator() -> bool:
    """Import the simulator, whose kernels numba compiles or loads from its cache on import,
    with Ctrl-C deferred: a KeyboardInterrupt inside llvmlite's callbacks is lost or crashes
    the process (segmentation fault). False if a Ctrl-C came meanwhile."""
    from compliant_walk.sim.interrupts import deferred_interrupts

    with deferred_interrupts() as loading:
        import compliant_walk.sim.closed_loop  # noqa: F401
    return not loading.requested


def _interrupted_at_start_up(created: list[Path]) -> int:
    from compliant_walk.outputs.run_files import remove_created

    _ignore_further_interrupts()
    remove_created(created)
    print(f"\n{PROG}: interrupted before the simulation had a result; nothing written", file=sys.stderr)
    return EXIT_INTERRUPTED


def _write_outputs(result: Any, out_dir: Path, args: argparse.Namespace, steps_total: int) -> int:
    """Write a simulated run's outputs and say how it went; the exit code of ``run``."""
    from compliant_walk.outputs.run_report import write_and_report

    return write_and_report(result, out_dir, video=args.video, steps_total=steps_total)


def cmd_reproduce(args: argparse.Namespace) -> int:
    """Run the paper's experiments and write ``report.md``; see :mod:`compliant_walk.experiments.reproduce`."""
    from compliant_walk.outputs.run_files import chosen_out_dir, prepare_out_dir

    try:
        out_dir = chosen_out_dir(args.out, "reproduce")
    except ConfigError as err:
        return _error(str(err))
    try:
        created = prepare_out_dir(out_dir)
    except OSError as err:
        return _out_dir_error(out_dir, err)
    try:
        if not _load_simulator():
            return _interrupted_at_start_up(created)
        from compliant_walk.experiments.reproduce import reproduce
    except KeyboardInterrupt:
        return _interrupted_at_start_up(created)
    return reproduce(out_dir, quick=args.quick, video=args.video)


def cmd_robot_check(args: argparse.Namespace) -> int:
    """Print what is derived for a robot and whether it can walk: exit 0 it can, 2 it cannot."""
    from compliant_walk.robot.description import load_robot
    from compliant_walk.sim.robot_check import check_robot_walks

    try:
        desc = load_robot(args.robot, Path.cwd(), key="ROBOT")
        result = check_robot_walks(desc)
    except ConfigError as err:
        return _error(str(err))
    print("\n".join(result.lines))
    return EXIT_OK if result.can_walk else EXIT_BAD_INPUT


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``compliant-walk``."""
    parser = argparse.ArgumentParser(prog=PROG, description="Passivity-based compliant walking of a "
                                     "TaeMu-like biped, simulated in MuJoCo.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    run = sub.add_parser("run", help="simulate a scenario and write summary.json, log.npz and figures/",
                         description="Simulate a scenario. Exit 0: completed; 1: the robot fell or the run "
                         "failed (outputs still written); 2: bad input (nothing written); 130: interrupted.")
    run.add_argument("scenario", nargs="?", default="level", metavar="SCENARIO",
                     help="a shipped scenario name or the path of a .toml file (default: level)")
    run.add_argument("--steps", type=int, default=None, metavar="N", help="override gait.steps")
    run.add_argument("--out", default=None, metavar="DIR",
                     help="output directory (default: runs/<scenario>-<YYYYmmdd-HHMMSS>/)")
    run.add_argument("--video", action="store_true",
                     help="also write video.mp4 (30 fps, camera following the robot; needs imageio-ffmpeg)")
    run.set_defaults(func=cmd_run)
    rep = sub.add_parser("reproduce", help="run the paper's experiments (III-A, III-B, III-C) and write report.md",
                         description="Run level, rocker-across, rocker-along, rocker-along-static and "
                         "rocker-along-static-time (the paper's touchdown timing), write "
                         "each one's outputs into DIR/<scenario>/ and DIR/report.md: every figure and a table, "
                         "paper against ours. Exit 0: all ran (a fall is a result); 1: a run failed.")
    rep.add_argument("--out", default=None, metavar="DIR",
                     help="output directory (default: runs/reproduce-<YYYYmmdd-HHMMSS>/)")
    rep.add_argument("--quick", action="store_true",
                     help="a reduced version for tests: 3 steps per experiment (6 across the board) and smaller pictures")
    rep.add_argument("--video", action="store_true", help="also write each experiment's video.mp4")
    rep.set_defaults(func=cmd_reproduce)
    add_scenario_commands(sub, _error)
    add_bench_command(sub, _error)
    robot = sub.add_parser("robot", help="robot descriptions: robot check ROBOT")
    robot_sub = robot.add_subparsers(dest="robot_command", metavar="ROBOT_COMMAND", required=True)
    check = robot_sub.add_parser("check", help="what is derived for a robot, every fix and warning, and whether it "
                                 "can walk", description="Import a robot (a shipped name or a robot TOML), print its "
                                 "mass, leg length, sole, the frames and axes found, start pose, CoM height range, "
                                 "gait, torque margins per joint, every fix made to its file and every warning. Exit "
                                 "0: it can walk; 2: it cannot (the reason is printed).")
    check.add_argument("robot", metavar="ROBOT", help="taemu, talos, g1 or the path of a robot TOML")
    check.set_defaults(func=cmd_robot_check)
    add_study_commands(sub, _error)
    add_view_command(sub, _error)
    return parser


_AS_PROGRAM = [False]  # main() was called as the program (argv None), not from Python


def _ignore_further_interrupts() -> None:
    """As the program, once it is on its way out: a further Ctrl-C is ignored, so that it can
    neither interrupt the last message nor kill the exiting interpreter by SIGINT."""
    if _AS_PROGRAM[0] and threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def _caused_by_interrupt(err: BaseException) -> bool:
    from compliant_walk.sim.interrupts import caused_by_interrupt

    return caused_by_interrupt(err)


def _interrupted() -> int:
    _ignore_further_interrupts()
    print(f"\n{PROG}: interrupted", file=sys.stderr)
    return EXIT_INTERRUPTED


def _silence_stdout() -> None:
    """Point stdout at /dev/null, so that the interpreter's flush at exit does not fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # no file descriptor (stdout replaced from Python)
        pass


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``compliant-walk`` with ``argv`` (default: ``sys.argv[1:]``); return the exit code.

    Called without ``argv`` (as the program), it ignores Ctrl-C once it returns, while the
    interpreter exits."""
    _AS_PROGRAM[0] = argv is None
    try:
        parser = build_parser()
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:  # argparse exits on --help (0) and on bad usage (2)
            return exc.code if isinstance(exc.code, int) else EXIT_BAD_INPUT
        if args.command is None:
            parser.print_help(sys.stderr)
            return EXIT_BAD_INPUT
        return args.func(args)
    except KeyboardInterrupt:  # anywhere a command does not handle it itself: start-up, say
        return _interrupted()
    except BrokenPipeError:  # stdout closed by its reader (`compliant-walk scenarios | head`): stop quietly
        _silence_stdout()
        return EXIT_FAILED
    except Exception as err:  # a Ctrl-C that a C extension's import turned into an ImportError
        if not _caused_by_interrupt(err):
            raise
        return _interrupted()
    finally:
        _ignore_further_interrupts()


if __name__ == "__main__":
    sys.exit(main())
