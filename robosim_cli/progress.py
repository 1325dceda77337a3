"""A progress line on stderr for long work (batches, sweeps)."""

from __future__ import annotations

import sys
import time


class Progress:
    """A progress line on stderr, only for a terminal and work longer than a second."""

    def __init__(self, total: int, label: str) -> None:
        self.total, self.label = total, label
        self.start = time.perf_counter()
        self.shown = False
        self.enabled = sys.stderr.isatty()

    def __call__(self, done: int) -> None:
        elapsed = time.perf_counter() - self.start
        if not self.enabled or (elapsed < 1.0 and not self.shown):
            return
        self.shown = True
        pct = 100 * done / max(1, self.total)
        sys.stderr.write(f"\r{self.label}: {done}/{self.total} ({pct:3.0f}%) {elapsed:5.1f} s")
        if done >= self.total:
            sys.stderr.write("\n")
        sys.stderr.flush()
