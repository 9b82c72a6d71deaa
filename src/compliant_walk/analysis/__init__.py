"""Analysis of a run log: format check, metrics and summary, figures.

``write_figures`` is imported lazily, so that using the metrics does not load matplotlib.
"""

from __future__ import annotations

from typing import Any

from compliant_walk.analysis.log_format import OPTIONAL_KEYS, REQUIRED_KEYS, LogFormatError, check_log
from compliant_walk.analysis.metrics import BOARD_METRICS, METRICS, summarize

__all__ = [
    "BOARD_METRICS",
    "METRICS",
    "OPTIONAL_KEYS",
    "REQUIRED_KEYS",
    "LogFormatError",
    "check_log",
    "summarize",
    "write_figures",
]


def __getattr__(name: str) -> Any:
    if name == "write_figures":
        from compliant_walk.analysis.figures import write_figures

        return write_figures
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
