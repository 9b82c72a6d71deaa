"""The study commands of ``compliant-walk``: ``sweep``, ``push-limit``, ``robustness`` and ``tune``.

Each is a thin layer over its module (:mod:`compliant_walk.experiments.sweep`,
:mod:`compliant_walk.experiments.push_limit`, :mod:`compliant_walk.experiments.robustness`,
:mod:`compliant_walk.experiments.tune`);
:func:`add_study_commands` adds their parsers to the program's (``compliant_walk.cli``),
which passes in how a bad-input message is printed (``error`` returns the exit code 2).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from compliant_walk.errors import EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK, ConfigError, ErrorFn

PROG = "compliant-walk"


def _check_ray(args: argparse.Namespace) -> None:
    """With --ray: Ray installed and the address answering, before any output is made."""
    if args.ray is not None:
        from compliant_walk.experiments.sweep.executor import check_ray_address

        check_ray_address(args.ray or None)


def cmd_sweep(args: argparse.Namespace, error: ErrorFn) -> int:
    """Run a sweep file; see :mod:`compliant_walk.experiments.sweep.runner` for exit codes."""
    from compliant_walk.experiments.sweep.runner import print_outcome, run_sweep_file
    from compliant_walk.outputs.run_files import chosen_out_dir

    if args.workers is not None and args.workers < 1:
        return error(f"--workers {args.workers}: expected an integer >= 1")
    try:
        _check_ray(args)
        out_dir = chosen_out_dir(args.out, "sweep-" + Path(args.sweep).stem)
    except ConfigError as err:
        return error(str(err))
    try:
        outcome = run_sweep_file(args.sweep, out_dir, workers=args.workers, use_ray=args.ray is not None,
                                 ray_address=args.ray or None, resume=args.resume)
    except ConfigError as err:
        return error(str(err))
    print_outcome(outcome)
    if outcome.interrupted:
        print(f"{PROG}: interrupted; the finished runs are in {out_dir / 'results.csv'} (--resume continues)",
              file=sys.stderr)
    return outcome.exit_code


def cmd_push_limit(args: argparse.Namespace, error: ErrorFn) -> int:
    """Bisect the largest survived push; print it beside its capture-point bound; write JSON (and a plot)."""
    from compliant_walk.experiments.push_limit import PushDirection, PushPhase, push_limits
    from compliant_walk.experiments.push_report import write_limits
    from compliant_walk.outputs.run_files import chosen_out_dir

    if not 0.0 < args.duration <= 5.0:
        return error(f"--duration {args.duration}: expected a time in (0, 5] s")
    if args.depth < 0 or args.depth > 20:
        return error(f"--depth {args.depth}: expected an integer in [0, 20]")
    if args.workers < 1:
        return error(f"--workers {args.workers}: expected an integer >= 1")
    try:
        out_dir = chosen_out_dir(args.out, "push-limit")
    except ConfigError as err:
        return error(str(err))
    cases = ([(p, d) for p in PushPhase for d in PushDirection if not (args.known_push and p is PushPhase.STANDING)]
             if args.all else [(PushPhase(args.phase), PushDirection(args.direction))])
    limits: list = []

    def show(limit) -> None:
        limits.append(limit)
        print(limit.line(), flush=True)

    try:
        recovery = None if args.step_recovery is None else args.step_recovery == "on"
        limits = push_limits(cases, args.scenario, args.duration, args.depth, args.workers, show, recovery,
                             args.known_push)
    except ConfigError as err:
        return error(str(err))
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        if limits:
            write_limits(limits, out_dir, plot=args.all)
        return EXIT_INTERRUPTED
    path = write_limits(limits, out_dir, plot=args.all)
    print(f"wrote {path}" + (f" and {out_dir / 'push_limits.png'}" if args.all else ""))
    return EXIT_OK


def cmd_robustness(args: argparse.Namespace, error: ErrorFn) -> int:
    """Single-factor limits and randomised runs; robustness.md (see experiments/robustness/suite.py)."""
    from compliant_walk.experiments.robustness.suite import SuiteOptions, run_suite
    from compliant_walk.outputs.run_files import chosen_out_dir

    for name, value, lo in (("--runs", args.runs, 1), ("--workers", args.workers, 1), ("--depth", args.depth, 0),
                            ("--limit-seeds", args.limit_seeds, 1), ("--steps", args.steps, 1)):
        if value is not None and value < lo:
            return error(f"{name} {value}: expected an integer >= {lo}")
    try:
        _check_ray(args)
        out_dir = chosen_out_dir(args.out, "robustness")
    except ConfigError as err:
        return error(str(err))
    scenarios = tuple(args.scenarios.split(",")) if args.scenarios else None
    opts = SuiteOptions(out_dir=out_dir, runs=args.runs, workers=args.workers, use_ray=args.ray is not None,
                        ray_address=args.ray or None, depth=args.depth, limit_seeds=args.limit_seeds,
                        steps=args.steps, scenarios=scenarios, set_name=args.set_name,
                        factors=tuple(args.factors.split(",")) if args.factors else None,
                        ideal_actuator=args.ideal_actuator)
    try:
        _, outcomes, interrupted = run_suite(opts)
    except ConfigError as err:
        return error(str(err))
    print(f"outputs: {out_dir / 'robustness.md'}")
    if interrupted:
        print(f"{PROG}: interrupted; robustness.md covers what ran", file=sys.stderr)
        return EXIT_INTERRUPTED
    return EXIT_FAILED if any(o.errors for o in outcomes) else EXIT_OK


def cmd_tune(args: argparse.Namespace, error: ErrorFn) -> int:
    """CMA-ES over [controller] gains on a scenario suite (see experiments/tune/search.py)."""
    from compliant_walk.experiments.sweep.runner import default_workers
    from compliant_walk.experiments.tune.report import write_plot, write_report, write_tuned
    from compliant_walk.experiments.tune.search import TuneOptions, Tuner, print_line
    from compliant_walk.outputs.run_files import chosen_out_dir, prepare_out_dir
    from compliant_walk.sim.interrupts import deferred_interrupts

    try:
        out_dir = chosen_out_dir(args.out, "tune-" + "-".join(Path(s).stem for s in args.scenarios)[:60])
        opts = TuneOptions(scenarios=tuple(args.scenarios), out_dir=out_dir,
                           gains=tuple(g for g in (args.gains or "").split(",") if g), bounds=tuple(args.bound or ()),
                           budget=args.budget, popsize=args.popsize, seed=args.seed, sigma=args.sigma, steps=args.steps,
                           workers=default_workers() if args.workers is None else args.workers, use_ray=args.ray is not None,
                           ray_address=args.ray or None, resume=args.resume)
        tuner = Tuner(opts, say=print_line)
    except ConfigError as err:
        return error(str(err))
    try:
        prepare_out_dir(out_dir)
    except OSError as err:
        return error(f"--out {out_dir}: cannot write there ({err.strerror or err}); choose another directory")
    try:
        outcome = tuner.run()
    except ConfigError as err:  # the settings of a resumed tuning differ, or its log does not match
        return error(str(err))
    with deferred_interrupts() as stop:
        write_tuned(outcome, out_dir)
        report = write_report(outcome, out_dir, tuner.objective, args.budget, args.seed)
        write_plot(outcome, out_dir)
    best, before = outcome.best, outcome.evaluations[0] if outcome.evaluations else None
    print(f"outputs: {report}")
    if best is not None and before is not None and before.cost is not None:
        print(f"  score {before.cost:.4g} with the suite's own gains, {best.cost:.4g} with the best "
              f"(evaluation {best.number} of {len(outcome.scored)} scored)")
    if outcome.interrupted or stop.requested:
        print(f"{PROG}: interrupted; every finished run is in {out_dir / 'evaluations.jsonl'} (--resume continues)",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    return EXIT_FAILED if outcome.errors else EXIT_OK


def add_study_commands(sub, error: ErrorFn) -> None:
    """Add the ``sweep``, ``push-limit``, ``robustness`` and ``tune`` parsers to the subparsers ``sub``."""
    sw = sub.add_parser("sweep", help="many runs of a scenario over grids and random draws of its keys",
                        description="Run the sweep file SWEEP.toml: results.csv (a row per run, written as runs "
                        "finish), sweep.md (success rates, 95 %% Wilson intervals, plots). Exit 0: every run has a "
                        "row; 1: a run raised an error; 2: bad input; 130: interrupted (--resume continues).")
    sw.add_argument("sweep", metavar="SWEEP.toml", help="the sweep file")
    sw.add_argument("--workers", type=int, default=None, metavar="N", help="parallel runs (default: the CPU count)")
    sw.add_argument("--ray", nargs="?", const="", default=None, metavar="ADDRESS",
                    help="run on Ray: alone, a new local Ray; with ADDRESS, join that cluster (needs the sweep extra); "
                    "write it after SWEEP.toml, or as --ray=ADDRESS")
    sw.add_argument("--out", default=None, metavar="DIR", help="output directory (default: runs/sweep-<name>-<time>/)")
    sw.add_argument("--resume", action="store_true", help="continue the sweep in --out DIR, skipping finished runs")
    sw.set_defaults(func=lambda args: cmd_sweep(args, error))
    pl = sub.add_parser("push-limit", help="the largest survived push, against the capture-point bound m omega d",
                        description="Bisect the largest impulse [N s] of a push on the trunk the robot survives "
                        "(no fall for 2 s after), beside the capture-point bound m*omega*d of the support at the "
                        "push; writes DIR/push_limits.json (and push_limits.png with --all).")
    pl.add_argument("scenario", nargs="?", default="level", metavar="SCENARIO",
                    help="the walk pushed in double or single support (default: level); standing pushes `stand`")
    pl.add_argument("--phase", choices=("standing", "double", "single", "first-double", "first-single",
                                          "closing-single", "closing-double"), default="standing",
                    help="standing (pushes `stand`), or the middle of the walk's second double or single support, "
                    "its first ones, its closing step's single support or its closing double support")
    pl.add_argument("--direction", choices=("forward", "backward", "left", "right"), default="forward")
    pl.add_argument("--duration", type=float, default=0.1, metavar="S", help="push duration [s] (default 0.1)")
    pl.add_argument("--depth", type=int, default=6, metavar="N", help="bisection halvings (default 6)")
    pl.add_argument("--all", action="store_true", help="every phase and direction, and push_limits.png")
    pl.add_argument("--step-recovery", choices=("on", "off"), default=None,
                    help="set the walk's [controller] step_recovery (dynamic gait; default: the scenario's)")
    pl.add_argument("--known-push", action="store_true",
                    help="tell the controller each push's force ([[push]] known = true; dynamic gait, no standing "
                    "cases): the upper bound of what a push observer could give, not the controller's own limit")
    pl.add_argument("--workers", type=int, default=1, metavar="N", help="cases in parallel with --all (default 1)")
    pl.add_argument("--out", default=None, metavar="DIR", help="output directory (default: runs/push-limit-<time>/)")
    pl.set_defaults(func=lambda args: cmd_push_limit(args, error))
    rb = sub.add_parser("robustness", help="single-factor limits and randomised runs under model error, noise, lag",
                        description="The robustness suite: with --set half (default) the limit of each factor alone "
                        "(bisection on level), then level, rocker-across, step-up, step-down, dynamic and "
                        "rocker-across-dynamic with every factor drawn at once within half of its range; with --set "
                        "hardware level, rocker-across, step-down and dynamic with every imperfection of a real robot "
                        "drawn at once over its hardware range, the controller told the middle of the actuator's "
                        "ranges (40 Hz, 2 + 2 ms, 1.5 N m of joint friction; experiments/robustness/sets.py). Writes "
                        "DIR/robustness.md, limits.csv and a sweep per scenario.")
    rb.add_argument("--runs", type=int, default=100, metavar="N", help="randomised runs per scenario (default 100)")
    rb.add_argument("--workers", type=int, default=None, metavar="N", help="parallel runs (default: the CPU count)")
    rb.add_argument("--ray", nargs="?", const="", default=None, metavar="ADDRESS",
                    help="run on Ray: alone, a new local Ray; with ADDRESS, join that cluster")
    rb.add_argument("--out", default=None, metavar="DIR", help="output directory (default: runs/robustness-<time>/)")
    rb.add_argument("--depth", type=int, default=5, metavar="N", help="bisection halvings per factor (default 5)")
    rb.add_argument("--limit-seeds", type=int, default=2, metavar="N",
                    help="runs (noise seeds) per bisection value; a value walks when all do (default 2)")
    rb.add_argument("--steps", type=int, default=None, metavar="N", help="override gait.steps of every walk")
    rb.add_argument("--scenarios", default=None, metavar="A,B",
                    help="comma-separated scenarios of the randomised runs (default: the set's)")
    rb.add_argument("--set", dest="set_name", choices=("half", "hardware"), default="half",
                    help="the randomised set: half of each factor's range after the limits (default), or every "
                    "hardware imperfection at once, no limits")
    rb.add_argument("--ideal-actuator", action="store_true",
                    help="tell the controller no actuator (the ideal one), where the set tells it the nominal")
    rb.add_argument("--factors", default=None, metavar="A,B",
                    help='comma-separated factor names to bisect, e.g. "mass low,friction" (default: all)')
    rb.set_defaults(func=lambda args: cmd_robustness(args, error))
    tu = sub.add_parser("tune", help="CMA-ES over [controller] gains, scored on a suite of scenarios",
                        description="Tune named [controller] gains with CMA-ES on the scenarios given: each candidate "
                        "runs every scenario (on the sweep executor) and scores the mean of their costs (a fall "
                        "dominates, then CoM error, torque jumps, foot slip). Writes DIR/tuned-<scenario>.toml, "
                        "tune.md (before / after), tune.png (progress) and evaluations.jsonl (every run; --resume "
                        "continues from it). Exit 0: done; 1: a run raised an error; 2: bad input; 130: interrupted.")
    tu.add_argument("scenarios", nargs="+", metavar="SCENARIO", help="shipped scenario names or .toml paths")
    tu.add_argument("--gains", default=None, metavar="A,B",
                    help="comma-separated [controller] keys to tune, a vector's component as swing_kp[3] "
                    "(default: com_kp_xy,com_kd_xy,com_ki_xy,base_kp_nm_rad,base_kd_nms_rad)")
    tu.add_argument("--bound", action="append", default=None, metavar="KEY=LO:HI",
                    help="bounds of one tuned gain (repeat for others; default: half to twice its value)")
    tu.add_argument("--budget", type=int, default=40, metavar="N",
                    help="candidate gain sets to evaluate, rounded up to whole generations (default 40)")
    tu.add_argument("--popsize", type=int, default=None, metavar="N",
                    help="candidates per generation (default: CMA-ES's 4 + 3 ln(number of gains))")
    tu.add_argument("--seed", type=int, default=0, metavar="N", help="CMA-ES's seed (default 0)")
    tu.add_argument("--sigma", type=float, default=0.25, metavar="S",
                    help="CMA-ES's initial step, as a fraction of each gain's span (default 0.25)")
    tu.add_argument("--steps", type=int, default=None, metavar="N", help="override gait.steps of every scenario")
    tu.add_argument("--workers", type=int, default=None, metavar="N", help="parallel runs (default: the CPU count)")
    tu.add_argument("--ray", nargs="?", const="", default=None, metavar="ADDRESS",
                    help="run on Ray: alone, a new local Ray; with ADDRESS, join that cluster (needs the sweep extra)")
    tu.add_argument("--out", default=None, metavar="DIR", help="output directory (default: runs/tune-<scenarios>-<time>/)")
    tu.add_argument("--resume", action="store_true", help="continue the tuning in --out DIR from its evaluations.jsonl")
    tu.set_defaults(func=lambda args: cmd_tune(args, error))
