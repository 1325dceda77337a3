"""Inverse-kinematics benchmark: robosim's IkSolver on TRAC-IK's protocol, side by side
with a plain damped-least-squares CLIK loop over Pinocchio.

Run from anywhere:

    python bench/bench_ik.py [--n 10000] [--seed 0] [--cap-ms 5] [--max-iterations 1000]
                             [--wall] [--startup-runs 5] [--robots panda,ur5_robot,kinova]

The protocol (TRAC-IK's, v1.4.6): N random reachable targets per robot, each the
pose of the arm's end frame, by Pinocchio's framesForwardKinematics on the URDF
directly, at a random configuration uniform within the joint limits (continuous
joints in [-pi, pi)), seeded; the full 6-D pose is asked for; every solve starts
from the middle of the joint ranges (0 for continuous joints) and gets at most
--cap-ms per target. A solve succeeds when the frame is within 1e-6 m and 1e-5
rad of the target, checked here by Pinocchio run directly on the returned
configuration, and every joint is within its limits.

Three solvers, target by target in turn (so that drift in the machine's speed
hits all alike), each under the same caps (the time cap and --max-iterations):
  (a) robosim: `IkSolver(kin, frame)`, its defaults but the caps; beside it the
      same solver bounded by --max-iterations only (no clock: the same figure on
      any machine), with the 99.9th percentile of its iterations and the time
      per iteration measured here, which say what the time cap takes;
  (b) CLIK as Pinocchio's documentation writes it (examples/inverse-kinematics.py,
      for a frame): fixed damping 1e-12, step dt 0.1, no limits, no restarts;
  (c) the same loop with dt 1 and damping 1e-6 (Gauss-Newton steps), for
      comparison.
Times are CPU time of this thread (time.thread_time) unless --wall: on a shared
machine the other jobs then slow neither the figures nor the 5 ms cap. The
anchor beside them is TRAC-IK's published table (its C++, wall time).

Targets: robosim's success >= 99.9 % on each robot, every success accurate when
checked by Pinocchio, and robosim's mean time per target <= 0.5 x the
documentation CLIK's. Then one whole process: `robosim ik ur5_robot --frame tool0
--target ... --rpy ...` beside `robosim fk ur5_robot --frame tool0`, start-up
included, and a check with `python -X importtime` that it imports none of
trimesh, yourdfpy, matplotlib, viser.

Exit status: 0 when every target passes, 1 otherwise (2 when a command fails).
"""

from __future__ import annotations

import argparse
import math
import re
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import Timing, print_summary, robosim_command, row, run, workdir

SUCCESS_MIN = 99.9  # percent, each robot
TIME_RATIO_MAX = 0.5  # robosim's mean time / the documentation CLIK's
POSITION_TOL = 1e-6  # m
ANGLE_TOL = 1e-5  # rad
LIMIT_SLACK = 1e-9
HEAVY_MODULES = ("trimesh", "yourdfpy", "matplotlib", "viser")

# example-robot-data names and the arm's end frame.
ROBOTS = {
    "panda": "panda_link8",  # TRAC-IK's Panda chain ends at panda_link8
    "ur5_robot": "tool0",
    "kinova": "j2s6s200_end_effector",
}
ANCHOR = {  # TRAC-IK v1.4.6's published table as the issue quotes it (C++, 5 ms timeout)
    "panda": "TRAC-IK Panda 99.70% at 0.38 ms; KDL 27-92% over the table's robots",
    "ur5_robot": "no UR5 figure quoted; TRAC-IK iiwa 99.84%, KDL 27-92%",
    "kinova": "TRAC-IK Jaco2 99.78%; KDL 27-92%",
}
STARTUP_ARGS = ["ur5_robot", "--frame", "tool0", "--target", "0.4 0.2 0.3", "--rpy", "180 0 90"]


def clik(model, data, fid, target, q0, dt, damping, max_iterations, deadline, clock):
    """Pinocchio's documented CLIK loop for a frame: the error log6(oMf^-1 target)
    in the frame, J = -Jlog6(err^-1) J_local, v = -J^T (J J^T + damping I)^-1 err,
    q <- integrate(q, v dt). Returns (q, converged, iterations)."""
    import pinocchio as pin

    q = q0.copy()
    eye = np.eye(6)
    tol2, atol2 = POSITION_TOL**2, ANGLE_TOL**2
    for i in range(max_iterations + 1):
        pin.framesForwardKinematics(model, data, q)
        i_m_d = data.oMf[fid].actInv(target)
        err = pin.log6(i_m_d).vector
        p = i_m_d.translation
        if p @ p <= tol2 and err[3:] @ err[3:] <= atol2:
            return q, True, i
        if i == max_iterations or clock() > deadline:
            return q, False, i
        jac = pin.computeFrameJacobian(model, data, q, fid)
        jac = -pin.Jlog6(i_m_d.inverse()) @ jac
        v = -jac.T @ np.linalg.solve(jac @ jac.T + damping * eye, err)
        q = pin.integrate(model, q, v * dt)
    return q, False, max_iterations


def joint_ranges(model):
    """Per 1-dof joint: (idx_q, nq, lower, upper); continuous joints (nq 2) unbounded."""
    out = []
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        if j.nq == 1:
            lo, hi = model.lowerPositionLimit[j.idx_q], model.upperPositionLimit[j.idx_q]
            out.append((j.idx_q, 1, float(lo), float(hi)))
        elif j.nq == 2:
            out.append((j.idx_q, 2, -math.pi, math.pi))
    return out


def configuration(model, ranges, values):
    import pinocchio as pin

    q = pin.neutral(model)
    for (iq, nq, _, _), v in zip(ranges, values):
        if nq == 2:
            q[iq], q[iq + 1] = math.cos(v), math.sin(v)
        else:
            q[iq] = v
    return q


def within_limits(ranges, q) -> bool:
    for iq, nq, lo, hi in ranges:
        if nq == 1 and not lo - LIMIT_SLACK <= q[iq] <= hi + LIMIT_SLACK:
            return False
    return True


def accurate(model, data, fid, q, target) -> bool:
    """The frame within 1e-6 m and 1e-5 rad of the target: Pinocchio, directly."""
    import pinocchio as pin

    pin.framesForwardKinematics(model, data, q)
    err = data.oMf[fid].actInv(target)
    return (
        float(np.linalg.norm(err.translation)) <= POSITION_TOL
        and float(np.linalg.norm(pin.log3(err.rotation))) <= ANGLE_TOL
    )


class Tally:
    def __init__(self) -> None:
        self.ok = 0
        self.times: list[float] = []

    def add(self, ok: bool, seconds: float) -> None:
        self.ok += ok
        self.times.append(seconds)

    def percent(self) -> float:
        return 100.0 * self.ok / max(1, len(self.times))

    def mean_ms(self) -> float:
        return 1e3 * float(np.mean(self.times)) if self.times else math.nan

    def text(self) -> str:
        t = np.array(self.times) * 1e3
        return (
            f"{self.percent():6.2f}% solved, mean {self.mean_ms():.3f} ms, median "
            f"{np.median(t):.3f} ms, p99 {np.percentile(t, 99):.3f} ms"
        )


def bench_robot(name, frame, args, clock):
    import pinocchio as pin

    from robosim_cli.kinematics.layer import kinematics_of
    from robosim_cli.motion.ik import IkSolver
    from robosim_cli.sources.robot_source import bundled_robots, resolve_source

    urdf = bundled_robots()[name]
    model = pin.buildModelFromUrdf(str(urdf))  # the checks' and the CLIK's, directly
    data, clik_data = model.createData(), model.createData()
    fid = model.getFrameId(frame)
    kin = kinematics_of(resolve_source(name, None, []))
    if kin.model.nq != model.nq or [kin.model.names[i] for i in range(kin.model.njoints)] != [
        model.names[i] for i in range(model.njoints)
    ]:
        raise SystemExit(f"{name}: robosim's model is not Pinocchio's (joint order, nq)")
    cap = args.cap_ms / 1e3
    solver = IkSolver(
        kin,
        kin.frame_id(frame),
        max_iterations=args.max_iterations,
        max_restarts=10**9,  # the caps bound the work
        time_limit=cap,
        clock=clock,
    )
    uncapped = IkSolver(  # the same, bounded by iterations only: independent of the machine
        kin, kin.frame_id(frame), max_iterations=args.max_iterations, max_restarts=10**9
    )
    ranges = joint_ranges(model)
    rng = np.random.default_rng(args.seed)
    lo = np.array([r[2] for r in ranges])
    hi = np.array([r[3] for r in ranges])
    mid = configuration(model, ranges, [(a + b) / 2 for a, b in zip(lo, hi)])
    ours, doc, gauss, free = Tally(), Tally(), Tally(), Tally()
    inaccurate = out_of_limits = 0
    iterations, restarts, free_iterations = [], [], []
    for _ in range(args.n):
        q_true = configuration(model, ranges, rng.uniform(lo, hi))
        pin.framesForwardKinematics(model, data, q_true)
        target = data.oMf[fid].copy()

        t0 = clock()
        result = solver.solve(target, mid)
        seconds = clock() - t0
        good = accurate(model, data, fid, result.q, target)
        limits = within_limits(ranges, result.q)
        if result.success and not good:
            inaccurate += 1
        if result.success and not limits:
            out_of_limits += 1
        ours.add(result.success and good and limits, seconds)
        iterations.append(result.iterations)
        restarts.append(result.restarts)
        t0 = clock()
        other = uncapped.solve(target, mid)
        seconds = clock() - t0
        free.add(other.success and accurate(model, data, fid, other.q, target), seconds)
        free_iterations.append(other.iterations)

        for tally, dt, damping in ((doc, 0.1, 1e-12), (gauss, 1.0, 1e-6)):
            t0 = clock()
            q, converged, _ = clik(
                model, clik_data, fid, target, mid, dt, damping, args.max_iterations,
                t0 + cap, clock,
            )  # fmt: skip
            seconds = clock() - t0
            tally.add(converged and within_limits(ranges, q), seconds)
    per_iteration = sum(ours.times) / max(1, sum(iterations))
    return (
        ours,
        doc,
        gauss,
        free,
        free_iterations,
        per_iteration,
        inaccurate,
        out_of_limits,
        iterations,
        restarts,
    )


IMPORT_LINE = re.compile(r"^import time:\s+\d+\s+\|\s+\d+\s+\|\s*(\S+)\s*$")


def heavy_imports(cwd: Path) -> tuple[list[str], int]:
    code = (
        "import sys; from robosim_cli.cli import main; "
        f"sys.argv = ['robosim', 'ik', *{STARTUP_ARGS!r}]; main()"
    )
    _, proc = run([sys.executable, "-X", "importtime", "-c", code], cwd)
    modules = [m.group(1) for m in map(IMPORT_LINE.match, proc.stderr.splitlines()) if m]
    return sorted({m for m in modules if m.split(".")[0] in HEAVY_MODULES}), len(modules)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=10_000, help="targets per robot (default 10000)")
    ap.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    ap.add_argument("--cap-ms", type=float, default=5.0, help="time cap per target (default 5)")
    ap.add_argument(
        "--max-iterations", type=int, default=1000, help="iteration cap, all solvers (1000)"
    )
    ap.add_argument("--wall", action="store_true", help="wall time instead of CPU time")
    ap.add_argument("--startup-runs", type=int, default=5, help="whole-process runs (5)")
    ap.add_argument("--robots", default=",".join(ROBOTS), help="comma-separated names")
    ap.add_argument("--keep", action="store_true", help="keep the temporary directory")
    args = ap.parse_args()
    clock = time.perf_counter if args.wall else time.thread_time
    clock_name = "wall time" if args.wall else "CPU time of the solving thread"
    repo = Path(__file__).resolve().parent.parent

    print(f"python: {sys.executable} ({sys.version.split()[0]})")
    print(
        f"protocol: {args.n:,} random reachable 6-D targets per robot (seed {args.seed}), "
        f"seeded from mid-range, cap {args.cap_ms:g} ms ({clock_name}) and "
        f"{args.max_iterations} iterations per target, success = within {POSITION_TOL:g} m "
        f"and {ANGLE_TOL:g} rad by Pinocchio, within limits"
    )
    print()
    rows = []
    for name in args.robots.split(","):
        frame = ROBOTS[name]
        print(f"== {name}, frame {frame} ==")
        t0 = time.perf_counter()
        out = bench_robot(name, frame, args, clock)
        ours, doc, gauss, free, free_its, per_it, inaccurate, outside, its, rs = out
        print(f"  (a) robosim IkSolver:            {ours.text()}")
        print(
            f"      iterations mean {np.mean(its):.1f} (p99 {np.percentile(its, 99):.0f}), "
            f"restarts mean {np.mean(rs):.2f}; reported successes that Pinocchio finds "
            f"inaccurate: {inaccurate}, outside the limits: {outside}"
        )
        need = np.percentile(free_its, 99.9)
        print(
            f"      {per_it * 1e6:.1f} us per iteration here; without the time cap (at most "
            f"{args.max_iterations} iterations): {free.percent():.2f}% solved, 99.9th "
            f"percentile {need:.0f} iterations (within {args.cap_ms:g} ms at "
            f"{args.cap_ms * 1e3 / max(need, 1):.0f} us per iteration)"
        )
        print(f"  (b) CLIK, Pinocchio's docs:      {doc.text()}")
        print(f"  (c) CLIK, dt 1, damping 1e-6:    {gauss.text()}")
        ratio = ours.mean_ms() / doc.mean_ms()
        print(f"  mean time robosim / CLIK (docs): {ratio:.3f}; anchor: {ANCHOR[name]}")
        print(f"  ({time.perf_counter() - t0:.0f} s)")
        print()
        rows += [
            row(
                f"{name} robosim success",
                f"{ours.percent():.2f}%",
                f">= {SUCCESS_MIN}%",
                ours.percent() >= SUCCESS_MIN,
            ),
            row(
                f"{name} successes accurate (Pinocchio)",
                f"{inaccurate + outside} wrong",
                "0 wrong",
                inaccurate + outside == 0,
            ),
            row(f"{name} robosim mean", f"{ours.mean_ms():.3f} ms"),
            row(f"{name} robosim per iteration", f"{per_it * 1e6:.1f} us"),
            row(
                f"{name} robosim, no time cap",
                f"{free.percent():.2f}%, p99.9 {need:.0f} iterations",
            ),
            row(f"{name} CLIK (docs)", f"{doc.percent():.2f}%, {doc.mean_ms():.3f} ms"),
            row(f"{name} CLIK (dt 1)", f"{gauss.percent():.2f}%, {gauss.mean_ms():.3f} ms"),
            row(
                f"{name} mean time / CLIK (docs)",
                f"{ratio:.3f}",
                f"<= {TIME_RATIO_MAX}",
                ratio <= TIME_RATIO_MAX,
            ),
            row(f"{name} anchor", ANCHOR[name]),
        ]

    robosim = robosim_command()
    with workdir("robosim-bench-ik-", args.keep) as tmp:
        print(f"== whole process: robosim ik {' '.join(STARTUP_ARGS)} ==")
        ik_times, fk_times = [], []
        for _ in range(args.startup_runs):  # alternate the two
            ik_times.append(run([*robosim, "ik", *STARTUP_ARGS], tmp)[0])
            fk_times.append(run([*robosim, "fk", "ur5_robot", "--frame", "tool0"], tmp)[0])
        t_ik, t_fk = Timing(ik_times), Timing(fk_times)
        print(f"  robosim ik: {t_ik}")
        print(f"  robosim fk ur5_robot --frame tool0 (the same start-up, one pose): {t_fk}")
        heavy, count = heavy_imports(repo)
        print(
            f"  python -X importtime: {count} modules; {', '.join(HEAVY_MODULES)}: "
            + (", ".join(heavy) if heavy else "none")
        )
        rows += [
            row("robosim ik ur5_robot, whole process", f"{t_ik.best:.3f} s"),
            row("robosim fk ur5_robot, whole process", f"{t_fk.best:.3f} s"),
            row("heavy imports in robosim ik", ", ".join(heavy) or "none", "none", not heavy),
        ]
    print()
    return print_summary(f"{args.n:,} targets per robot, {clock_name}", rows)


if __name__ == "__main__":
    sys.exit(main())
