"""``compliant-walk bench [SCENARIO] [--steps N] [--json FILE] [--memory]``: the controller's
cost per cycle and per block against the plant's ``mj_step`` (bench/bench.py)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from compliant_walk.errors import EXIT_OK, ConfigError, ErrorFn


def add_bench_command(sub, error: ErrorFn) -> None:
    """Add ``bench`` to the ``compliant-walk`` subparsers ``sub``; ``error`` prints a bad input (exit 2)."""
    bench = sub.add_parser("bench", help="time the controller per cycle and per block against mj_step")
    bench.add_argument("scenario", nargs="?", default="level", metavar="SCENARIO")
    bench.add_argument("--steps", type=int, default=None, metavar="N", help="override gait.steps")
    bench.add_argument("--json", default=None, metavar="FILE", help="also write the results as JSON")
    bench.add_argument("--memory", action="store_true",
                       help="report resident memory at 1 and 10 simulated minutes and the log size (use long-walk)")
    bench.set_defaults(func=lambda args: cmd_bench(args, error))


def cmd_bench(args: argparse.Namespace, error: ErrorFn) -> int:
    """Simulate a scenario, timing every control cycle; print a table, optionally write JSON.

    With ``--memory``: resident memory at 1 and 10 simulated minutes and the log's size instead.
    """
    from compliant_walk.bench.bench import format_table, run_benchmark, run_memory_check
    from compliant_walk.scenarios import load_scenario_with_steps

    try:
        scenario = load_scenario_with_steps(args.scenario, args.steps)
    except ConfigError as err:
        return error(str(err))
    if args.memory:
        bench = run_memory_check(scenario)
        print(json.dumps(bench, indent=2))
    else:
        print(f"benchmarking {scenario.name}: three timed runs, a run with smooth allocation off, then replays "
              "beside the TSID peer and alone ...", file=sys.stderr)
        bench = run_benchmark(scenario)
        print(format_table(bench))
    if args.json:
        Path(args.json).write_text(json.dumps(bench, indent=2) + "\n")
        print(f"\nwrote {args.json}")
    return EXIT_OK
