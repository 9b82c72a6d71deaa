"""A progress bar for a sweep on a terminal: tqdm when installed, else one rewritten line."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """Counts finished runs (and failures) out of ``total``; silent when not on a terminal."""

    def __init__(self, total: int, done: int = 0, stream: TextIO | None = None, enabled: bool | None = None):
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.total, self.done, self.failed = total, done, 0
        self.t0 = time.perf_counter()
        self._bar = None
        if self.enabled:
            try:
                from tqdm import tqdm

                self._bar = tqdm(total=total, initial=done, file=self.stream, unit="run", dynamic_ncols=True)
            except ImportError:
                self._bar = None

    def update(self, success: bool) -> None:
        self.done += 1
        self.failed += not success
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.set_postfix_str(f"not walking {self.failed}", refresh=False)
            self._bar.update(1)
        else:
            rate = self.done / max(time.perf_counter() - self.t0, 1e-9) * 60.0
            self.stream.write(f"\r  runs {self.done}/{self.total}  not walking {self.failed}  {rate:.1f} runs/min  ")
            self.stream.flush()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
        elif self.enabled:
            self.stream.write("\n")
            self.stream.flush()
