"""Start-up: how long the commands a user types most take, whole processes.

    python bench/bench_startup.py [--runs 10]

Figures (best of --runs, median shown too):
  1. `robosim --help`                                      target < 0.15 s
  2. `robosim fk robots/paper_robot.lsp --joint arm1=45`   target < 0.5 s
  3. `robosim compile robots/paper_robot.lsp -o -`         shown, and that it imports
     neither Pinocchio nor trimesh (checked in a separate run, not timed)
Beside them, as the anchor of the same run: `python -c pass` (the interpreter alone).

    python bench/bench_startup.py --against REV

times `--help` and the fk command of this checkout and of git revision REV (a
temporary worktree) side by side, runs interleaved (old, new, old, new...) so a
busy machine slows both alike; both as `python -m robosim_cli.cli` with
PYTHONPATH at the code. Target: the checkout no slower than REV (best of runs,
within 5 % for the noise of a shared machine).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from common import Timing, print_summary, robosim_command, row, time_runs  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
HELP_MAX_S = 0.15
FK_MAX_S = 0.5

IMPORT_CHECK = """
import sys
from robosim_cli.cli import cli
try:
    cli(["compile", sys.argv[1], "-o", "-"], standalone_mode=False)
finally:
    print(sorted(m for m in ("pinocchio", "trimesh") if m in sys.modules), file=sys.stderr)
"""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--runs", type=int, default=10, help="timed runs per figure (default 10)")
    ap.add_argument("--against", metavar="REV", help="compare with git revision REV, side by side")
    args = ap.parse_args()
    if args.against:
        return against(args.against, args.runs)
    robosim = robosim_command()
    program = str(ROOT / "robots" / "paper_robot.lsp")

    python = time_runs([sys.executable, "-c", "pass"], args.runs)
    print(f"python -c pass: {python}")
    helps = time_runs([*robosim, "--help"], args.runs)
    print(f"robosim --help: {helps}")
    fk = time_runs([*robosim, "fk", program, "--joint", "arm1=45"], args.runs)
    print(f"robosim fk robots/paper_robot.lsp --joint arm1=45: {fk}")
    comp = time_runs([*robosim, "compile", program, "-o", "-"], args.runs)
    print(f"robosim compile robots/paper_robot.lsp -o -: {comp}")
    proc = subprocess.run(
        [sys.executable, "-c", IMPORT_CHECK, program], capture_output=True, text=True, check=True
    )
    heavy = proc.stderr.strip().splitlines()[-1]
    print(f"heavy libraries loaded by compile: {heavy}")

    rows = [
        row("python -c pass (anchor)", f"{python.best:.3f} s"),
        row("robosim --help", f"{helps.best:.3f} s", f"< {HELP_MAX_S} s", helps.best < HELP_MAX_S),
        row(
            "robosim fk robots/paper_robot.lsp --joint arm1=45",
            f"{fk.best:.3f} s",
            f"< {FK_MAX_S} s",
            fk.best < FK_MAX_S,
        ),
        row("robosim compile robots/paper_robot.lsp -o -", f"{comp.best:.3f} s"),
        row("compile imports pinocchio/trimesh", heavy, "[]", heavy == "[]"),
    ]
    return print_summary(f"best of {args.runs} whole runs", rows)


SLACK = 1.05  # a shared machine's noise between two best-of-N figures


def _timed(code: Path, argv: list[str]) -> float:
    env = {**os.environ, "PYTHONPATH": str(code)}
    cmd = [sys.executable, "-m", "robosim_cli.cli", *argv]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, cwd=ROOT, stdin=subprocess.DEVNULL, capture_output=True)
    elapsed = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} (code {code}) failed: {proc.stderr.decode()[-2000:]}")
    return elapsed


def against(rev: str, runs: int) -> int:
    """--help and fk of this checkout and of `rev`, interleaved, best of `runs`."""
    program = str(ROOT / "robots" / "paper_robot.lsp")
    commands = {
        "robosim --help": ["--help"],
        "robosim fk robots/paper_robot.lsp --joint arm1=45": ["fk", program, "--joint", "arm1=45"],
    }
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp) / "old"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(old), rev],
                       check=True, capture_output=True)  # fmt: skip
        try:
            rows = []
            for name, argv in commands.items():
                times: dict[str, list[float]] = {"old": [], "new": []}
                for code in (old, ROOT):  # once each, untimed: the byte-code caches
                    _timed(code, argv)
                for _ in range(runs):
                    times["old"].append(_timed(old, argv))
                    times["new"].append(_timed(ROOT, argv))
                a, b = Timing(times["old"]), Timing(times["new"])
                print(f"{name}: {rev} {a}; this checkout {b}")
                ratio = b.best / a.best
                rows.append(
                    row(f"{name}: new / {rev}", f"{ratio:.3f}", f"<= {SLACK}", ratio <= SLACK)
                )
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)],
                           check=False, capture_output=True)  # fmt: skip
    return print_summary(f"best of {runs} whole runs each, interleaved", rows)


if __name__ == "__main__":
    raise SystemExit(main())
