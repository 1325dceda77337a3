"""Targets of inverse kinematics and batches of them: poses from positions and
quaternions, a batch solved target after target in blocks (each seeded from the
last solution in its block), on every core, and joint values read back from q."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..kinematics.layer import JointInfo, Kinematics, get_q
from ..parallel import ordered_map
from .freedom import Freedom
from .ik import TURN, IkResult, IkSolver
from .ik_search import Stop


def quaternion_matrix(quat: Sequence[float]) -> np.ndarray:
    """The rotation of a quaternion x y z w, normalised; ValueError when it is zero."""
    x, y, z, w = (float(c) for c in quat)
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not norm > 1e-12 or not math.isfinite(norm):
        raise ValueError("a quaternion of length zero is no rotation")
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def target_pose(xyz: Sequence[float], rotation: np.ndarray | None) -> pin.SE3:
    """A target as Pinocchio's SE3 (the identity rotation when only a position)."""
    rot = np.eye(3) if rotation is None else np.asarray(rotation, float)
    return pin.SE3(rot, np.asarray(xyz, float).copy())


@dataclass(frozen=True)
class Targets:
    """A batch of targets: N positions, N rotations (None: positions only), each
    row's line in a CSV file (None for .npy), and what the orientation was given as."""

    xyz: np.ndarray  # N x 3, length units
    rotations: np.ndarray | None  # N x 3 x 3
    lines: list[int] | None
    orientation: str | None  # "quat", "rpy" or None

    def pose(self, i: int) -> pin.SE3:
        return target_pose(self.xyz[i], None if self.rotations is None else self.rotations[i])

    def where(self, path: Path, i: int) -> str:
        return f"{path}:{self.lines[i]}" if self.lines else f"{path} row {i + 1}"


def angle_si(info: JointInfo, si: float) -> float:
    """A continuous joint's angle in (-pi, pi]; others as they are."""
    if info.kind == "continuous" and si <= -math.pi:
        return si + TURN
    return si


def joint_si(kin: Kinematics, q: np.ndarray) -> dict[str, float]:
    """Every 1-dof joint's SI value in q; continuous joints in (-pi, pi]."""
    out = {}
    for j in kin.joints:
        if j.kind == "other":
            continue
        out[j.name] = angle_si(j, get_q(q, j)) + 0.0
    return out


def canonical_seed(kin: Kinematics, q: np.ndarray, degrees: bool = True) -> np.ndarray:
    """q as `Kinematics.configuration` builds it from the joint values it shows (in
    degrees, or radians): the seed a solution gives the next target of a batch is
    then bit for bit the one its printed -j values give a single solve."""
    if kin.loops is not None:  # closed by Kinematics.configuration, as a single solve is
        settable = {j.name: j for j in kin.settable}
        values = {
            n: settable[n].user_value(v, degrees)
            for n, v in joint_si(kin, q).items()
            if n in settable
        }
        base = q.copy()
        out = kin.configuration(values, degrees=degrees, limits=False)
        for j in kin.joints:  # multi-dof joints (a floating base) as they were
            if j.kind == "other":
                out[j.idx_q : j.idx_q + j.nq] = base[j.idx_q : j.idx_q + j.nq]
        return out
    # The same numbers without the dictionaries: the settable joints' values as they
    # are (a continuous joint's cos and sin again from its angle in (-pi, pi]), the
    # other 1-dof joints at home, the mimics from their drivers.
    home_at, home, continuous, revolute = _seed_plan(kin)
    out = q.copy()
    out[home_at] = home
    if degrees:  # a revolute joint's shown degrees read back
        for iq, info in revolute:
            out[iq] = shown_radians(info, float(out[iq]))
    for iq, info in continuous:
        angle = math.atan2(out[iq + 1], out[iq])
        if angle <= -math.pi:
            angle += TURN
        angle += 0.0
        if degrees:
            angle = shown_radians(info, angle)
        out[iq], out[iq + 1] = math.cos(angle), math.sin(angle)
    if kin.mimics:
        kin.apply_mimics(out[None, :])
    return out


def shown_radians(info: JointInfo, si: float) -> float:
    """The radians of the degrees an angle `si` is shown as (JointInfo.user_value):
    what typing the shown value gives. Nearly always si itself; when no double in
    degrees converts back to si, degrees(si)'s radians (user_value's own answer then)."""
    x = math.degrees(si)
    back = math.radians(x)
    if back == si:
        return si
    if math.radians(math.nextafter(x, math.inf)) == si or (
        math.radians(math.nextafter(x, -math.inf)) == si
    ):  # a neighbour converts back (at a rounding tie): ask user_value itself
        return math.radians(info.user_value(si, True))
    return back


_PLANS: dict[int, tuple[Kinematics, tuple]] = {}


def _seed_plan(kin: Kinematics) -> tuple:
    """canonical_seed's indices for `kin`: where q takes home's values (1-dof joints
    that are not settable: their home), and the settable continuous and revolute
    joints' q index and info."""
    cached = _PLANS.get(id(kin))
    if cached is not None and cached[0] is kin:
        return cached[1]
    settable = {j.name for j in kin.settable}
    home = kin.home()
    at: list[int] = []
    for j in kin.joints:
        if j.kind != "other" and j.name not in settable:
            at += range(j.idx_q, j.idx_q + j.nq)
    continuous = [(j.idx_q, j) for j in kin.settable if j.kind == "continuous"]
    revolute = [(j.idx_q, j) for j in kin.settable if j.kind == "revolute"]
    plan = (np.array(at, dtype=int), home[at], continuous, revolute)
    _PLANS[id(kin)] = (kin, plan)
    return plan


BLOCK = 500  # targets: a batch is solved in blocks of this many, each seeded afresh


def solve_rows(
    solver: IkSolver,
    kin: Kinematics,
    targets: Targets,
    q_seed: np.ndarray,
    rows: range,
    freedom: Freedom | None = None,
    degrees: bool = True,
) -> list[IkResult]:
    """The targets of `rows`, each seeded from the last solution found among them (the
    first, and any before a solution, from q_seed): a dense sequence gives a smooth
    joint sequence. With `freedom`, a target the frame can never match
    (IkSolver.out_of_reach) is not searched: its result is the seed, unsolved, with
    the seed's residuals, as is one beyond the chain's reach (IkSolver.solve)."""
    results = []
    seed = q_seed
    for i in rows:
        target = targets.pose(i)
        if freedom is not None and solver.out_of_reach(freedom, target):
            position, angle = solver.residuals(seed, target)
            result = IkResult(seed.copy(), False, position, angle, 0, 0, Stop.CANNOT_MATCH)
        else:
            result = solver.solve(target, seed)
        results.append(result)
        if result.success:
            seed = canonical_seed(kin, result.q, degrees)
    return results


def solve_blocks(
    solver: IkSolver,
    kin: Kinematics,
    targets: Targets,
    q_seed: np.ndarray,
    freedom: Freedom | None = None,
    workers: int | None = 1,
    degrees: bool = True,
) -> Iterator[tuple[int, list[IkResult]]]:
    """Every target, in blocks of BLOCK rows solved by `solve_rows` (each block starts
    from q_seed), on `workers` processes (None: one per core; see robosim_cli.parallel),
    yielded in order as (first row, results) as soon as each block and those before
    it are done. The blocks are the same whatever the workers, so are the results."""
    n = len(targets.xyz)
    blocks = [range(s, min(n, s + BLOCK)) for s in range(0, n, BLOCK)]

    def task(rows: range) -> list[IkResult]:  # forked workers inherit the solver
        return solve_rows(solver, kin, targets, q_seed, rows, freedom, degrees)

    for rows, results in zip(blocks, ordered_map(task, blocks, workers=workers)):
        yield rows.start, results


def solve_batch(
    solver: IkSolver,
    kin: Kinematics,
    targets: Targets,
    q_seed: np.ndarray,
    progress: Callable[[int], None] | None = None,
    freedom: Freedom | None = None,
    degrees: bool = True,
) -> list[IkResult]:
    """Every target, in this process, as `solve_blocks` solves them."""
    out: list[IkResult] = []
    for _, results in solve_blocks(solver, kin, targets, q_seed, freedom, 1, degrees):
        out += results
        if progress is not None:
            progress(len(out))
    return out
