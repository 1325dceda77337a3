"""Helpers shared by the benchmark scripts in this folder.

The scripts import it with `from common import ...`. Each one puts its own folder at the front
of sys.path first: Python does that by itself for `python bench/NAME.py` (from any working
directory), but not under `python -P` / PYTHONSAFEPATH, nor when the file is loaded some other
way (runpy, importlib).

Pieces:
  - finding executables: next to sys.executable first, then PATH; robosim falls back to
    `sys.executable -m robosim_cli.cli`;
  - running and timing whole subprocesses: `run`, `time_runs`, `Timing` (best and median),
    `RunFailed`;
  - `workdir`: a temporary folder for generated inputs, kept when a run fails;
  - the summary table: `row` builds a (figure, measured, target, result) row, `print_summary`
    prints the table and the verdict and returns the exit status.
"""

from __future__ import annotations

import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

# -- finding the tools ------------------------------------------------------------


def find_executable(name: str) -> str | None:
    """`name` next to sys.executable first (no pyenv shim in between), else PATH."""
    beside = Path(sys.executable).parent / name
    if beside.is_file() and os.access(beside, os.X_OK):
        return str(beside)
    return shutil.which(name)


def robosim_command() -> list[str]:
    """The robosim console script; without one, the same CLI through this interpreter."""
    exe = find_executable("robosim")
    if exe:
        return [exe]
    return [sys.executable, "-m", "robosim_cli.cli"]


# -- running and timing ----------------------------------------------------------------


class RunFailed(Exception):
    def __init__(self, cmd: list[str], proc: subprocess.CompletedProcess) -> None:
        self.cmd = cmd
        self.proc = proc
        super().__init__(
            f"command failed (exit {proc.returncode}): {' '.join(cmd)}\n"
            f"--- stderr (last 3000 chars) ---\n{proc.stderr[-3000:].strip()}\n"
            f"--- stdout (first 2000 chars) ---\n{proc.stdout[:2000].strip()}"
        )


def run(cmd: list[str], cwd: Path | None = None) -> tuple[float, subprocess.CompletedProcess]:
    """Wall time of one whole run of `cmd` and its result; RunFailed on a non-zero exit.

    cwd None means this process's working directory. stdin is /dev/null so that a command
    that reads it fails at once instead of waiting inside the timing.
    """
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, stdin=subprocess.DEVNULL, capture_output=True, text=True)
    elapsed = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RunFailed(cmd, proc)
    return elapsed, proc


class Timing:
    def __init__(self, times: list[float]) -> None:
        self.times = times
        self.best = min(times)
        self.median = statistics.median(times)

    def __str__(self) -> str:
        return f"best {self.best:.3f} s, median {self.median:.3f} s (of {len(self.times)})"


def time_runs(cmd: list[str], runs: int, cwd: Path | None = None) -> Timing:
    """`runs` whole runs of `cmd`, one after another."""
    return Timing([run(cmd, cwd)[0] for _ in range(runs)])


# -- the summary table -----------------------------------------------------------------


def row(figure: str, measured: str, target: str = "-", ok: bool | None = None):
    """A summary row; ok None is a figure shown for information, with no target."""
    return (figure, measured, target, "-" if ok is None else "PASS" if ok else "FAIL")


def print_summary(note: str, rows: list[tuple[str, str, str, str]]) -> int:
    """Print `== summary (note) ==`, the table and the verdict; return the exit status.

    Rows are (figure, measured, target, result); a result of "FAIL" is a missed target, any
    other ("PASS", "-", "SKIP") is not. 0 when no target was missed, 1 otherwise.
    """
    print(f"== summary ({note}) ==")
    header = ("figure", "measured", "target", "result")
    w = [max(len(r[i]) for r in [header, *rows]) for i in range(4)]
    print("  " + "  ".join(h.ljust(w[i]) for i, h in enumerate(header)))
    print("  " + "  ".join("-" * w[i] for i in range(4)))
    for r in rows:
        print("  " + "  ".join(c.ljust(w[i]) for i, c in enumerate(r)).rstrip())
    failed = [r[0] for r in rows if r[3] == "FAIL"]
    print()
    print(
        "ALL TARGETS MET" if not failed else f"{len(failed)} target(s) missed: {', '.join(failed)}"
    )
    return 1 if failed else 0


# -- the working folder -------------------------------------------------------------


@contextmanager
def workdir(prefix: str, keep: bool) -> Iterator[Path]:
    """A temporary folder for generated inputs. A failed run (RunFailed) ends the script
    with exit status 2 and keeps the folder, so the inputs can be looked at."""
    ctx = tempfile.TemporaryDirectory(prefix=prefix)
    tmp = Path(ctx.name)
    try:
        yield tmp
    except RunFailed as exc:
        print(f"\nERROR: {exc}", file=sys.stderr)
        print(f"inputs kept in {tmp} (not deleted)", file=sys.stderr)
        keep = True
        raise SystemExit(2) from None
    finally:
        if keep:
            print(f"(kept temporary directory {tmp})")
        else:
            try:
                ctx.cleanup()
            except OSError:
                pass
