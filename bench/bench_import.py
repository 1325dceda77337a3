"""Import benchmark: `robosim import` over every robot `robosim robots` lists.

Run from anywhere:

    python bench/bench_import.py [--runs 3] [--keep]

For each robot of example-robot-data that Pinocchio loads: import it (factored,
and --flat), compile the program, and compare the two URDFs in Pinocchio run
directly (tests/test_import.py's `roundtrip_problems`: link poses at 20 seeded
configurations to 1e-9, joint types, limits, damping, friction, inertias, visual
and collision geometry). A line per robot: exact round trip yes/no (or why not),
program bytes against URDF bytes, objects that inherit, factored against flat.

Targets: repeated-leg robots (solo12, both anymal, hyq_no_sensors) at most half
the flat size; `robosim import talos_full_v2` as a whole process (start-up
included, best of --runs) under 1 s; import + compile of every robot under 60 s
(in-process; the Pinocchio comparison is not counted); the share of robots that
round-trip exactly is printed.

Exit status: 0 when every target passes, 1 otherwise (2 when a command fails).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))

from common import print_summary, robosim_command, row, time_runs, workdir  # noqa: E402

LEGGED = (
    "solo12",
    "anymal_b_simple_description/anymal",
    "anymal_c_simple_description/anymal",
    "hyq_no_sensors",
)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--keep", action="store_true")
    args = parser.parse_args()

    from test_import import roundtrip_problems

    from robosim_cli.errors import RobosimError
    from robosim_cli.importing import import_urdf
    from robosim_cli.model.compile import compile_file
    from robosim_cli.sources.catalog import catalog
    from robosim_cli.sources.robot_source import bundled_robots, bundled_source

    names = [e.name for e in catalog() if e.problem is None]
    rows = []
    exact = 0
    spent = 0.0
    ratios: dict[str, float] = {}
    with workdir("robosim-bench-import-", args.keep) as tmp:
        head = f"{'robot':<40} {'exact':<6} {'program':>8} {'urdf':>8} {'inherit':>7}"
        print(f"{head} {'factored/flat':>13}")
        for name in names:
            folder = tmp / name.replace("/", "_")
            folder.mkdir()
            src = bundled_source(name)
            start = time.perf_counter()
            try:
                factored = import_urdf(src, folder)
                flat = import_urdf(src, folder, flat=True)
                program = folder / "robot.lsp"
                program.write_text(factored.text)
                compiled = compile_file(program, out_dir=folder)
            except RobosimError as exc:
                spent += time.perf_counter() - start
                print(f"{name:<40} no     ({str(exc).splitlines()[0][:80]})")
                continue
            urdf = folder / "robot.urdf"
            urdf.write_text(compiled.urdf.text)
            for path, data in compiled.urdf.files.items():
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_bytes(data)
            spent += time.perf_counter() - start
            problems = roundtrip_problems(bundled_robots()[name], urdf)
            exact += not problems
            ratio = len(factored.text) / len(flat.text)
            ratios[name] = ratio
            verdict = "yes" if not problems else f"no: {problems[0][:60]}"
            print(
                f"{name:<40} {verdict:<6} {len(factored.text):>8} {len(src.urdf_text):>8} "
                f"{factored.inheriting:>7} {ratio:>13.2f}"
            )
        out = tmp / "talos.lsp"
        talos = time_runs(
            [*robosim_command(), "import", "talos_full_v2", "-o", str(out)], args.runs
        )
    rows.append(row("robots that round-trip exactly", f"{exact}/{len(names)}", "-", None))
    for name in LEGGED:
        if name in ratios:
            ratio = ratios[name]
            rows.append(row(f"{name}: factored / flat", f"{ratio:.2f}", "<= 0.5", ratio <= 0.5))
    rows.append(
        row("robosim import talos_full_v2 (whole process)", str(talos), "< 1 s", talos.best < 1)
    )
    rows.append(row("import + compile, every robot", f"{spent:.1f} s", "< 60 s", spent < 60))
    return print_summary(f"best of {args.runs}", rows)


if __name__ == "__main__":
    sys.exit(main())
