"""Whether the optional example-robot-data (the extra ``robots``) is installed: it ships model files
only, so there is no Python module to importorskip."""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, distribution


def has_robot_data() -> bool:
    """True when the distribution example-robot-data is installed."""
    try:
        distribution("example-robot-data")
    except PackageNotFoundError:
        return False
    return True
