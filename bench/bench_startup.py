"""Start-up: the commands a user types most, whole processes, against the imports they
cannot do without.

    python bench/bench_startup.py [--runs 15]

Targets (issue 24), each a ratio of two best-of-N times of the same run, the runs of a
pair interleaved (anchor, robosim, anchor, robosim...) so a busy machine slows both alike:
  1. `robosim fk robots/paper_robot.lsp --joint arm1=45`  <= 1.3x `python -c "import
     pinocchio, numpy"` (fk has to compile the program and build the Pinocchio model);
  2. `robosim --help`                                     <= 1.5x `python -c "import click"`.
robosim is the installed console script, as a user runs it (bench/common.py
robosim_command). Shown beside them, with no target:
  - `python -c pass`, the interpreter alone;
  - the console script's own cost: `robosim --help` against `python -m robosim_cli.cli
    --help`, and whether the script looks its entry point up in the installed packages'
    metadata (importlib.metadata, as older pip-generated scripts do);
  - `robosim compile robots/paper_robot.lsp -o -`, and that it imports neither Pinocchio
    nor trimesh (checked in a separate run, not timed).

Every command runs once untimed first, with byte-code writing allowed (the environment's
PYTHONDONTWRITEBYTECODE is dropped for the runs): a user's installed copy has its .pyc
files, and a checkout whose sources changed since their .pyc would otherwise compile
them on every run.

    python bench/bench_startup.py --imports N [--runs 5]

lists the N costliest modules fk and --help import beyond their anchors' (each module's
own time under -X importtime, the least of the runs): where the start-up still goes.

    python bench/bench_startup.py --against REV

times `--help` and the fk command of this checkout and of git revision REV (a
temporary worktree) side by side, runs interleaved (old, new, old, new...); both as
`python -m robosim_cli.cli` with PYTHONPATH at the code, run from a temporary folder (the
working folder comes first on the path of `python -m`). Target: the checkout no slower
than REV (best of runs, within 5 % for the noise of a shared machine).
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

from common import Timing, print_summary, robosim_command, row  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
PROGRAM = str(ROOT / "robots" / "paper_robot.lsp")
FK_ARGS = ["fk", PROGRAM, "--joint", "arm1=45"]
FK_MAX = 1.3  # x `python -c "import pinocchio, numpy"`
HELP_MAX = 1.5  # x `python -c "import click"`
SLACK = 1.05  # a shared machine's noise between two best-of-N figures (--against)

# Byte-code is written (see the docstring); everything else as the caller has it.
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}

IMPORT_CHECK = """
import sys
from robosim_cli.cli import cli
try:
    cli(["compile", sys.argv[1], "-o", "-"], standalone_mode=False)
finally:
    print(sorted(m for m in ("pinocchio", "trimesh") if m in sys.modules), file=sys.stderr)
"""


def _timed(cmd: list[str], env: dict[str, str] | None = None, cwd: Path = ROOT) -> float:
    """Wall time of one whole run of `cmd` (stdin /dev/null, output discarded)."""
    t0 = time.perf_counter()
    proc = subprocess.run(
        cmd, env=env or ENV, cwd=cwd, stdin=subprocess.DEVNULL, capture_output=True
    )
    elapsed = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed: {proc.stderr.decode()[-2000:]}")
    return elapsed


def interleaved(
    commands: dict[str, list[str]],
    runs: int,
    envs: dict[str, dict[str, str]] | None = None,
    cwd: Path = ROOT,
) -> dict[str, Timing]:
    """Each command once untimed (byte-code caches), then `runs` rounds of all of them."""
    envs = envs or {}
    times: dict[str, list[float]] = {name: [] for name in commands}
    for name, cmd in commands.items():
        _timed(cmd, envs.get(name), cwd)
    for _ in range(runs):
        for name, cmd in commands.items():
            times[name].append(_timed(cmd, envs.get(name), cwd))
    return {name: Timing(t) for name, t in times.items()}


def script_lookup(robosim: list[str]) -> str:
    """How the console script finds robosim's main: 'metadata' when it goes through the
    installed packages' metadata, 'import' when it imports robosim_cli.cli directly."""
    if len(robosim) != 1:
        return "no console script (python -m robosim_cli.cli)"
    text = Path(robosim[0]).read_text("utf-8", "replace")
    if "importlib.metadata" in text or "load_entry_point" in text or "pkg_resources" in text:
        return "metadata"
    return "import" if "robosim_cli.cli" in text else "unknown"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--runs", type=int, default=15, help="timed runs per figure (default 15)")
    ap.add_argument("--against", metavar="REV", help="compare with git revision REV, side by side")
    ap.add_argument(
        "--imports", type=int, metavar="N", help="list the N costliest imports beyond the anchors"
    )
    args = ap.parse_args()
    if args.imports:
        return imports(args.imports, args.runs)
    if args.against:
        return against(args.against, args.runs)
    robosim = robosim_command()
    py = sys.executable
    t = interleaved(
        {
            "pass": [py, "-c", "pass"],
            "pinocchio": [py, "-c", "import pinocchio, numpy"],
            "fk": [*robosim, *FK_ARGS],
            "click": [py, "-c", "import click"],
            "help": [*robosim, "--help"],
            "help -m": [py, "-m", "robosim_cli.cli", "--help"],
            "compile": [*robosim, "compile", PROGRAM, "-o", "-"],
        },
        args.runs,
    )
    for name, timing in t.items():
        print(f"{name}: {timing}")
    proc = subprocess.run(
        [py, "-c", IMPORT_CHECK, PROGRAM], capture_output=True, text=True, check=True, env=ENV
    )
    heavy = proc.stderr.strip().splitlines()[-1]
    print(f"heavy libraries loaded by compile: {heavy}")

    fk_ratio = t["fk"].best / t["pinocchio"].best
    help_ratio = t["help"].best / t["click"].best
    script = (t["help"].best - t["help -m"].best) * 1000
    return print_summary(
        f"best of {args.runs} whole runs, interleaved",
        [
            row("python -c pass (the interpreter)", f"{t['pass'].best:.3f} s"),
            row('python -c "import pinocchio, numpy" (anchor)', f"{t['pinocchio'].best:.3f} s"),
            row("robosim fk robots/paper_robot.lsp --joint arm1=45", f"{t['fk'].best:.3f} s"),
            row("  fk / anchor", f"{fk_ratio:.2f}x", f"<= {FK_MAX}x", fk_ratio <= FK_MAX),
            row('python -c "import click" (anchor)', f"{t['click'].best:.3f} s"),
            row("robosim --help", f"{t['help'].best:.3f} s"),
            row(
                "  --help / anchor", f"{help_ratio:.2f}x", f"<= {HELP_MAX}x", help_ratio <= HELP_MAX
            ),
            row("python -m robosim_cli.cli --help", f"{t['help -m'].best:.3f} s"),
            row("  the console script's own cost", f"{script:+.0f} ms"),
            row("  the script finds main by", script_lookup(robosim)),
            row("robosim compile robots/paper_robot.lsp -o -", f"{t['compile'].best:.3f} s"),
            row("compile imports pinocchio/trimesh", heavy, "[]", heavy == "[]"),
        ],
    )


def _import_times(cmd: list[str]) -> dict[str, int]:
    """Module -> its own import time in microseconds, from one run under -X importtime."""
    proc = subprocess.run(cmd, env=ENV, cwd=ROOT, stdin=subprocess.DEVNULL, capture_output=True)
    out: dict[str, int] = {}
    for line in proc.stderr.decode().splitlines():
        if line.startswith("import time:") and "self [us]" not in line:
            own, _, name = line.removeprefix("import time:").split("|")
            out[name.strip()] = int(own)
    return out


def imports(n: int, runs: int) -> int:
    """What fk and --help import beyond their anchors: each module's own import time,
    the least of `runs` runs (-X importtime), costliest first."""
    py = [sys.executable, "-X", "importtime"]
    pairs = {
        "robosim fk robots/paper_robot.lsp --joint arm1=45": (
            ["-c", "import pinocchio, numpy, click"],
            ["-m", "robosim_cli.cli", *FK_ARGS],
        ),
        "robosim --help": (["-c", "import click"], ["-m", "robosim_cli.cli", "--help"]),
    }
    for name, (anchor, command) in pairs.items():
        _timed([*py[:1], *command])  # byte-code caches
        known: set[str] = set()
        least: dict[str, int] = {}
        for _ in range(runs):
            known |= set(_import_times([*py, *anchor]))
            for module, us in _import_times([*py, *command]).items():
                least[module] = min(least.get(module, us), us)
        extra = sorted(((us, m) for m, us in least.items() if m not in known), reverse=True)
        total = sum(us for us, _ in extra) / 1000
        print(f"{name}: {len(extra)} modules beyond the anchor's, {total:.1f} ms")
        for us, module in extra[:n]:
            print(f"  {us / 1000:6.2f} ms  {module}")
    return 0


def against(rev: str, runs: int) -> int:
    """--help and fk of this checkout and of `rev`, interleaved, best of `runs`."""
    commands = {"robosim --help": ["--help"], "robosim fk robots/paper_robot.lsp": FK_ARGS}
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp) / "old"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(old), rev],
                       check=True, capture_output=True)  # fmt: skip
        try:
            rows = []
            envs = {"old": {**ENV, "PYTHONPATH": str(old)}, "new": {**ENV, "PYTHONPATH": str(ROOT)}}
            for name, argv in commands.items():
                cmd = [sys.executable, "-m", "robosim_cli.cli", *argv]
                # Run from the temporary folder: `python -m` puts the working folder
                # first on sys.path, where ROOT's robosim_cli would shadow PYTHONPATH's.
                t = interleaved({"old": cmd, "new": cmd}, runs, envs, cwd=Path(tmp))
                print(f"{name}: {rev} {t['old']}; this checkout {t['new']}")
                ratio = t["new"].best / t["old"].best
                rows.append(
                    row(f"{name}: new / {rev}", f"{ratio:.3f}", f"<= {SLACK}", ratio <= SLACK)
                )
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)],
                           check=False, capture_output=True)  # fmt: skip
    return print_summary(f"best of {runs} whole runs each, interleaved", rows)


if __name__ == "__main__":
    raise SystemExit(main())
