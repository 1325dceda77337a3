"""Where a local Dask cluster starts to pay for `robosim workspace`: whole
processes with --workers 1 and --workers 2, alternately, at growing N, in the
same run (ur5_robot, frame tool0, voxel 0.05 m).

    python bench/bench_workspace_engine.py [--runs 2] [--sizes 5e5,1e6,2e6,4e6,8e6]

For each N: the best wall time of each engine, and which is faster. The
default engine (no --workers) stays in this process for runs it estimates
under CLUSTER_PAYS_AFTER seconds (robosim_cli/cli/workspace.py); the crossing
printed here is what that constant should be near: the one-process time at
the smallest N where two workers win. Exit status 0 (a measurement, no target).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import robosim_command, run, workdir

from robosim_cli.cli.workspace import CLUSTER_PAYS_AFTER


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=2)
    ap.add_argument("--sizes", default="5e5,1e6,2e6,4e6,8e6")
    args = ap.parse_args()
    sizes = [int(float(s)) for s in args.sizes.split(",")]
    base = [*robosim_command(), "workspace", "ur5_robot", "--frame", "tool0", "--voxel", "0.05"]
    crossing = None
    print(f"{'samples':>10}  {'1 worker (s)':>12}  {'2 workers (s)':>13}  faster")
    with workdir("bench-ws-engine", False) as tmp:
        for n in sizes:
            best = {1: float("inf"), 2: float("inf")}
            for _ in range(args.runs):
                for k in (1, 2):
                    elapsed, _ = run([*base, "--samples", str(n), "--workers", str(k)], tmp)
                    best[k] = min(best[k], elapsed)
            faster = "2 workers" if best[2] < best[1] else "1 worker"
            if best[2] < best[1] and crossing is None:
                crossing = (n, best[1])
            print(f"{n:>10}  {best[1]:>12.2f}  {best[2]:>13.2f}  {faster}")
    if crossing is None:
        print("two workers never won at these sizes")
    else:
        print(
            f"two workers win from {crossing[0]:,} samples, where one process takes "
            f"{crossing[1]:.1f} s (the default's threshold: {CLUSTER_PAYS_AFTER:g} s of run)"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
