"""``compliant-walk scenarios`` (the shipped scenarios) and ``compliant-walk describe`` (every
scenario key with its default, valid range and meaning)."""

from __future__ import annotations

import argparse

from compliant_walk.errors import EXIT_OK, ConfigError, ErrorFn


def add_scenario_commands(sub, error: ErrorFn) -> None:
    """Add ``scenarios`` and ``describe`` to the ``compliant-walk`` subparsers ``sub``."""
    scen = sub.add_parser("scenarios", help="list the shipped scenarios")
    scen.set_defaults(func=lambda args: cmd_scenarios(args, error))
    desc = sub.add_parser("describe", help="every scenario key with default, valid range and unit")
    desc.set_defaults(func=cmd_describe)


def cmd_scenarios(args: argparse.Namespace, error: ErrorFn) -> int:
    """One line per shipped scenario: name and description."""
    from compliant_walk.robot.description import ROBOT_DATA_PACKAGE
    from compliant_walk.scenarios import load_scenario, shipped_names

    lines = []
    for name in shipped_names():
        try:
            lines.append((name, load_scenario(name).description))
        except ConfigError as err:
            if ROBOT_DATA_PACKAGE not in str(err):
                return error(str(err))
            lines.append((name, "(its robot needs the optional extra: pip install 'compliant-walk[robots]')"))
    width = max((len(name) for name, _ in lines), default=0)
    for name, description in lines:
        print(f"{name:<{width}}  {description}")
    return EXIT_OK


def cmd_describe(args: argparse.Namespace) -> int:
    """Every scenario key with its default, valid range and meaning."""
    from compliant_walk.scenarios import scenario_key_docs

    rows = scenario_key_docs()
    key_w = max(len(r[0]) for r in rows)
    default_w = min(max(len(r[1]) for r in rows), 32)
    print("Scenario file keys (TOML). A file states only what differs from the defaults.")
    print("[[push]] tables state at least start and force.\n")
    section = None
    for key, default, valid, doc in rows:
        head = key.split(".", 1)[0] if "." in key else ""
        if head != section:
            section = head
            print(f"[{head}]" if head else "(top level)")
        print(f"  {key:<{key_w}}  {default:<{default_w}}  {valid}  -- {doc}")
    return EXIT_OK
