"""Inverse-kinematics benchmark: robosim's IkSolver beside roboticstoolbox-python's
`ik_LM` (C++) and TRAC-IK (pytracik), on TRAC-IK's protocol, in one run.

Run from anywhere:

    python bench/bench_ik.py [--n 1000] [--seed 0] [--robots panda,ur5_robot,kinova]
                             [--unreachable 200] [--batch 2000] [--batch-big 10000]
                             [--runs 3] [--wall] [--keep]

Part 1, in process, per robot (issue 24's table). N random reachable targets: the
pose of the arm's end frame, by Pinocchio's framesForwardKinematics on the URDF
directly, at a configuration uniform within the joint limits (continuous joints in
[-pi, pi)), seeded. Every solver starts from the middle of the joint ranges, target
by target in turn (so drift in the machine's speed hits all alike), and a result
counts as solved when Pinocchio, run here on the returned joint values, puts the
frame within 1e-5 m and 1e-4 rad of the target and every joint is within its
limits. A solver that says it succeeded where Pinocchio disagrees makes a "wrong
success claim".
  (a) robosim: `IkSolver(kin, frame)` with the library's defaults (tolerances
      1e-6 m and 1e-5 rad, at most 1000 iterations and 100 restarts);
  (b) roboticstoolbox-python's `Robot.ik_LM` (C++), on the same URDF without its
      meshes: Tep the target, q0 the mid-range seed, tol 5e-11 (its tolerance is on
      E = 0.5 e^T e, so 5e-11 is |e| <= 1e-5; its default 1e-6 misses by up to mm),
      30 iterations x 100 searches, joint limits on;
  (c) TRAC-IK (pytracik), Speed mode, 5 ms timeout, eps 1e-5/sqrt(3) per axis.
Times are the CPU time of this thread (time.thread_time) unless --wall.
Targets: robosim's mean time per target <= ik_LM's on each robot, robosim's
success >= 99.9 % and no wrong success claim.

Part 2, unreachable targets, per robot: --unreachable targets outside the arm's
workspace, half far away (twice robosim's reach bound from the first joint) and
half just beyond the farthest of 20,000 sampled poses (the reach bound is loose
there, so only the search can say). Target: every failure said within 5 ms,
each with a reason (IkResult.stop: "beyond reach" or "stopped improving"), none
by a time limit.

Part 3, whole processes on panda (panda_hand): `robosim ik panda --frame
panda_hand --batch T.csv -o q.npy` on --batch targets and on one; the cost of
each extra target, (t_batch - t_one) / (batch - 1), beside ik_LM's in-process
time per target on the same targets (mid seed, tol 5e-11, 30 x 100). Then
--batch-big targets with `--workers 1` and with every core, as whole processes
and the solving alone in process, beside the machine's own floor: a plain Python
loop alone and one per core forked side by side (their ratio over the cores is
the best every core can do against one; 0.5 with two independent cores). With
--against REV, the big batch with REV's code too. Targets: the extra target's
cost <= ik_LM's; every core in <= 0.5 x one core's time; the rows identical.

Exit status: 0 when every target passes, 1 otherwise (2 when a command fails).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import Timing, print_summary, robosim_command, row, run, workdir

SUCCESS_MIN = 99.9  # percent, each robot
FAIL_MAX_MS = 5.0  # an unreachable target's failure, each
POSITION_TOL = 1e-5  # m, the protocol's check
ANGLE_TOL = 1e-4  # rad
LIMIT_SLACK = 1e-9
RTB_TOL = 5e-11
PARALLEL_MAX = 0.5  # every core / one core, 2 cores

ROBOTS = {  # example-robot-data names and the arm's end frame
    "panda": "panda_link8",  # TRAC-IK's Panda chain ends at panda_link8
    "ur5_robot": "tool0",
    "kinova": "j2s6s200_end_effector",
}


class Peers:
    """The solvers beside robosim that this machine has (None for each missing)."""

    def __init__(self) -> None:
        try:
            import roboticstoolbox as rtb
        except ImportError:
            rtb = None
        try:
            import pytracik
        except ImportError:
            pytracik = None
        self.rtb, self.tracik = rtb, pytracik


def bare_urdf(urdf: Path, out: Path) -> Path:
    """The URDF without visual and collision elements (no mesh to find), for the peers."""
    tree = ET.parse(urdf)
    for link in tree.getroot().iter("link"):
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)
    tree.write(out)
    return out


def root_link(urdf: Path) -> str:
    root = ET.parse(urdf).getroot()
    children = {j.find("child").get("link") for j in root.findall("joint")}
    return next(ln.get("name") for ln in root.findall("link") if ln.get("name") not in children)


def joint_ranges(model):
    """Per 1-dof joint: (idx_q, nq, lower, upper); continuous joints (nq 2) in [-pi, pi)."""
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
    return all(
        nq != 1 or lo - LIMIT_SLACK <= q[iq] <= hi + LIMIT_SLACK for iq, nq, lo, hi in ranges
    )


def accurate(model, data, fid, q, target) -> bool:
    """The frame within the protocol's tolerances of the target: Pinocchio, directly."""
    import pinocchio as pin

    pin.framesForwardKinematics(model, data, q)
    err = data.oMf[fid].actInv(target)
    return (
        float(np.linalg.norm(err.translation)) <= POSITION_TOL
        and float(np.linalg.norm(pin.log3(err.rotation))) <= ANGLE_TOL
    )


class Tally:
    def __init__(self, name: str) -> None:
        self.name = name
        self.ok = self.wrong = 0
        self.times: list[float] = []

    def add(self, claimed: bool, good: bool, seconds: float) -> None:
        self.ok += claimed and good
        self.wrong += claimed and not good
        self.times.append(seconds)

    def percent(self) -> float:
        return 100.0 * self.ok / max(1, len(self.times))

    def mean_ms(self) -> float:
        return 1e3 * float(np.mean(self.times)) if self.times else math.nan

    def text(self) -> str:
        t = np.array(self.times) * 1e3
        return (
            f"{self.name:28s} {self.percent():6.2f}% solved, mean {self.mean_ms():.3f} ms, "
            f"median {np.median(t):.3f} ms, p99 {np.percentile(t, 99):.3f} ms, "
            f"wrong claims {self.wrong}"
        )


class Setup:
    """One robot as each solver loads it."""

    def __init__(self, name: str, frame: str, peers: Peers, tmp: Path) -> None:
        import pinocchio as pin

        from robosim_cli.kinematics.layer import kinematics_of
        from robosim_cli.sources.robot_source import bundled_robots, resolve_source

        self.name, self.frame = name, frame
        self.urdf = bundled_robots()[name]
        self.model = pin.buildModelFromUrdf(str(self.urdf))
        self.data = self.model.createData()
        self.fid = self.model.getFrameId(frame)
        self.kin = kinematics_of(resolve_source(name, None, []))
        if self.kin.model.nq != self.model.nq:
            raise SystemExit(f"{name}: robosim's model is not Pinocchio's (nq)")
        self.ranges = joint_ranges(self.model)
        self.lo = np.array([r[2] for r in self.ranges])
        self.hi = np.array([r[3] for r in self.ranges])
        self.mid_values = (self.lo + self.hi) / 2
        self.mid = configuration(self.model, self.ranges, self.mid_values)
        # The chain's joints (the peers solve for those only), as indices into ranges.
        chain = set(self.model.supports[self.model.frames[self.fid].parentJoint])
        iq = {self.model.joints[j].idx_q for j in chain if j > 0}
        self.chain = [k for k, r in enumerate(self.ranges) if r[0] in iq]
        bare = bare_urdf(self.urdf, tmp / f"{name}.urdf")
        self.rtb = None
        if peers.rtb:
            import warnings

            with warnings.catch_warnings():
                warnings.simplefilter("ignore", DeprecationWarning)
                self.rtb = peers.rtb.Robot.URDF(str(bare)).ets(end=frame)  # ETS: the chain
        self.tracik = None
        self._ik = peers.tracik.ik if peers.tracik else None
        if peers.tracik:
            t = peers.tracik
            text = bare.read_text()
            self.tracik = t.TRAC_IK(
                root_link(bare), frame, text, 0.005, 1e-5 / math.sqrt(3), t.SolveType.Speed
            )
            # pytracik reads no limits from the URDF (all 0): give it Pinocchio's
            t.set_joint_limits(self.tracik, self.lo[self.chain], self.hi[self.chain])

    def targets(self, n: int, seed: int) -> list:
        import pinocchio as pin

        rng = np.random.default_rng(seed)
        out = []
        for _ in range(n):
            q = configuration(self.model, self.ranges, rng.uniform(self.lo, self.hi))
            pin.framesForwardKinematics(self.model, self.data, q)
            out.append(self.data.oMf[self.fid].copy())
        return out

    def rtb_solve(self, target):
        """ik_LM's (claimed success, q as Pinocchio's configuration)."""
        sol = self.rtb.ik_LM(
            target.homogeneous, q0=self.mid_values[self.chain], ilimit=30, slimit=100,
            tol=RTB_TOL, joint_limits=True,
        )  # fmt: skip
        return bool(sol.success), self.on_chain(sol.q)

    def on_chain(self, values) -> np.ndarray:
        """Pinocchio's configuration with the chain's joints at `values`, the rest mid-range."""
        full = self.mid_values.copy()
        full[self.chain] = values
        return configuration(self.model, self.ranges, full)

    def tracik_solve(self, target):
        import pinocchio as pin

        quat = pin.Quaternion(target.rotation)
        x, y, z = target.translation
        seed = self.mid_values[self.chain]
        out = np.asarray(self._ik(self.tracik, seed, x, y, z, quat.x, quat.y, quat.z, quat.w))
        ok = out[0] >= 0  # [status, q...]: TRAC-IK's return code first, negative on failure
        return bool(ok), self.on_chain(out[1:] if ok else seed)


def bench_reachable(setup: Setup, args, clock) -> dict[str, Tally]:
    from robosim_cli.motion.ik import IkSolver

    solver = IkSolver(setup.kin, setup.kin.frame_id(setup.frame))
    tallies = {"robosim": Tally("(a) robosim IkSolver")}
    if setup.rtb is not None:
        tallies["rtb"] = Tally("(b) roboticstoolbox ik_LM")
    if setup.tracik is not None:
        tallies["tracik"] = Tally("(c) TRAC-IK (pytracik)")
    model, data, fid = setup.model, setup.data, setup.fid
    for target in setup.targets(args.n, args.seed):
        t0 = clock()
        result = solver.solve(target, setup.mid)
        seconds = clock() - t0
        good = accurate(model, data, fid, result.q, target) and within_limits(
            setup.ranges, result.q
        )
        tallies["robosim"].add(result.success, good, seconds)
        for key, solve in (("rtb", setup.rtb_solve), ("tracik", setup.tracik_solve)):
            if key not in tallies:
                continue
            t0 = clock()
            claimed, q = solve(target)
            seconds = clock() - t0
            good = accurate(model, data, fid, q, target) and within_limits(setup.ranges, q)
            tallies[key].add(claimed, good, seconds)
    return tallies


def unreachable_targets(setup: Setup, n: int, seed: int) -> list:
    """Half at twice the reach bound from the first joint, half just beyond the farthest
    sampled pose, each in a random direction with a random orientation."""
    import pinocchio as pin

    from robosim_cli.motion.ik import IkSolver

    solver = IkSolver(setup.kin, setup.kin.frame_id(setup.frame))
    reach = solver.reach
    origin = reach.origin if reach.origin is not None else np.zeros(3)
    sampled = setup.targets(20_000, seed + 1)
    farthest = max(float(np.linalg.norm(t.translation - origin)) for t in sampled)
    rng = np.random.default_rng(seed + 2)
    out = []
    for k in range(n):
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        radius = 2 * reach.bound if k % 2 == 0 else farthest * 1.02
        rot = pin.exp3(rng.normal(size=3))
        out.append(pin.SE3(rot, origin + radius * d))
    return out, farthest, reach.bound


def bench_unreachable(setup: Setup, args, clock):
    from robosim_cli.motion.ik import IkSolver

    solver = IkSolver(setup.kin, setup.kin.frame_id(setup.frame))
    targets, farthest, bound = unreachable_targets(setup, args.unreachable, args.seed)
    times, reasons, rtb_times = [], {}, []
    wrong = 0
    for target in targets:
        t0 = clock()
        result = solver.solve(target, setup.mid)
        times.append(clock() - t0)
        wrong += result.success
        reasons[result.stop] = reasons.get(result.stop, 0) + 1
        if setup.rtb is not None:
            t0 = clock()
            setup.rtb_solve(target)
            rtb_times.append(clock() - t0)
    return np.array(times), reasons, wrong, np.array(rtb_times), farthest, bound


def write_targets(path: Path, targets) -> None:
    import pinocchio as pin

    lines = ["x,y,z,roll,pitch,yaw"]
    for t in targets:
        rpy = np.degrees(pin.rpy.matrixToRpy(t.rotation))
        lines.append(",".join(repr(float(v)) for v in (*t.translation, *rpy)))
    path.write_text("\n".join(lines) + "\n")


def bench_batch(args, peers: Peers, tmp: Path, clock) -> list:
    """Part 3 (see the module); the summary's rows."""
    setup = Setup("panda", "panda_hand", peers, tmp)
    robosim = robosim_command()
    targets = setup.targets(max(args.batch, args.batch_big), args.seed + 3)
    many, one, big = tmp / "many.csv", tmp / "one.csv", tmp / "big.csv"
    write_targets(many, targets[: args.batch])
    write_targets(one, targets[:1])
    write_targets(big, targets[: args.batch_big])
    base = [*robosim, "ik", "panda", "--frame", "panda_hand", "--batch"]
    t_many, t_one = [], []
    for _ in range(args.runs):  # alternate
        t_many.append(run([*base, str(many), "-o", str(tmp / "many.npy")], tmp)[0])
        t_one.append(run([*base, str(one), "-o", str(tmp / "one.npy")], tmp)[0])
    extra = (Timing(t_many).best - Timing(t_one).best) / (args.batch - 1)
    rows = [
        row(f"ik --batch {args.batch:,} panda, whole process", f"{Timing(t_many).best:.3f} s"),
        row("ik --batch 1 panda, whole process", f"{Timing(t_one).best:.3f} s"),
    ]
    print(f"  robosim ik --batch, {args.batch:,} targets: {Timing(t_many)}")
    print(f"  robosim ik --batch, 1 target: {Timing(t_one)}")
    if setup.rtb is not None:
        seconds = []
        for target in targets[: args.batch]:
            t0 = clock()
            setup.rtb_solve(target)
            seconds.append(clock() - t0)
        rtb_ms = 1e3 * float(np.mean(seconds))
        print(f"  ik_LM in process on the same targets: {rtb_ms:.3f} ms per target")
        rows.append(
            row(
                "ik --batch: each extra target vs ik_LM",
                f"{extra * 1e3:.3f} ms vs {rtb_ms:.3f} ms",
                "<= ik_LM",
                extra * 1e3 <= rtb_ms,
            )
        )
    print(f"  each extra target: {extra * 1e3:.3f} ms")
    t_single, t_all = [], []
    for _ in range(args.runs):
        t_single.append(
            run([*base, str(big), "--workers", "1", "-o", str(tmp / "big1.npy")], tmp)[0]
        )
        t_all.append(run([*base, str(big), "-o", str(tmp / "big.npy")], tmp)[0])
    same = np.array_equal(np.load(tmp / "big1.npy"), np.load(tmp / "big.npy"))
    ratio = Timing(t_all).best / Timing(t_single).best
    print(f"  {args.batch_big:,} targets, one worker: {Timing(t_single)}")
    print(f"  {args.batch_big:,} targets, {os.cpu_count()} workers: {Timing(t_all)}")
    solving = in_process_scaling(setup, targets[: args.batch_big], args.runs)
    floor = cores_floor(args.runs)
    rows += [
        row(
            f"ik --batch {args.batch_big:,}: every core / one, whole process",
            f"{ratio:.3f} ({Timing(t_all).best:.2f} / {Timing(t_single).best:.2f} s)",
            f"<= {PARALLEL_MAX}",
            ratio <= PARALLEL_MAX,
        ),
        row(
            f"ik --batch {args.batch_big:,}: every core / one, solving in process",
            f"{solving[0]:.3f} ({solving[2]:.2f} / {solving[1]:.2f} s)",
            f"<= {PARALLEL_MAX}",
            solving[0] <= PARALLEL_MAX,
        ),
        row(
            "ik --batch rows, one worker vs every core",
            "identical" if same else "DIFFER",
            "identical",
            same,
        ),
        row("the machine's floor: cores side by side / 1 alone, halved", f"{floor:.3f}"),
    ]
    if args.against:
        old = against(args.against, [*base, str(big), "-o", str(tmp / "old.npy")], tmp)
        print(f"  {args.batch_big:,} targets, the code of {args.against} (one process): {old}")
        r = Timing(t_all).best / old.best
        rows.append(
            row(
                f"ik --batch {args.batch_big:,}: every core / {args.against}'s single process",
                f"{r:.3f} ({Timing(t_all).best:.2f} / {old.best:.2f} s)",
                f"<= {PARALLEL_MAX}",
                r <= PARALLEL_MAX,
            )  # fmt: skip
        )
    return rows


def in_process_scaling(setup: Setup, poses, runs: int) -> tuple[float, float, float]:
    """The batch's solving alone (motion.targets.solve_blocks, no start-up, no reading
    or writing), wall time, one worker and every core alternately, best of `runs`:
    (ratio, one worker's seconds, every core's)."""
    from robosim_cli.motion.ik import IkSolver
    from robosim_cli.motion.targets import Targets, solve_blocks

    solver = IkSolver(setup.kin, setup.kin.frame_id(setup.frame))
    xyz = np.array([p.translation for p in poses])
    targets = Targets(xyz, np.array([p.rotation for p in poses]), None, "quat")
    seed = setup.kin.configuration({}, limits=False)
    best = {1: math.inf, None: math.inf}
    for _ in range(runs):
        for workers in best:
            t0 = time.perf_counter()
            for _ in solve_blocks(solver, setup.kin, targets, seed, None, workers):
                pass
            best[workers] = min(best[workers], time.perf_counter() - t0)
    print(
        f"  solving {len(poses):,} targets in process: one worker {best[1]:.3f} s, "
        f"every core {best[None]:.3f} s"
    )
    return best[None] / best[1], best[1], best[None]


def _spin() -> None:
    s = 0
    for i in range(10_000_000):
        s += i


def cores_floor(runs: int) -> float:
    """What this machine's cores allow: a plain Python loop run alone, then one per
    core forked side by side (wall time, best of `runs`); that ratio over the number
    of cores is the best a batch on every core can be against one (1 / cores when
    the cores are independent)."""
    alone = side = math.inf
    n = os.cpu_count() or 1
    for _ in range(runs):
        t0 = time.perf_counter()
        _spin()
        alone = min(alone, time.perf_counter() - t0)
        t0 = time.perf_counter()
        pids = []
        for _ in range(n - 1):
            pid = os.fork()
            if pid == 0:
                _spin()
                os._exit(0)
            pids.append(pid)
        _spin()
        for pid in pids:
            os.waitpid(pid, 0)
        side = min(side, time.perf_counter() - t0)
    print(f"  a plain loop alone {alone:.3f} s, {n} side by side {side:.3f} s")
    return side / alone / n


def against(rev: str, argv: list[str], tmp: Path) -> Timing:
    """`argv` (robosim ... without --workers) with the code of git revision `rev`, from a
    temporary worktree on PYTHONPATH, run from `tmp` (so no checkout shadows it)."""
    import subprocess

    repo = Path(__file__).resolve().parent.parent
    old = tmp / "old-code"
    subprocess.run(["git", "-C", str(repo), "worktree", "add", "--detach", str(old), rev],
                   check=True, capture_output=True)  # fmt: skip
    try:
        env = {**os.environ, "PYTHONPATH": str(old)}
        cmd = [sys.executable, "-m", "robosim_cli.cli", *argv[argv.index("ik") :]]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, cwd=tmp, env=env, capture_output=True, text=True,
                              stdin=subprocess.DEVNULL)  # fmt: skip
        seconds = time.perf_counter() - t0
        if proc.returncode != 0:
            raise SystemExit(f"{rev}: {' '.join(cmd)} failed: {proc.stderr[-2000:]}")
    finally:
        subprocess.run(["git", "-C", str(repo), "worktree", "remove", "--force", str(old)],
                       check=False, capture_output=True)  # fmt: skip
    return Timing([seconds])


def robot_rows(name: str, tallies: dict[str, Tally], unreachable) -> list:
    ours = tallies["robosim"]
    rows = [
        row(
            f"{name} robosim success",
            f"{ours.percent():.2f}%",
            f">= {SUCCESS_MIN}%",
            ours.percent() >= SUCCESS_MIN,
        ),  # fmt: skip
        row(f"{name} wrong success claims", str(ours.wrong), "0", ours.wrong == 0),
    ]
    if "rtb" in tallies:
        rtb = tallies["rtb"]
        rows.append(
            row(
                f"{name} time: robosim vs ik_LM",
                f"{ours.mean_ms():.3f} vs {rtb.mean_ms():.3f} ms ({rtb.percent():.1f}%)",
                "<= ik_LM",
                ours.mean_ms() <= rtb.mean_ms(),
            )
        )
    if "tracik" in tallies:
        t = tallies["tracik"]
        rows.append(row(f"{name} TRAC-IK", f"{t.percent():.2f}%, {t.mean_ms():.3f} ms"))
    times, reasons, wrong, _, _, _ = unreachable
    worst = 1e3 * float(times.max())
    said = all(r in ("beyond reach", "stopped improving") for r in reasons)
    rows += [
        row(
            f"{name} unreachable: slowest failure",
            f"{worst:.2f} ms",
            f"<= {FAIL_MAX_MS} ms",
            worst <= FAIL_MAX_MS and wrong == 0,
        ),  # fmt: skip
        row(
            f"{name} unreachable: reasons",
            ", ".join(f"{k} {v}" for k, v in reasons.items()),
            "a reason each",
            said,
        ),  # fmt: skip
    ]
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=1000, help="reachable targets per robot (1000)")
    ap.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    ap.add_argument("--robots", default=",".join(ROBOTS), help="comma-separated names")
    ap.add_argument("--unreachable", type=int, default=200, help="unreachable targets (200)")
    ap.add_argument("--batch", type=int, default=2000, help="part 3's batch (2000)")
    ap.add_argument("--batch-big", type=int, default=10_000, help="part 3's big batch (10000)")
    ap.add_argument("--runs", type=int, default=3, help="whole-process runs (3)")
    ap.add_argument("--wall", action="store_true", help="wall time instead of CPU time")
    ap.add_argument("--keep", action="store_true", help="keep the temporary directory")
    ap.add_argument("--no-batch", action="store_true", help="leave part 3 out")
    ap.add_argument("--against", metavar="REV", help="part 3's big batch with REV's code too")
    args = ap.parse_args()
    clock = time.perf_counter if args.wall else time.thread_time
    clock_name = "wall time" if args.wall else "CPU time of the solving thread"
    peers = Peers()
    print(f"python: {sys.executable} ({sys.version.split()[0]})")
    print(
        "peers: "
        + ", ".join(
            f"{n} {'yes' if p else 'not installed'}"
            for n, p in (("roboticstoolbox-python", peers.rtb), ("pytracik", peers.tracik))
        )
    )
    print(
        f"protocol: {args.n:,} random reachable 6-D targets per robot (seed {args.seed}), "
        f"seeded from mid-range, solved = within {POSITION_TOL:g} m and {ANGLE_TOL:g} rad by "
        f"Pinocchio and within the limits; {clock_name}"
    )
    print()
    rows = []
    with workdir("robosim-bench-ik-", args.keep) as tmp:
        for name in [r for r in args.robots.split(",") if r]:
            frame = ROBOTS[name]
            print(f"== {name}, frame {frame} ==")
            setup = Setup(name, frame, peers, tmp)
            tallies = bench_reachable(setup, args, clock)
            for t in tallies.values():
                print("  " + t.text())
            unreachable = bench_unreachable(setup, args, clock)
            times, reasons, wrong, rtb_times, farthest, bound = unreachable
            print(
                f"  unreachable ({args.unreachable}: half at 2 x the reach bound {bound:.3f} m, "
                f"half at 1.02 x the farthest sampled {farthest:.3f} m): robosim fails in "
                f"mean {1e3 * times.mean():.3f} ms, slowest {1e3 * times.max():.3f} ms; "
                f"reasons {reasons}; wrong claims {wrong}"
                + (f"; ik_LM mean {1e3 * rtb_times.mean():.3f} ms" if len(rtb_times) else "")
            )
            print()
            rows += robot_rows(name, tallies, unreachable)
        if not args.no_batch:
            print("== whole processes: robosim ik panda --frame panda_hand --batch ==")
            rows += bench_batch(args, peers, tmp, clock)
    print()
    return print_summary(f"{args.n:,} targets per robot, {clock_name}", rows)


if __name__ == "__main__":
    sys.exit(main())
