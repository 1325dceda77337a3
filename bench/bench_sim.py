"""Simulation speed: `robosim sim` against a plain MuJoCo loop doing the same work.

    python bench/bench_sim.py [--runs 3] [--keep]

ur5_robot tracks a 10 s path (`robosim path ... --speed 0.0111 -o path.csv`, planned
once) at 1 ms steps with its position servos, recording every step's joint positions,
velocities and actuator forces.

Figures (best of --runs, in one run, side by side):
  1. robosim's simulate() in process: simulated seconds per wall second;
  2. the anchor: a plain loop on the same MJCF (`robosim compile -o ur5.xml`, loaded by
     MuJoCo from the file) that sets the same ctrl each step (the same cubic reference,
     evaluated on the step grid beforehand) and records the same arrays;
  3. the overhead robosim adds: 1 - (1) / (2), target at most 10 %;
  4. `robosim sim ur5_robot --path path.csv` as a whole process (start-up, the MJCF
     build, the report), shown.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from common import print_summary, robosim_command, row, run, time_runs, workdir  # noqa: E402

POSE = "shoulder_lift_joint=-60,elbow_joint=60,wrist_2_joint=45"
STEP = 0.001
SPEED = "0.0111"  # of the velocity limits: a path of about 10 s


def _reference(path: Path):
    import numpy as np

    from robosim_cli.simulation.sim import Reference

    rows = list(csv.reader(path.open()))
    names = [h.split(" [")[0] for h in rows[0][1:7]]
    values = np.array([[float(x) for x in r] for r in rows[1:]])
    return Reference(tuple(names), values[:, 0], np.radians(values[:, 1:7]))


def _plain(xml: Path, reference, duration: float) -> float:
    """The anchor: MuJoCo alone, the same control and records; wall seconds."""
    import mujoco
    import numpy as np

    m = mujoco.MjModel.from_xml_path(str(xml))
    m.opt.timestep = STEP
    d = mujoco.MjData(m)
    steps = int(round(duration / STEP))
    times = np.arange(steps + 1) * STEP
    q_ref = reference.grid(times)[0]
    ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in reference.joints]
    qadr, dadr = m.jnt_qposadr[ids], m.jnt_dofadr[ids]  # index arrays, as numpy likes them
    act = np.array(
        [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in reference.joints]
    )
    d.qpos[qadr] = q_ref[0]
    q, qd, tau = (np.zeros((steps + 1, len(act))) for _ in range(3))
    start = time.perf_counter()
    for k in range(1, steps + 1):
        d.ctrl[act] = q_ref[k - 1]
        mujoco.mj_step(m, d)
        q[k], qd[k], tau[k] = d.qpos[qadr], d.qvel[dadr], d.actuator_force[act]
    return time.perf_counter() - start


def _robosim(reference, duration: float) -> float:
    from robosim_cli.simulation.mjcf import MjcfOptions, build_mjcf
    from robosim_cli.simulation.sim import Settings, simulate
    from robosim_cli.sources.robot_source import resolve_source

    mjcf = build_mjcf(resolve_source("ur5_robot"), Path.cwd(), MjcfOptions(timestep=STEP))
    start_pose = dict(zip(reference.joints, reference.q[0]))
    settings = Settings(duration, STEP, "servo")
    start = time.perf_counter()
    simulate(mjcf.model, settings, start_pose, reference)
    return time.perf_counter() - start


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--keep", action="store_true")
    args = parser.parse_args()
    robosim = robosim_command()
    with workdir("robosim-bench-sim-", args.keep) as tmp:
        path, xml = tmp / "path.csv", tmp / "ur5.xml"
        run([*robosim, "path", "ur5_robot", "--frame", "tool0", "-j", POSE, "--via",
             "0.5 0.3 0.3", "--speed", SPEED, "-o", str(path)], cwd=tmp)  # fmt: skip
        run([*robosim, "compile", "ur5_robot", "-o", str(xml)], cwd=tmp)
        reference = _reference(path)
        duration = float(reference.times[-1])
        ours, plain = [], []
        for _ in range(args.runs):  # interleaved, so a busy machine slows both alike
            plain.append(_plain(xml, reference, duration))
            ours.append(_robosim(reference, duration))
        whole = time_runs([*robosim, "sim", "ur5_robot", "--path", str(path)], args.runs, cwd=tmp)
    rate_ours, rate_plain = duration / min(ours), duration / min(plain)
    overhead = 1 - rate_ours / rate_plain
    rows = [
        row(f"robosim simulate(): {duration:.2f} s simulated at 1 ms", f"{rate_ours:.1f} s/s"),
        row("plain MuJoCo loop, same MJCF and control", f"{rate_plain:.1f} s/s"),
        row("overhead robosim adds", f"{overhead:.1%}", "<= 10 %", overhead <= 0.10),
        row("robosim sim ur5_robot --path (whole process)", str(whole)),
    ]
    return print_summary(f"best of {args.runs}, interleaved", rows)


if __name__ == "__main__":
    sys.exit(main())
