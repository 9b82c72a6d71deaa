"""Exception tree of compliant-walk.

Every error the package raises on purpose derives from :class:`CompliantWalkError`,
so a caller can catch one class. Errors about user input name where the bad value
came from (file, key) and what would have been valid.
"""

from __future__ import annotations

from collections.abc import Callable

#: Exit codes of the ``compliant-walk`` commands: done; failed (or the robot fell); bad input
#: (nothing written); interrupted by Ctrl-C (what ran is written).
EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130
#: A command's bad-input report: prints the message, returns the exit code (EXIT_BAD_INPUT).
ErrorFn = Callable[[str], int]


class CompliantWalkError(Exception):
    """Base class of all errors raised by compliant-walk."""


class ConfigError(CompliantWalkError):
    """A parameter is missing, unknown, of the wrong type or out of range.

    Attributes:
        key: dotted key of the offending value (``"gait.step_length"``), or ``None``.
        source: file the value came from, or ``None`` when built in Python.
    """

    def __init__(self, message: str, *, key: str | None = None, source: str | None = None):
        self.key = key
        self.source = source
        self.detail = message
        where = []
        if source:
            where.append(str(source))
        if key:
            where.append(f"key '{key}'")
        prefix = ": ".join(where)
        super().__init__(f"{prefix}: {message}" if prefix else message)


class UnknownScenarioError(ConfigError):
    """A scenario name is neither shipped nor an existing TOML path."""


class ModelError(CompliantWalkError):
    """The robot model lacks a frame, joint or sensor the code needs."""


class SolverError(CompliantWalkError):
    """The force-distribution QP backend failed; wraps the backend's own status."""
