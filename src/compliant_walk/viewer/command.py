"""``compliant-walk view [SCENARIO] [--speed X] [--duration S] [--steps N] [--out DIR]``.

Exit codes as ``run``'s: 0 the run completed (or the window was closed) without a fall,
1 the robot fell or the run failed, 2 bad input or no display (nothing written), 130
interrupted. The outputs (``summary.json``, ``log.npz``, ``figures/``) are written once the
window is closed.
"""

from __future__ import annotations

import argparse
import sys

from compliant_walk.errors import EXIT_INTERRUPTED, ConfigError, ErrorFn

PROG = "compliant-walk"
SPEED_RANGE = (0.05, 20.0)  # simulated seconds per wall-clock second


def _instead(scenario: str) -> str:
    return f"`{PROG} run {scenario} --video` writes the run as video.mp4 instead"


def _scenario(args: argparse.Namespace):
    from compliant_walk.scenarios import load_scenario_with_steps
    from compliant_walk.scenarios.schema import MAX_RUN_S
    from compliant_walk.sim.run_length import check_run_length

    lo, hi = SPEED_RANGE
    if not lo <= args.speed <= hi:
        raise ConfigError(f"expected a factor in [{lo:g}, {hi:g}] (simulated over wall-clock time)",
                          source=f"--speed {args.speed:g}")
    if args.duration is not None and not 0.0 < args.duration <= MAX_RUN_S:
        raise ConfigError(f"expected a simulated time in (0, {MAX_RUN_S:.0f}] s", source=f"--duration {args.duration:g}")
    scenario = load_scenario_with_steps(args.scenario, args.steps)
    check_run_length(scenario)
    return scenario


def cmd_view(args: argparse.Namespace, error: ErrorFn) -> int:
    """Open the viewer on the closed loop; write the outputs when the window closes."""
    from compliant_walk.outputs.run_files import chosen_out_dir, prepare_out_dir, remove_created
    from compliant_walk.outputs.run_report import write_and_report
    from compliant_walk.sim.interrupts import deferred_interrupts
    from compliant_walk.viewer.live import HELP, LiveViewer, ViewerUnavailable, display_problem

    try:
        scenario = _scenario(args)
        out_dir = chosen_out_dir(args.out, scenario.name)
    except ConfigError as err:
        return error(str(err))
    problem = display_problem()
    if problem:
        return error(f"view needs a display: {problem}; {_instead(args.scenario)}")
    with deferred_interrupts() as probing:  # a Ctrl-C while the directory is made and probed: removed again
        try:
            created = prepare_out_dir(out_dir)
        except OSError as err:
            return error(f"--out {out_dir}: cannot write there ({err.strerror or err}); choose another directory")
    if probing.requested:
        remove_created(created)
        print(f"\n{PROG}: interrupted before the simulation had a result; nothing written", file=sys.stderr)
        return EXIT_INTERRUPTED
    viewer = LiveViewer(speed=args.speed, duration_s=args.duration)
    stopped_holding, result = False, None
    try:
        with deferred_interrupts() as loading:  # numba's kernels load on import (see cli._load_simulator)
            from compliant_walk.sim.closed_loop import simulate
        if loading.requested:
            raise KeyboardInterrupt
        print(f"{PROG}: viewing {scenario.name} at {args.speed:g} x real time; {HELP}", file=sys.stderr)
        result = simulate(scenario, watcher=viewer)
        if not (result.interrupted or result.stopped_early) and viewer.running() and args.duration is None:
            how = f"the robot fell at t = {result.fall_time:.2f} s" if result.fell else \
                f"the run ended at t = {result.sim_time:.2f} s"
            print(f"{PROG}: {how}; close the window to write the outputs", file=sys.stderr)
        if not result.interrupted:
            stopped_holding = viewer.hold()
    except ViewerUnavailable as err:
        remove_created(created)
        return error(f"view cannot open a window: {err}; {_instead(args.scenario)}")
    except ConfigError as err:
        remove_created(created)
        return error(str(err))
    except KeyboardInterrupt:
        if result is None:
            remove_created(created)
            print(f"\n{PROG}: interrupted before the simulation had a result; nothing written", file=sys.stderr)
            return EXIT_INTERRUPTED
        stopped_holding = True  # after the simulation returned: write what ran
    finally:
        viewer.close()
    if result.stopped_early:
        why = "--duration reached" if args.duration is not None and result.sim_time >= args.duration - 1e-6 \
            else "the window was closed"
        print(f"{PROG}: {why} at t = {result.sim_time:.2f} s; writing what ran", file=sys.stderr)
    with deferred_interrupts() as stop:
        code = write_and_report(result, out_dir, video=False, steps_total=scenario.gait.steps)
    if (stop.requested or stopped_holding) and code != EXIT_INTERRUPTED:
        print(f"{PROG}: interrupted; the outputs in {out_dir} are complete", file=sys.stderr)
        return EXIT_INTERRUPTED
    return code


def add_view_command(sub, error: ErrorFn) -> None:
    """Add the ``view`` parser to the subparsers ``sub``."""
    view = sub.add_parser("view", help="watch a scenario live in MuJoCo's viewer; push the robot with the mouse",
                          description="Run a scenario in MuJoCo's interactive viewer, paced to real time: the "
                          "support polygon (yellow), desired CoM (green), desired CoP (red) and measured CoP (blue) "
                          "are drawn; double-click a body, then Ctrl + right-drag to push it. The outputs of run "
                          "are written when the window closes. Needs a display (else exit 2: use run --video).")
    view.add_argument("scenario", nargs="?", default="level", metavar="SCENARIO",
                      help="a shipped scenario name or the path of a .toml file (default: level)")
    view.add_argument("--speed", type=float, default=1.0, metavar="X",
                      help="simulated seconds per wall-clock second (default 1: real time; 0.25 slows it down)")
    view.add_argument("--duration", type=float, default=None, metavar="S",
                      help="end the run and close the window at this simulated time [s] (default: at the "
                      "scenario's end, then the window stays open until closed)")
    view.add_argument("--steps", type=int, default=None, metavar="N", help="override gait.steps")
    view.add_argument("--out", default=None, metavar="DIR",
                      help="output directory (default: runs/<scenario>-<YYYYmmdd-HHMMSS>/)")
    view.set_defaults(func=lambda args: cmd_view(args, error))
