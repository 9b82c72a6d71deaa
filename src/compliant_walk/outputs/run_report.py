"""The end of a run on the command line: write its outputs, say how it went, pick the exit code.

Shared by ``compliant-walk run`` and ``compliant-walk view`` (see ``compliant_walk.cli``).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from compliant_walk.errors import EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK
from compliant_walk.outputs.console import print_summary
from compliant_walk.outputs.run_files import WritingInterrupted, write_run

PROG = "compliant-walk"


def write_and_report(result: Any, out_dir: Path, *, video: bool, steps_total: int) -> int:
    """Write a simulated run's outputs into ``out_dir``, print its summary, return the exit
    code: 0 no fall, 1 a fall, a failed run or outputs that cannot be written, 130 interrupted."""
    try:
        write_run(result, out_dir, video=video)
    except WritingInterrupted as err:
        print(f"{PROG}: interrupted while writing the outputs; complete in {out_dir}: "
              f"{', '.join(err.written) or 'nothing'}", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OSError as err:
        print(f"{PROG}: error: cannot write the outputs to {out_dir}: {err}", file=sys.stderr)
        return EXIT_FAILED
    print_summary(out_dir, steps_total)
    if result.interrupted:
        print(f"{PROG}: interrupted at t = {result.sim_time:.2f} s; the outputs of what ran are written",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    if result.error:
        print(f"{PROG}: the run failed: {result.error}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_FAILED if result.fell else EXIT_OK
