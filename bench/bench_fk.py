"""Forward-kinematics benchmark: `robosim fk --batch` against a hand-written Pinocchio loop.

Run from anywhere:

    python bench/bench_fk.py [--n 200000] [--runs 5] [--pose-runs 10] [--urdfpy-n 2000] [--keep]

Process figures are wall times of whole subprocess runs (interpreter start-up,
imports, model building, reading q.npy, the loop and writing out.npy all
included), reported as the best (minimum) of N runs with the median beside
it. The batch commands are run in turn, round after round, so that drift in the machine's
speed affects both alike. Generated inputs and outputs go to a temporary
directory, never into the repository; robosim_cli is byte-compiled first (its
.pyc files in __pycache__, as an installed package has them).

Parts:
  1. a batch of N seeded random UR5 configurations (uniform within the joint
     limits, in the column order `robosim joints ur5_robot` prints), .npy in,
     .npy out, one frame (tool0):
       (a) `robosim fk ur5_robot --rad --batch q.npy --frame tool0 -o out.npy`
           (its workers: one per core);
       (a1) the same with `--workers 1`, in one process;
       (b) a plain Python script (written to the temporary directory) that
           builds the model with pin.buildModelFromUrdf and loops
           pin.framesForwardKinematics over the rows, in one process: the anchor;
     the three run in turn, each round, and their outputs must be the same bit
     for bit (np.array_equal); targets robosim/baseline <= 0.55 on every core
     (issue 24) and <= 1.3 in one process. For comparison, in-process
     per-configuration figures:
       (c) yourdfpy (update_cfg + get_transform('tool0'), scene graph, no
           meshes) on the first --urdfpy-n configurations, extrapolated to N;
           and Pinocchio's per-configuration time, measured inside the
           baseline's loop.
  2. one pose: `robosim fk robots/paper_robot.lsp --joint arm1=45` (target
     < 1.0 s), and a check with `python -X importtime` that this command
     imports none of trimesh, yourdfpy, matplotlib.

Exit status: 0 when every target passes, 1 otherwise (2 when a command fails).
"""

from __future__ import annotations

import argparse
import compileall
import json
import math
import os
import re
import sys
import time
from pathlib import Path

import numpy as np

# The shared helpers are bench/common.py, beside this file (see its docstring for why the
# folder is put on sys.path here too).
sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import Timing, print_summary, robosim_command, row, run, workdir

# Targets.
BATCH_RATIO_MAX = 0.55  # robosim wall time / baseline wall time, N configurations, every core
ONE_PROCESS_RATIO_MAX = 1.3  # the same with --workers 1
ONE_POSE_MAX_S = 1.0  # robosim fk robots/paper_robot.lsp --joint arm1=45
HEAVY_MODULES = ("trimesh", "yourdfpy", "matplotlib")  # must stay out of a one-pose fk

ROBOT = "ur5_robot"
FRAME = "tool0"

REPO = Path(__file__).resolve().parent.parent
ONE_POSE_PROGRAM = "robots/paper_robot.lsp"
ONE_POSE_ARGS = ["fk", ONE_POSE_PROGRAM, "--joint", "arm1=45"]


# The baseline: what a user would write by hand. Phase times go to stdout as JSON.
BASELINE = '''\
"""Baseline FK batch: plain Pinocchio, one frame, .npy in, .npy out."""
import json
import sys
import time

t0 = time.perf_counter()
import numpy as np
import pinocchio as pin

t1 = time.perf_counter()
urdf, q_path, out_path, frame = sys.argv[1:5]
model = pin.buildModelFromUrdf(urdf)
data = model.createData()
fid = model.getFrameId(frame)
t2 = time.perf_counter()
q = np.load(q_path)
N = q.shape[0]
out = np.empty((N, 1, 4, 4))
t3 = time.perf_counter()
for i in range(N):
    pin.framesForwardKinematics(model, data, q[i])
    out[i, 0] = data.oMf[fid].homogeneous
t4 = time.perf_counter()
np.save(out_path, out)
t5 = time.perf_counter()
print(json.dumps({"import": t1 - t0, "model": t2 - t1, "load": t3 - t2,
                  "loop": t4 - t3, "save": t5 - t4, "n": N}))
'''


# -- part 1: the batch -----------------------------------------------------------------


def ur5_columns(robosim: list[str], tmp: Path) -> list[dict]:
    """The movable joints in `robosim joints` order, limits in radians."""
    _, proc = run([*robosim, "joints", ROBOT, "--rad", "--format", "json"], tmp)
    return json.loads(proc.stdout)


def random_configurations(columns: list[dict], n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lo = np.array([c["limits"][0] if c["limits"] else -math.pi for c in columns])
    hi = np.array([c["limits"][1] if c["limits"] else math.pi for c in columns])
    return rng.uniform(lo, hi, size=(n, len(columns)))


def check_model_order(urdf: Path, columns: list[dict]) -> None:
    """The baseline feeds rows to Pinocchio as q: the columns must be q's layout."""
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(urdf))
    names = [model.names[j] for j in range(1, model.njoints)]
    cols = [c["name"] for c in columns]
    if names != cols or model.nq != len(cols):
        raise SystemExit(
            f"column order {cols} is not Pinocchio's q layout {names} (nq {model.nq}); "
            "the baseline would compute something else"
        )


def time_yourdfpy(urdf: Path, qs: np.ndarray, names: list[str], runs: int):
    """Seconds per configuration (best of runs) and the poses, or None without yourdfpy."""
    try:
        import yourdfpy
    except ImportError:
        return None
    robot = yourdfpy.URDF.load(str(urdf), load_meshes=False, build_scene_graph=True)
    order = [names.index(j) for j in robot.actuated_joint_names]
    cfgs = qs[:, order]
    poses = np.empty((len(cfgs), 4, 4))
    robot.update_cfg(cfgs[0])  # warm-up
    robot.get_transform(FRAME)
    best = math.inf
    for _ in range(runs):
        t0 = time.perf_counter()
        for i in range(len(cfgs)):
            robot.update_cfg(cfgs[i])
            poses[i] = robot.get_transform(FRAME)
        best = min(best, time.perf_counter() - t0)
    return best / len(cfgs), poses


def time_batches(robosim: list[str], tmp: Path, q_path: Path, urdf: Path, runs: int):
    """Wall times of (a) robosim fk on every core, (a1) with --workers 1 and (b) the
    baseline, run in turn each round; the baseline's best phase times; the outputs."""
    base_py = tmp / "baseline_fk.py"
    base_py.write_text(BASELINE)
    outs = [tmp / "out_robosim.npy", tmp / "out_robosim_1.npy", tmp / "out_baseline.npy"]
    rs_cmd = [*robosim, "fk", ROBOT, "--rad", "--batch", str(q_path), "--frame", FRAME]
    cmds = [
        [*rs_cmd, "-o", str(outs[0])],
        [*rs_cmd, "-o", str(outs[1]), "--workers", "1"],
        [sys.executable, str(base_py), str(urdf), str(q_path), str(outs[2]), FRAME],
    ]
    times: list[list[float]] = [[], [], []]
    phases = []
    for _ in range(runs):  # interleaved, so that drift affects all alike
        for k, cmd in enumerate(cmds):
            outs[k].unlink(missing_ok=True)
            t, proc = run(cmd, tmp)
            times[k].append(t)
        phases.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    ph = {k: min(p[k] for p in phases) for k in ("import", "model", "load", "loop", "save")}
    return Timing(times[0]), Timing(times[1]), Timing(times[2]), ph, outs


# -- part 2: one pose --------------------------------------------------------------------


IMPORT_LINE = re.compile(r"^import time:\s+\d+\s+\|\s+\d+\s+\|\s*(\S+)\s*$")


def heavy_imports(cwd: Path) -> tuple[list[str], int]:
    """Heavy modules a one-pose fk imports (python -X importtime), and the module count."""
    code = (
        "import sys; from robosim_cli.cli import main; "
        f"sys.argv = ['robosim', *{ONE_POSE_ARGS!r}]; main()"
    )
    cmd = [sys.executable, "-X", "importtime", "-c", code]
    _, proc = run(cmd, cwd)
    modules = [m.group(1) for m in map(IMPORT_LINE.match, proc.stderr.splitlines()) if m]
    found = sorted({m for m in modules if m.split(".")[0] in HEAVY_MODULES})
    return found, len(modules)


# -- the benchmark -------------------------------------------------------------------


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=200_000, help="configurations (default 200000)")
    ap.add_argument("--runs", type=int, default=5, help="timed runs per batch figure (default 5)")
    ap.add_argument(
        "--pose-runs", type=int, default=10, help="timed runs of the one-pose fk (default 10)"
    )
    ap.add_argument(
        "--urdfpy-n",
        type=int,
        default=2000,
        help="configurations timed with yourdfpy, in-process (default 2000)",
    )
    ap.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    ap.add_argument("--keep", action="store_true", help="keep the temporary directory and print it")
    args = ap.parse_args()

    robosim = robosim_command()
    rows: list[tuple[str, str, str, str]] = []
    try:
        from robosim_cli.sources.robot_source import bundled_robots

        urdf = bundled_robots()[ROBOT]
    except Exception as exc:  # noqa: BLE001 - any failure here means no benchmark
        print(
            f"cannot find the {ROBOT} URDF via robosim_cli.sources.robot_source: {exc}",
            file=sys.stderr,
        )
        return 2

    # Byte-compiled first, as an installed package is: with PYTHONDONTWRITEBYTECODE set
    # (or a source edited since its last .pyc), every run would compile the changed
    # modules again, a cost the baseline (installed numpy and Pinocchio) never pays.
    compileall.compile_dir(str(REPO / "robosim_cli"), quiet=1)
    print(f"python:  {sys.executable} ({sys.version.split()[0]})")
    print(f"robosim: {' '.join(robosim)}")
    print(f"urdf:    {urdf}")
    print(
        f"timing:  wall time of whole subprocess runs, start-up included; best of {args.runs} "
        f"(one pose: best of {args.pose_runs}), median shown too"
    )
    print()

    with workdir("robosim-bench-fk-", args.keep) as tmp:
        # -- part 1 ------------------------------------------------------------------
        n = args.n
        print(f"== 1. batch: {n:,} random {ROBOT} configurations, .npy -> .npy, frame {FRAME} ==")
        columns = ur5_columns(robosim, tmp)
        names = [c["name"] for c in columns]
        check_model_order(urdf, columns)
        qs = random_configurations(columns, n, args.seed)
        q_path = tmp / "q.npy"
        np.save(q_path, qs)
        print(f"  columns (robosim joints order): {', '.join(names)}")
        print(
            f"  q.npy: {qs.shape[0]} x {qs.shape[1]} float64, radians, seed {args.seed}, "
            f"uniform within the limits ({q_path.stat().st_size:,} bytes)"
        )
        t_rs, t_one, t_bl, ph, outs = time_batches(robosim, tmp, q_path, urdf, args.runs)
        ratio, ratio_one = t_rs.best / t_bl.best, t_one.best / t_bl.best
        cores = os.cpu_count() or 1
        print(f"  (a)  robosim fk, {cores} workers (one per core): {t_rs}")
        print(f"  (a1) robosim fk --workers 1:           {t_one}")
        print(f"  (b)  baseline script (the anchor):     {t_bl}")
        print(
            f"  ratio robosim/baseline (best/best): {ratio:.3f} on {cores} cores "
            f"(target <= {BATCH_RATIO_MAX}); {ratio_one:.3f} in one process "
            f"(target <= {ONE_PROCESS_RATIO_MAX})"
        )
        print(
            "  baseline phases, in-process (best of runs): "
            + ", ".join(f"{k} {v * 1000:.0f} ms" for k, v in ph.items())
        )
        a, a1, b = (np.load(p) for p in outs)
        same_shape = a.shape == a1.shape == b.shape == (n, 1, 4, 4)
        agree = same_shape and np.array_equal(a, b) and np.array_equal(a1, b)
        diff = max(float(np.max(np.abs(x - b))) for x in (a, a1)) if same_shape else math.inf
        print(
            f"  outputs: robosim {a.shape}, --workers 1 {a1.shape}, baseline {b.shape}; "
            f"max |diff| {diff:.3g}; the same bit for bit (np.array_equal): "
            f"{'yes' if agree else 'NO'}"
        )

        pin_per = ph["loop"] / n
        print(
            f"  Pinocchio in the baseline loop (in-process, best of {args.runs}): "
            f"{pin_per * 1e6:.2f} us per configuration "
            f"(framesForwardKinematics + copying oMf[tool0].homogeneous)"
        )
        m = min(args.urdfpy_n, n)
        yd = time_yourdfpy(urdf, qs[:m], names, args.runs)
        if yd is None:
            print("  (c) yourdfpy: not installed, skipped")
            rows_yd = [row("yourdfpy per configuration", "skipped (no yourdfpy)")]
        else:
            yd_per, yd_poses = yd
            yd_diff = float(np.max(np.abs(yd_poses - b[:m, 0])))
            print(
                f"  (c) yourdfpy, in-process, update_cfg + get_transform('{FRAME}') over {m:,} "
                f"configurations (best of {args.runs}): {yd_per * 1e6:.1f} us per configuration,"
                f" extrapolated to {n:,}: {yd_per * n:.1f} s "
                f"({yd_per / pin_per:.0f}x Pinocchio's loop); max |diff| to Pinocchio "
                f"{yd_diff:.3g}"
            )
            rows_yd = [
                row("yourdfpy per configuration", f"{yd_per * 1e6:.1f} us"),
                row(f"yourdfpy extrapolated to {n:,}", f"{yd_per * n:.1f} s"),
            ]
        rows += [
            row(f"robosim fk batch {n:,}", f"{t_rs.best:.3f} s"),
            row(f"baseline script batch {n:,}", f"{t_bl.best:.3f} s"),
            row(f"robosim fk batch {n:,}, --workers 1", f"{t_one.best:.3f} s"),
            row(
                f"ratio robosim/baseline, {cores} cores",
                f"{ratio:.3f}",
                f"<= {BATCH_RATIO_MAX}",
                ratio <= BATCH_RATIO_MAX,
            ),
            row(
                "ratio robosim/baseline, one process",
                f"{ratio_one:.3f}",
                f"<= {ONE_PROCESS_RATIO_MAX}",
                ratio_one <= ONE_PROCESS_RATIO_MAX,
            ),
            row(
                "batch outputs the same bit for bit",
                f"{'yes' if agree else 'NO'} (max {diff:.1g})",
                "array_equal",
                agree,
            ),
            row("Pinocchio per configuration", f"{pin_per * 1e6:.2f} us"),
            *rows_yd,
        ]
        print()

        # -- part 2 ------------------------------------------------------------------
        print(f"== 2. one pose: robosim {' '.join(ONE_POSE_ARGS)} ==")
        pose_cmd = [*robosim, *ONE_POSE_ARGS]
        pose_times = []
        for _ in range(args.pose_runs):
            t, proc = run(pose_cmd, REPO)
            pose_times.append(t)
        t_pose = Timing(pose_times)
        print(f"  wall time: {t_pose}   (target < {ONE_POSE_MAX_S:g} s)")
        print("  output:")
        print("\n".join("    " + ln for ln in proc.stdout.rstrip("\n").splitlines()))
        heavy, count = heavy_imports(REPO)
        print(
            f"  python -X importtime: {count} modules imported; "
            f"{', '.join(HEAVY_MODULES)}: " + (", ".join(heavy) if heavy else "none")
        )
        rows += [
            row(
                "one pose fk paper_robot.lsp",
                f"{t_pose.best:.3f} s",
                f"< {ONE_POSE_MAX_S:g} s",
                t_pose.best < ONE_POSE_MAX_S,
            ),
            row(
                "one pose imports trimesh/yourdfpy/matplotlib",
                ", ".join(heavy[:3]) + (" ..." if len(heavy) > 3 else "") if heavy else "none",
                "none",
                not heavy,
            ),
        ]
        print()

    # -- summary ---------------------------------------------------------------------
    return print_summary(
        f"process figures: wall time of whole runs, best of {args.runs}; "
        f"one pose best of {args.pose_runs}",
        rows,
    )


if __name__ == "__main__":
    sys.exit(main())
