"""Workspace benchmark: `robosim workspace` in one process and on two Dask workers,
beside a plain Pinocchio loop doing the same work, in the same run.

Run from anywhere:

    python bench/bench_workspace.py [--n 4000000] [--big 10000000] [--runs 2] [--keep]

Figures:
  1. the anchor: a plain single-process Pinocchio loop over seeded random UR5
     configurations (uniform within the limits), per sample
     pin.framesForwardKinematics, pin.computeFrameJacobian (tool0,
     LOCAL_WORLD_ALIGNED), sqrt(det(J_v J_v^T)) and the voxel count in a dict:
     samples per second, in this process, best of --runs;
  2. `robosim workspace ur5_robot --frame tool0 --samples N --voxel 0.05` with
     --workers 1 and --workers 2: samples per second of the whole process
     (start-up, the cluster's start-up, the run) and of the run alone (the
     figure the command prints on stderr), best of --runs, the two commands run
     alternately; and the CPU seconds each whole process used (its workers
     included), a figure the other jobs of a shared machine do not change;
     beside them, the speedup two plain processes (multiprocessing, no Dask)
     get over one on the same chunks: what the machine allows at the time;
  3. --big samples (10^7) with the default engine (one worker per core), whole
     process: target < 60 s;
  4. Dask's per-task overhead on a local cluster of 2 workers (200 empty tasks
     submitted and gathered one by one through as_completed, as the command
     does), the chunk time at the measured per-worker rate, and from them the
     chunk size that keeps the overhead under 5 % and what 10^10 samples take
     on 100 workers.

Targets (issue 13): a worker's throughput (run alone, --workers 1) >= 0.8x the
anchor; two workers >= 1.7x one (run alone); 10^7 UR5 samples < 60 s.

Exit status: 0 when every target passes, 1 otherwise (2 when a command fails).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import resource
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import print_summary, robosim_command, row, run, workdir

ROBOT, FRAME, VOXEL = "ur5_robot", "tool0", 0.05
PER_WORKER_MIN = 0.8  # a worker / the plain loop
TWO_WORKERS_MIN = 1.7  # two workers / one
BIG_MAX_S = 60.0
OVERHEAD_MAX = 0.05
RATE_RE = re.compile(r"(\d+) samples in ([0-9.]+) s")


def anchor(n: int, runs: int) -> float:
    """Samples per second of the plain Pinocchio loop (best of runs)."""
    import pinocchio as pin

    from robosim_cli.sources.robot_source import bundled_robots

    model = pin.buildModelFromUrdf(str(bundled_robots()[ROBOT]))
    data = model.createData()
    fid = model.getFrameId(FRAME)
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    qs = np.random.default_rng(0).uniform(lo, hi, size=(n, model.nq))
    best = 0.0
    for _ in range(runs):
        counts: dict[tuple[int, int, int], int] = {}
        wsum: dict[tuple[int, int, int], float] = {}
        t0 = time.perf_counter()
        for q in qs:
            pin.framesForwardKinematics(model, data, q)
            J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
            w = math.sqrt(max(np.linalg.det(J @ J.T), 0.0))
            p = data.oMf[fid].translation
            key = (
                math.floor(p[0] / VOXEL + 0.5),
                math.floor(p[1] / VOXEL + 0.5),
                math.floor(p[2] / VOXEL + 0.5),
            )
            counts[key] = counts.get(key, 0) + 1
            wsum[key] = wsum.get(key, 0.0) + w
        best = max(best, n / (time.perf_counter() - t0))
    return best


class Rates:
    """A command's best figures over its runs: whole-process and run-alone samples
    per second, wall seconds, and CPU seconds (the process and its workers)."""

    def __init__(self) -> None:
        self.whole = self.alone = 0.0
        self.wall = self.cpu = math.inf

    def add(self, cmd: list[str], n: int, tmp: Path) -> None:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        elapsed, proc = run(cmd, tmp)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        m = RATE_RE.search(proc.stderr)
        if m is None:
            raise SystemExit(f"no rate line in the output of {' '.join(cmd)}:\n{proc.stderr}")
        self.whole = max(self.whole, n / elapsed)
        self.alone = max(self.alone, int(m.group(1)) / float(m.group(2)))
        self.wall = min(self.wall, elapsed)
        cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
        self.cpu = min(self.cpu, cpu)


def _chunks(args: tuple[int, int, int]) -> float:
    """Seconds for chunks [c0, c1) of a UR5 run of n samples, in this process."""
    c0, c1, n = args
    from robosim_cli.cli.options import load
    from robosim_cli.workspace.sampling import make_spec
    from robosim_cli.workspace.voxels import chunk_map

    src, kin = load(ROBOT, None)
    spec, _, _ = make_spec(kin, src.urdf_text, FRAME, None, kin.configuration({}), VOXEL, n, 0)
    chunk_map(spec, c1 % spec.n_chunks)  # warm: the chain is built
    t0 = time.perf_counter()
    for c in range(c0, c1):
        chunk_map(spec, c)
    return time.perf_counter() - t0


def machine_speedup(chunks: int) -> float:
    """What two plain processes (multiprocessing, no Dask) give over one, each
    running `chunks` chunks: the parallel speedup this machine allows right now."""
    import multiprocessing

    from robosim_cli.workspace.spec import CHUNK

    n = 2 * chunks * CHUNK
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(1) as pool:
        (one,) = pool.map(_chunks, [(0, chunks, n)])
    with ctx.Pool(2) as pool:
        two = pool.map(_chunks, [(0, chunks, n), (chunks, 2 * chunks, n)])
    return 2 * one / max(two)


def task_overhead(tasks: int = 200) -> float:
    """Seconds of scheduling per task on a local cluster of two workers."""
    from robosim_cli.workspace.engine import local_client

    with local_client(2) as client:
        from distributed import as_completed

        client.submit(abs, -1, pure=False).result()  # warm
        best = math.inf
        for _ in range(3):
            t0 = time.perf_counter()
            futures = [client.submit(abs, -i, pure=False) for i in range(tasks)]
            for f in as_completed(futures, loop=client.loop):
                f.result()
            # Two workers share the tasks: per task per worker.
            best = min(best, (time.perf_counter() - t0) * 2 / tasks)
    return best


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=4_000_000, help="samples for part 2 (default 4e6)")
    ap.add_argument("--big", type=int, default=10_000_000, help="samples for part 3; 0 skips")
    ap.add_argument("--anchor-n", type=int, default=50_000, help="samples of the plain loop")
    ap.add_argument("--runs", type=int, default=2)
    ap.add_argument("--keep", action="store_true")
    args = ap.parse_args()
    from robosim_cli.workspace.spec import CHUNK

    robosim = robosim_command()
    rows = []
    with workdir("bench_workspace_", args.keep) as tmp:
        base = [*robosim, "workspace", ROBOT, "--frame", FRAME, "--voxel", str(VOXEL)]
        a = anchor(args.anchor_n, args.runs)
        print(f"plain Pinocchio loop: {a:,.0f} samples/s ({1e6 / a:.2f} us per sample)")
        one, two = Rates(), Rates()
        for _ in range(args.runs):  # alternately, so that drift in load hits both alike
            one.add([*base, "--samples", str(args.n), "--workers", "1"], args.n, tmp)
            two.add([*base, "--samples", str(args.n), "--workers", "2"], args.n, tmp)
        for name, r in (("--workers 1", one), ("--workers 2", two)):
            print(
                f"{name}: whole process {r.whole:,.0f} samples/s, run {r.alone:,.0f} samples/s, "
                f"CPU {r.cpu:.2f} s"
            )
        rows.append(row("plain Pinocchio loop (anchor)", f"{a:,.0f} samples/s"))
        rows.append(
            row(
                f"--workers 1, {args.n:.0e} samples",
                f"{one.alone:,.0f}/s run, {one.whole:,.0f}/s process",
                f">= {PER_WORKER_MIN}x anchor ({one.alone / a:.2f}x)",
                one.alone >= PER_WORKER_MIN * a,
            )
        )
        rows.append(
            row(
                f"--workers 2, {args.n:.0e} samples",
                f"{two.alone:,.0f}/s run, {two.whole:,.0f}/s process",
                f">= {TWO_WORKERS_MIN}x one worker ({two.alone / one.alone:.2f}x)",
                two.alone >= TWO_WORKERS_MIN * one.alone,
            )
        )
        machine = machine_speedup(4)
        print(f"two plain processes over one (no Dask): {machine:.2f}x")
        rows.append(
            row(
                "2 plain processes / 1 (the machine, no Dask)",
                f"{machine:.2f}x",
                f"Dask's 2 workers: {two.alone / one.alone:.2f}x",
            )
        )
        if args.big:
            big = Rates()
            big.add([*base, "--samples", str(args.big)], args.big, tmp)
            rows.append(
                row(
                    f"{args.big:.0e} samples, default workers",
                    f"{big.wall:.1f} s ({big.alone:,.0f}/s run)",
                    f"< {BIG_MAX_S:g} s",
                    big.wall < BIG_MAX_S,
                )
            )
        overhead = task_overhead()
        chunk_s = CHUNK / one.alone
        share = overhead / (overhead + chunk_s)
        min_chunk = overhead * one.alone * (1 - OVERHEAD_MAX) / OVERHEAD_MAX
        rows.append(row("Dask overhead per task", f"{overhead * 1e3:.2f} ms"))
        rows.append(
            row(
                f"chunk of {CHUNK} samples",
                f"{chunk_s * 1e3:.0f} ms, overhead {100 * share:.2f} %",
                f"< {100 * OVERHEAD_MAX:g} % (from {min_chunk:,.0f} samples)",
                share < OVERHEAD_MAX,
            )
        )
        hours = 1e10 / (100 * one.alone) * (1 + overhead / chunk_s) / 3600
        rows.append(row("10^10 samples on 100 such workers", f"{hours:.2f} h (projected)"))
        per = 1e6 / args.n
        rows.append(
            row(
                "CPU per 10^6 samples, whole process",
                f"1 worker {one.cpu * per:.2f} s, 2 workers {two.cpu * per:.2f} s",
            )
        )
        print(json.dumps({"anchor": a, "overhead_s": overhead, "cpu": [one.cpu, two.cpu]}))
    load = os.getloadavg()
    rows.append(row("load average (1, 5, 15 min) at the end", " ".join(f"{x:.2f}" for x in load)))
    return print_summary(f"ur5_robot, tool0, voxel 0.05 m, {os.cpu_count()} cores", rows)


if __name__ == "__main__":
    sys.exit(main())
