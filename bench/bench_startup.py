"""Start-up: how long the commands a user types most take, whole processes.

    python bench/bench_startup.py [--runs 10]

Figures (best of --runs, median shown too):
  1. `robosim --help`                                      target < 0.15 s
  2. `robosim fk robots/paper_robot.lsp --joint arm1=45`   target < 0.5 s
  3. `robosim compile robots/paper_robot.lsp -o -`         shown, and that it imports
     neither Pinocchio nor trimesh (checked in a separate run, not timed)
Beside them, as the anchor of the same run: `python -c pass` (the interpreter alone).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from common import print_summary, robosim_command, row, time_runs  # noqa: E402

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
    args = ap.parse_args()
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


if __name__ == "__main__":
    raise SystemExit(main())
