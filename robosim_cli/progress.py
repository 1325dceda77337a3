"""A progress line on stderr for long work (batches, sweeps)."""

from __future__ import annotations

import sys
import time


class Progress:
    """A progress line on stderr, only for a terminal and work longer than a second."""

    def __init__(self, total: int, label: str, unit: str | None = None) -> None:
        """`unit` ("samples"): count in it and show the rate, units per second."""
        self.total, self.label, self.unit = total, label, unit
        self.start = time.perf_counter()
        self.shown = False
        self.enabled = sys.stderr.isatty()

    def __call__(self, done: int) -> None:
        elapsed = time.perf_counter() - self.start
        if not self.enabled or (elapsed < 1.0 and not self.shown):
            return
        self.shown = True
        pct = 100 * done / max(1, self.total)
        if self.unit is None:
            sys.stderr.write(f"\r{self.label}: {done}/{self.total} ({pct:3.0f}%) {elapsed:5.1f} s")
        else:
            rate = done / elapsed if elapsed > 0 else 0.0
            sys.stderr.write(
                f"\r{self.label}: {done}/{self.total} {self.unit} ({pct:3.0f}%) "
                f"{rate:,.0f} {self.unit}/s {elapsed:5.1f} s"
            )
        if done >= self.total:
            sys.stderr.write("\n")
        sys.stderr.flush()
