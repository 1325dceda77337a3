"""Benchmark: drawing the paper's figure, this tree against an older commit's, same run.

    python bench/bench_render.py [--old REF] [--runs 3]

For robots/paper_robot.lsp (three poses, with --labels) and talos_full_v2 (one
pose), the robot is loaded and posed once, then `figure_png` (projection,
rasterising or sorting, matplotlib, PNG) is timed `--runs` times in the same
process; best and median are printed. The old renderer runs from `git archive
REF robosim_cli` unpacked in a temporary folder (default REF: the last commit
before the z-buffer renderer, the painter's algorithm), with the same Python.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
OLD_REF = "bd98949"  # the painter's algorithm

SCRIPT = """
import statistics, sys, time
from robosim_cli.cli.options import load
from robosim_cli.drawing.figure import figure_rows
from robosim_cli.drawing.render import figure_png

source, runs, labels = sys.argv[1], int(sys.argv[2]), sys.argv[3] == "1"
poses = [{}, {"arm1": 45.0}, {"arm4": 60.0}] if source.endswith(".lsp") else [{}]
src, kin = load(source, None)
rows = figure_rows(src, kin, {}, [(None, p) for p in poses], True, True, 48, None, None,
                   lambda _m: None)
times = []
for _ in range(runs):
    t = time.perf_counter()
    figure_png(rows, labels=labels, title=src.name)
    times.append(time.perf_counter() - t)
print(f"{min(times):.3f} {statistics.median(times):.3f}")
"""

CASES = (
    ("robots/paper_robot.lsp, 3 poses, --labels", str(REPO / "robots" / "paper_robot.lsp"), "1"),
    ("talos_full_v2, 1 pose", "talos_full_v2", "0"),
)


def _time(tree: Path, source: str, runs: int, labels: str) -> tuple[float, float]:
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT, source, str(runs), labels],
        env={"PYTHONPATH": str(tree), "PATH": "/usr/bin:/bin", "MPLBACKEND": "Agg"},
        cwd=tree,
        capture_output=True,
        text=True,
        check=True,
    )
    best, median = out.stdout.split()
    return float(best), float(median)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", default=OLD_REF, help="the commit of the renderer to compare with")
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp)
        archive = subprocess.run(
            ["git", "-C", str(REPO), "archive", args.old, "robosim_cli"],
            capture_output=True,
            check=True,
        ).stdout
        subprocess.run(["tar", "-x", "-C", str(old)], input=archive, check=True)
        print(f"figure_png, best / median of {args.runs} (s)")
        for name, source, labels in CASES:
            b_old, m_old = _time(old, source, args.runs, labels)
            b_new, m_new = _time(REPO, source, args.runs, labels)
            print(
                f"{name}: painter's ({args.old}) {b_old:.3f} / {m_old:.3f}; "
                f"z-buffer (this tree) {b_new:.3f} / {m_new:.3f}"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
