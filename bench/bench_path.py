"""Path benchmark: a 100-sample checked Cartesian path on the UR5, start-up included.

Run from anywhere:

    python bench/bench_path.py [--runs 5] [--keep]

Figures (whole processes, best of N runs with the median beside it; the two
commands are run alternately, so that drift in the machine's speed affects both
alike):

  1. `robosim path ur5_robot --frame tool0 -j START --via "x y z r p y"
     --step S --check -o path.csv`: a straight line of 0.3 m with a 20 degree
     turn of the tool, sampled into exactly 100 steps (S = the line's length /
     100; the turn is shorter than that, counted as angle times the robot's
     size), each solved by IK, timed, and checked (limits, velocities, jumps,
     deviation from the line, self-collisions on the UR5's collision meshes
     over every step, between the samples too).
     Target: under 1.5 s. The CSV must hold 101 samples and the command must
     report every check passed.
  2. The anchor, measured in the same run: `robosim fk ur5_robot --frame
     tool0`, the start-up of the same robot with one pose.
  3. In-process, for where the time goes (best of N): loading the robot, the IK
     along the line, the collision model, the checks, the CSV.

Exit status: 0 when the target is met, 1 otherwise (2 when a command fails).
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from functools import partial
from pathlib import Path

# The shared helpers are bench/common.py, beside this file (see its docstring for why the
# folder is put on sys.path here too).
sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import Timing, print_summary, robosim_command, row, run, workdir

PATH_MAX_S = 1.5
ROBOT = "ur5_robot"
FRAME = "tool0"
START = "shoulder_lift_joint=-60,elbow_joint=60,wrist_1_joint=-90,wrist_2_joint=45"
SAMPLES = 100
MOVE = (-0.1, 0.25, -0.15)  # m: 0.308 m
TURN_DEG = 20.0  # about the tool's own z axis


def waypoint() -> tuple[str, float]:
    """The --via text and the --step that makes exactly SAMPLES steps, from the
    start pose computed with Pinocchio directly."""
    import numpy as np
    import pinocchio as pin

    from robosim_cli.sources.robot_source import bundled_robots

    model = pin.buildModelFromUrdf(str(bundled_robots()[ROBOT]))
    data = model.createData()
    q = pin.neutral(model)
    for pair in START.split(","):
        name, value = pair.split("=")
        q[model.joints[model.getJointId(name)].idx_q] = math.radians(float(value))
    pin.framesForwardKinematics(model, data, q)
    start = data.oMf[model.getFrameId(FRAME)]
    end_p = start.translation + np.array(MOVE)
    end_r = start.rotation @ pin.rpy.rpyToMatrix(0, 0, math.radians(TURN_DEG))
    rpy = np.degrees(pin.rpy.matrixToRpy(end_r))
    text = " ".join(repr(float(c)) for c in (*end_p, *rpy))
    return text, float(np.linalg.norm(MOVE)) / SAMPLES


def in_process(via: str, step: float, runs: int) -> dict[str, float]:
    """Best time of each phase, in this process (imports already done)."""
    from robosim_cli.cli.path import _parse_waypoint, _waypoints
    from robosim_cli.cli.path_report import path_csv_text
    from robosim_cli.kinematics.layer import kinematics_of
    from robosim_cli.motion import path_checks, paths
    from robosim_cli.motion.collision import collision_scene
    from robosim_cli.sources.meshes import resolve_mesh_path
    from robosim_cli.sources.robot_source import resolve_source

    best: dict[str, float] = {}

    def load(name):
        src = resolve_source(name)
        return src, kinematics_of(src)

    def timed(name, fn, *args):
        t0 = time.perf_counter()
        out = fn(*args)
        best[name] = min(best.get(name, math.inf), time.perf_counter() - t0)
        return out

    values = {k: float(v) for k, v in (pair.split("=") for pair in START.split(","))}
    for _ in range(runs):
        src, kin = timed("load the robot (URDF, Pinocchio model)", load, ROBOT)
        fid = kin.frame_id(FRAME)
        q0 = kin.configuration(values)
        wps = _waypoints(kin, [_parse_waypoint("vias", 1, via)], True)
        settings = paths.default_settings(kin, step)
        motion = timed(
            f"IK along the line ({SAMPLES} samples) and timing",
            paths.plan_path,
            kin,
            fid,
            q0,
            wps,
            settings,
        )
        scene = timed(
            "collision model (meshes, hulls, pairs, home contacts)",
            collision_scene,
            kin,
            src,
            partial(resolve_mesh_path, src=src),
            print,
            None,
            settings.size,
        )
        report = timed(
            "checks (limits, jumps, deviation, collisions over every step)",
            path_checks.check_path,
            kin,
            motion,
            fid,
            settings,
            True,
            scene.sweep,
        )
        assert report.ok, report.findings
        timed("CSV text", path_csv_text, kin, motion, True)
    return best


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=5, help="timed runs per figure (default 5)")
    ap.add_argument("--keep", action="store_true", help="keep the temporary directory")
    args = ap.parse_args()
    robosim = robosim_command()
    via, step = waypoint()
    with workdir("bench_path_", args.keep) as tmp:
        out = tmp / "path.csv"
        path_cmd = [
            *robosim, "path", ROBOT, "--frame", FRAME, "-j", START, "--via", via,
            "--step", repr(step), "--check", "-o", str(out),
        ]  # fmt: skip
        fk_cmd = [*robosim, "fk", ROBOT, "--frame", FRAME]
        print(f"path: {' '.join(path_cmd[len(robosim) :])}")
        path_times, fk_times = [], []
        last = None
        for _ in range(args.runs):
            elapsed, last = run(path_cmd, tmp)
            path_times.append(elapsed)
            fk_times.append(run(fk_cmd, tmp)[0])
        path_t, fk_t = Timing(path_times), Timing(fk_times)
        with out.open() as fh:
            samples = sum(1 for _ in csv.reader(fh)) - 1
        passed = last is not None and "every check passed" in last.stdout
        print(f"robosim path ({samples} samples, --check): {path_t}")
        print(f"robosim fk {ROBOT} --frame {FRAME} (anchor): {fk_t}")
        phases = in_process(via, step, args.runs)
        print("in-process, best of each phase:")
        for name, seconds in phases.items():
            print(f"  {name}: {seconds * 1000:.1f} ms")
    rows = [
        row(
            f"robosim path {ROBOT}, {SAMPLES}-step line, --check",
            f"{path_t.best:.3f} s",
            f"< {PATH_MAX_S} s",
            path_t.best < PATH_MAX_S,
        ),
        row(f"robosim fk {ROBOT} --frame {FRAME} (anchor)", f"{fk_t.best:.3f} s"),
        row("path minus fk start-up", f"{path_t.best - fk_t.best:.3f} s"),
        row(
            "samples written / checks",
            f"{samples} / {'passed' if passed else 'FAILED'}",
            f"{SAMPLES + 1} / passed",
            samples == SAMPLES + 1 and passed,
        ),  # fmt: skip
        *(
            row(f"in-process: {name}", f"{seconds * 1000:.1f} ms")
            for name, seconds in phases.items()
        ),
    ]
    return print_summary(f"best of {args.runs} whole runs, alternating", rows)


if __name__ == "__main__":
    raise SystemExit(main())
