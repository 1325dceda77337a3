"""Building a workspace run's spec from the user's request: the joints sampled
and their ranges (a full turn for continuous joints), the mimic followers whose
limits drop samples, the dimension and the flat the frame moves in, the voxel
size (`--voxel auto`) and the bounds of the map's size; and the check of the
joints that are held.
"""

from __future__ import annotations

import dataclasses
import math
import zlib
from collections.abc import Mapping, Sequence

import numpy as np

from ..errors import InputError, JointValueError
from ..kinematics import mimic
from ..kinematics.layer import HUGE_LIMIT, JointInfo, Kinematics
from ..numbers import num
from . import measures as wm
from .chain import Chain, driver, make_chain
from .measures import MAX_INDEX
from .spec import WorkspaceSpec, sample_values

# Occupied voxels a map may hold: BYTES_PER_VOXEL each, three to four times that while
# two maps merge, so about 4 GB at the cap. A map never holds more voxels than samples,
# nor more than fit in the ball of the reach.
MAX_VOXELS = 20_000_000
BYTES_PER_VOXEL = 68  # key, count, three sums, first and second index, extent codes
RANK_SAMPLES = 64  # configurations that decide the dimension the frame moves in
DEFAULT_VOXELS_ACROSS = 120  # --voxel auto: about this many voxels across the reach


def sampled_joints(kin: Kinematics, frame: str, names: Sequence[str] | None) -> list[JointInfo]:
    """The joints to sample: those given (checked), or every settable joint that
    moves the frame (mimics count through their drivers)."""
    fid = kin.frame_id(frame)
    support = set(kin.model.supports[kin.model.frames[fid].parentJoint])
    on_chain = {kin.model.names[j] for j in support}
    moving = set()
    for j in kin.settable:
        if j.name in on_chain:
            moving.add(j.name)
    for follower in kin.mimics:
        if follower in on_chain:
            moving.add(mimic.chain(kin.mimics, follower)[0])
    if kin.loops is not None:  # a passive joint on the chain moves with its loops' driven ones
        loops = kin.loops.loops.joints
        groups = {g for j in loops if j.passive and j.name in on_chain for g in j.groups}
        moving.update(j.name for j in loops if not j.passive and j.groups & groups)
    if names is None:
        chosen = [j for j in kin.settable if j.name in moving]
        if not chosen:
            raise InputError(f"no joint moves frame '{frame}': its workspace is one point")
        return chosen
    out = []
    for name in names:
        info = kin.joint(name)
        if name not in moving:
            raise JointValueError(
                f"--joints {name}: joint '{name}' does not move frame '{frame}' (it is not "
                f"between the root and '{frame}'); leave it out",
                name,
            )
        out.append(info)
    return out


def sampling_range(info: JointInfo) -> tuple[float, float]:
    """Where a joint is sampled, SI: its limits, a full turn when it has none."""
    if info.kind == "continuous" or (info.angular and info.lower is None):
        return -math.pi, math.pi
    if info.lower is None or info.upper is None:
        raise JointValueError(
            f"joint '{info.name}' is prismatic without limits: there is no range to sample "
            "it in; give it limits or leave it out of --joints",
            info.name,
        )
    if info.lower > info.upper:
        raise JointValueError(
            f"joint '{info.name}': {info.limits_text()}; nothing to sample", info.name
        )
    if max(abs(info.lower), abs(info.upper)) >= HUGE_LIMIT:  # one side "no limit"
        if info.angular:  # a full turn on the unlimited side
            turn = 2 * math.pi
            return max(info.lower, info.upper - turn), min(info.upper, info.lower + turn)
        raise JointValueError(
            f"joint '{info.name}' is prismatic with a limit on one side only: there is no "
            "range to sample it in; give it both limits or leave it out of --joints",
            info.name,
        )
    return info.lower, info.upper


def reach_bound(chain: Chain, spec: WorkspaceSpec) -> float:
    """An upper bound of the frame's distance from the origin: every offset of the
    chain at full length, and prismatic strokes at their far ends (a LoopChain
    knows its own)."""
    if not isinstance(chain, Chain):
        return chain.bound
    total = float(np.linalg.norm(chain.t_end))
    for s in chain.steps:
        total += float(np.linalg.norm(s.t0))
        if s.kind == "prismatic":
            lo, hi = spec.lower[s.column], spec.upper[s.column]
            total += abs(s.factor) * max(abs(lo), abs(hi)) + abs(s.offset)
    return total


SAMPLES_PER_CELL = 30  # --voxel auto: at least about this many samples per cell


EXTENT_SAMPLES = 4096  # --voxel auto: samples that size the set
LOOP_EXTENT_SAMPLES = 256  # ...with closed loops, each closed by continuation


def nice_voxel(bound: float, samples: int | None = None, rank: int = 3, extent=None) -> float:
    """A round voxel size (1, 2 or 5 times a power of ten) near
    bound * 2 / DEFAULT_VOXELS_ACROSS, or larger when the samples would not put
    about SAMPLES_PER_CELL in each cell of a set of measure `extent` (m^rank):
    an estimate from too few samples per voxel is low (its holes)."""
    raw = max(2 * bound / DEFAULT_VOXELS_ACROSS, 1e-9)
    if samples is not None and extent:
        raw = max(raw, (extent * SAMPLES_PER_CELL / samples) ** (1 / rank))
    mag = 10 ** math.floor(math.log10(raw))
    for m in (1, 2, 5, 10):
        if m * mag >= raw * 0.75:
            return float(f"{m * mag:.3g}")
    return float(f"{10 * mag:.3g}")


def _set_size(chain: Chain, spec: WorkspaceSpec, rank: int) -> tuple[float, float]:
    """About how big the set is, from EXTENT_SAMPLES samples: half the diagonal of
    their box (m), and the measure (m^rank) of the voxels of a 30th of that
    diagonal they reach (an overestimate for a tilted plane). Where the set lies
    does not matter: a robot far from the origin gets the voxel of one at it."""
    extent = EXTENT_SAMPLES if isinstance(chain, Chain) else LOOP_EXTENT_SAMPLES
    probe = dataclasses.replace(spec, samples=extent, seed=0)
    points, _, _ = chain.evaluate(sample_values(probe, 0), rank)
    half = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0))) / 2
    if not half > 0:
        return 0.0, 0.0
    h0 = half / 15
    cells = np.unique(np.floor((points - points.min(axis=0)) / h0).astype(np.int64), axis=0)
    return half, len(cells) * h0**rank


def _probe(chain: Chain, spec: WorkspaceSpec) -> tuple[np.ndarray, np.ndarray]:
    """Positions and Jacobians at a few configurations (RANK_SAMPLES, seed 0)."""
    probe = dataclasses.replace(spec, samples=RANK_SAMPLES, seed=0)
    return chain.jacobian(sample_values(probe, 0))


def motion_shape(chain: Chain, spec: WorkspaceSpec, bound: float) -> WorkspaceSpec:
    """The spec with the dimension the frame moves in (the largest rank of J over a
    few configurations: a planar arm's is 2), and the plane or line those
    configurations lie in, if they do (to FLAT_TOLERANCE of the reach bound)."""
    points, J = _probe(chain, spec)
    scale = max(float(np.abs(J).max()), 1e-300)
    rank = int(max(np.linalg.matrix_rank(j, tol=1e-9 * scale) for j in J.transpose(2, 0, 1)))
    rank = max(1, rank)
    return dataclasses.replace(
        spec,
        rank=rank,
        flat=wm.fit_flat(points, rank, bound),
        flat_tolerance=wm.FLAT_TOLERANCE * bound,
    )


def moving_columns(chain: Chain, spec: WorkspaceSpec) -> list[bool]:
    """For each sampled joint: does it move the frame's origin (a column of J that
    is not zero at some of a few configurations)?"""
    _, J = _probe(chain, spec)
    size = np.abs(J).max(axis=(0, 2))  # per column
    scale = max(float(size.max()), 1e-300)
    return [bool(s > 1e-12 * scale) for s in size]


def make_spec(
    kin: Kinematics,
    urdf_text: str,
    frame: str,
    joints: Sequence[str] | None,
    base_q: np.ndarray,
    voxel: float | None,
    samples: int,
    seed: int,
) -> tuple[WorkspaceSpec, list[str], float]:
    """The spec of a run, the joints left out of the default set because they do
    not move the frame's origin (they turn it about itself: they stay at their -j
    values), and the bound of the reach (m). `voxel` None: a round size for about
    120 voxels across the reach."""
    kin.frame_id(frame)
    if samples < 1:
        raise InputError(f"--samples {samples}: give at least one sample")
    if voxel is not None and not (math.isfinite(voxel) and voxel > 0):
        raise InputError(f"--voxel {num(voxel)}: the voxel size must be a positive length (m)")
    infos = sampled_joints(kin, frame, joints)
    spec = _spec(kin, urdf_text, frame, infos, base_q, voxel, samples, seed)
    still: list[str] = []
    if joints is not None and not any(moving_columns(make_chain(kin, spec), spec)):
        raise InputError(
            f"no joint of --joints moves the origin of frame '{frame}' (they turn it about "
            "itself): its workspace is one point"
        )
    if joints is None:  # leave out what turns the frame about its own origin only
        moving = moving_columns(make_chain(kin, spec), spec)
        still = [j.name for j, m in zip(infos, moving) if not m]
        if len(still) == len(infos):
            raise InputError(
                f"no joint moves the origin of frame '{frame}': its workspace is one point"
            )
        if still:
            infos = [j for j, m in zip(infos, moving) if m]
            spec = _spec(kin, urdf_text, frame, infos, base_q, voxel, samples, seed)
    chain = make_chain(kin, spec)
    bound = reach_bound(chain, spec)
    spec = motion_shape(chain, spec, bound)
    if voxel is None:
        rank = min(3, spec.rank)
        half, extent = _set_size(chain, spec, rank)
        size = nice_voxel(half or bound, spec.samples, rank, extent)
        spec = dataclasses.replace(spec, voxel=size)
    if bound / spec.voxel > MAX_INDEX:
        raise InputError(
            f"--voxel {num(spec.voxel)}: the frame may get {bound:.6g} m from the origin, "
            f"more than {MAX_INDEX} voxels of {num(spec.voxel)} m; choose a larger voxel"
        )
    possible = min(float(spec.samples), 4 / 3 * math.pi * (bound / spec.voxel + 1) ** 3)
    if possible > MAX_VOXELS:
        raise InputError(
            f"--voxel {num(spec.voxel)} with {spec.samples} samples: the map could hold "
            f"{possible:.3g} voxels (each sample in a voxel of its own), more than "
            f"{MAX_VOXELS:,} (about {MAX_VOXELS * 4 * BYTES_PER_VOXEL / 1e9:.1f} GB while maps "
            "merge); "
            "choose a larger voxel or fewer samples"
        )
    return spec, still, bound


def check_held(
    kin: Kinematics,
    spec: WorkspaceSpec,
    held: Mapping[str, float],
    degrees: bool = True,
) -> None:
    """JointValueError, as -j gives, for a joint that is not sampled and stays
    where it is (its home, or -j's value) outside its limits."""
    for info in kin.settable:
        if info.name in spec.joints or info.name in kin.mimics or info.nq != 1:
            continue
        given = info.name in held
        where = "-j " if given else "at home (not sampled; give it with -j): "
        kin.check_value(info, spec.base_q[info.idx_q], degrees, where)


def _spec(kin, urdf_text, frame, infos, base_q, voxel, samples, seed) -> WorkspaceSpec:
    ranges = [sampling_range(j) for j in infos]
    columns = {j.name: i for i, j in enumerate(infos)}
    followers = []
    for name in kin.mimics:
        info = kin.joint_info(name)
        drive = driver(kin.mimics, name, columns)
        if drive is not None and info.lower is not None and info.upper is not None:
            followers.append((drive[0], float(drive[1]), float(drive[2]), info.lower, info.upper))
    return WorkspaceSpec(
        followers=tuple(followers),
        urdf_z=zlib.compress(urdf_text.encode("utf-8"), 6),
        mimics=tuple((n, d, float(f), float(o)) for n, (d, f, o) in kin.mimics.items()),
        frame=frame,
        joints=tuple(j.name for j in infos),
        lower=tuple(float(lo) for lo, _ in ranges),
        upper=tuple(float(hi) for _, hi in ranges),
        base_q=tuple(float(x) for x in base_q),
        voxel=1.0 if voxel is None else float(voxel),
        samples=int(samples),
        seed=int(seed),
    )
