"""The command line: `python bench/fuzz [options]` from the repository's root (or `python -m fuzz`
from bench/); the options, the run, the shrinking and the report. See the package's docstring."""

from __future__ import annotations

import os
import sys

if not __package__:  # run as `python bench/fuzz`: the package's parent goes on the path instead
    _here = os.path.dirname(os.path.abspath(__file__))
    sys.path[:] = [p for p in sys.path if os.path.abspath(p or os.curdir) != _here]
    sys.path.insert(0, os.path.dirname(_here))

import argparse  # noqa: E402
import shutil  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import fuzz  # noqa: E402
from fuzz.files import REPO  # noqa: E402
from fuzz.generators import make_case, seed_programs  # noqa: E402
from fuzz.pool import BACKSTOP, Pool  # noqa: E402
from fuzz.report import FAILURES, Findings, keep, report  # noqa: E402
from fuzz.shrink import shrink  # noqa: E402


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="fuzz",
        description=(fuzz.__doc__ or "").split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--n", type=int, default=100_000, help="inputs (default 100000)")
    ap.add_argument("--seed", type=int, default=0, help="same seed, same inputs (default 0)")
    ap.add_argument("--timeout", type=float, default=5.0, help="seconds per run (default 5)")
    ap.add_argument(
        "--workers",
        type=int,
        default=os.cpu_count() or 1,
        help="worker processes (default: one per core)",
    )
    ap.add_argument(
        "--keep",
        type=Path,
        default=None,
        metavar="DIR",
        help="save every failure's reproducer here",
    )
    ap.add_argument(
        "--robosim",
        type=Path,
        default=REPO,
        metavar="DIR",
        help="the folder holding the robosim_cli to fuzz (default: this repository)",
    )
    ap.add_argument(
        "--shrink-time",
        type=float,
        default=900.0,
        help="seconds for shrinking reproducers in all; 0 to skip (default 900)",
    )
    ap.add_argument(
        "--shrink-tests", type=int, default=3000, help="runs per reproducer at most (default 3000)"
    )
    ap.add_argument(
        "--memory-mb",
        type=int,
        default=4096,
        help="address-space limit of a worker, MB (default 4096; 0: none)",
    )
    ap.add_argument(
        "--clock",
        choices=("cpu", "wall"),
        default="cpu",
        help="what the time limit counts: the worker's CPU time (default: a busy machine does "
        f"not make runs slow; {BACKSTOP}x the limit of wall time stops a run too) or wall time",
    )
    ap.add_argument(
        "--no-geometry",
        action="store_true",
        help="Pinocchio loads the model only, not its visual and collision geometry",
    )
    return ap


class Progress:
    """The progress line on stderr: redrawn each second on a terminal, else a line every 15 s."""

    def __init__(self, findings: Findings, n: int) -> None:
        self.findings, self.n = findings, n
        self.t0 = time.monotonic()
        self.last = 0.0
        self.tty = sys.stderr.isatty()

    def __call__(self, final: bool = False) -> None:
        now = time.monotonic()
        if not final and now - self.last < (1.0 if self.tty else 15.0):
            return
        self.last = now
        findings = self.findings
        rate = findings.inputs / max(now - self.t0, 1e-9)
        r = findings.runs
        line = (
            f"{findings.inputs}/{self.n} inputs, {rate:.1f}/s; tracebacks {r['traceback']} "
            f"({len(findings.of('traceback'))} distinct), hangs {r['hang']}, "
            f"no location {r['noloc']}, Pinocchio refused {r['pinocchio']}, ok {r['ok']}"
        )
        print(
            ("\r" + line + "\x1b[K") if self.tty else line,
            end="\n" if final or not self.tty else "",
            file=sys.stderr,
            flush=True,
        )


def shrink_all(pool: Pool, findings: Findings, shrink_time: float, max_tests: int) -> None:
    """Each distinct failure's smallest input shrunk, within shrink_time seconds in all."""
    deadline = time.monotonic() + shrink_time
    todo = [f for cls in FAILURES + ("suspect", "prelude", "disagree") for f in findings.of(cls)]
    todo.sort(key=lambda f: f.cls == "hang")  # the slow ones last
    for k, f in enumerate(todo, 1):
        now = time.monotonic()
        if now > deadline:
            break
        # a fair share of the time left, and the time of those that needed less
        mine = min(deadline, now + max(20.0, 2 * (deadline - now) / (len(todo) - k + 1)))
        try:
            shrink(pool, f, mine, max_tests)
        except KeyboardInterrupt:
            break
        print(
            f"shrunk {k}/{len(todo)} in {time.monotonic() - now:.0f} s, {f.shrink_tests} "
            f"runs, {len(f.case.program)} -> {len((f.shrunk or f.case).program)} bytes: "
            f"{f.cls} {f.key[:70]}",
            file=sys.stderr,
        )


def fuzz_inputs(args: argparse.Namespace, cfg: dict, findings: Findings) -> float:
    """Every input through the pool, then the shrinking; the wall time of the inputs' part."""
    seeds = seed_programs()
    stages = ["compile", "pinocchio", "check"]
    progress = Progress(findings, args.n)
    pool = Pool(args.workers, cfg)
    interrupted = False
    try:
        try:
            jobs = ((i, make_case(args.seed, i, seeds), stages) for i in range(args.n))
            pool.run(jobs, lambda job, results: findings.add(job[1], results), progress)
        except KeyboardInterrupt:
            interrupted = True
            print("\ninterrupted: reporting what ran", file=sys.stderr)
        wall = time.monotonic() - progress.t0
        progress(final=True)
        if args.shrink_time > 0 and not interrupted:
            shrink_all(pool, findings, args.shrink_time, args.shrink_tests)
    finally:
        pool.close()
    return wall


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    root = Path(tempfile.mkdtemp(prefix="robosim-fuzz-"))
    cfg = {
        "root": str(root),
        "robosim": str(args.robosim.resolve()),
        "timeout": args.timeout,
        "memory_mb": args.memory_mb,
        "geometry": not args.no_geometry,
        "clock": args.clock,
    }
    print(
        f"robosim fuzz: {args.n} inputs, seed {args.seed}, {args.workers} workers, "
        f"{args.timeout:g} s per run, robosim from {cfg['robosim']}, work folder {root}",
        file=sys.stderr,
    )
    findings = Findings()
    wall = fuzz_inputs(args, cfg, findings)
    if args.keep:
        keep(findings, args.keep)
        print(f"reproducers in {args.keep}", file=sys.stderr)
    shutil.rmtree(root, ignore_errors=True)
    note = f"{findings.inputs} inputs, seed {args.seed}, {args.timeout:g} s limit"
    return report(findings, wall, note)


if __name__ == "__main__":
    sys.exit(main())
