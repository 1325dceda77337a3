"""The workspace of a frame (`robosim workspace`): uniform joint samples, the
frame's position for each, and a voxel map of where it gets to.

The work is cut into chunks of CHUNK consecutive sample indices. Chunk c draws
its samples from np.random.default_rng([seed, c]) and reduces them at once to a
`VoxelMap` (occupancy count, the sum and the maximum of the manipulability, and
the first sample index that reached each voxel), so memory is bounded by the
map, never by N: raw positions never leave a chunk. Maps combine in a tree whose
shape depends on the number of chunks only (`TreeReducer`), so the same seed and
N give the same map, bit for bit, whatever runs the chunks: this process
(`run_local`) or a Dask cluster (engine.py).

Each chunk task carries a `WorkspaceSpec` (the URDF text, compressed, and the
sampling) and builds its kinematic chain once per process (`chain_of`, cached).
The chain is evaluated for a whole chunk at once in numpy, from Pinocchio's
model: joint placements, axes, the frame's placement; constant joints (those not
sampled) are Pinocchio's own placements at the held configuration.

Manipulability is Yoshikawa's, of the frame's position Jacobian J (3 x k, world
axes, one column per sampled joint, mimics folded into their drivers):
sqrt(det(J J^T)) when the frame moves in 3-D, and in general the product of J's
r non-zero singular values, r being the dimension the frame moves in (2 for a
planar arm, whose J J^T is singular everywhere).
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import zlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError, JointValueError
from ..kinematics.layer import LIMIT_TOLERANCE, JointInfo, Kinematics
from ..numbers import num
from . import measures as wm
from .measures import MAX_INDEX

CHUNK = 1 << 18  # samples per task: fixed, so the samples never depend on the engine
BLOCK = 1 << 16  # samples evaluated at once inside a chunk (bounds the temporaries)
# Occupied voxels a map may hold: BYTES_PER_VOXEL each, three to four times that while
# two maps merge, so about 4 GB at the cap. A map never holds more voxels than samples,
# nor more than fit in the ball of the reach.
MAX_VOXELS = 20_000_000
BYTES_PER_VOXEL = 68  # key, count, three sums, first and second index, extent codes
NO_SECOND = np.iinfo(np.int64).max  # the second sample index of a voxel that holds one
RANK_SAMPLES = 64  # configurations that decide the dimension the frame moves in
DEFAULT_VOXELS_ACROSS = 120  # --voxel auto: about this many voxels across the reach


# -- what a task carries -------------------------------------------------------------


@dataclass(frozen=True)
class WorkspaceSpec:
    """Everything a chunk task needs, small and picklable. SI units: radians, metres."""

    urdf_z: bytes  # the URDF text, zlib-compressed
    mimics: tuple[tuple[str, str, float, float], ...]  # (joint, driver, multiplier, offset)
    frame: str
    joints: tuple[str, ...]  # the sampled joints
    lower: tuple[float, ...]  # their sampling ranges, SI
    upper: tuple[float, ...]
    base_q: tuple[float, ...]  # Pinocchio q of the held configuration (-j values)
    voxel: float
    samples: int
    seed: int
    rank: int = 3  # the dimension the frame moves in (see manipulability)
    chunk: int = CHUNK
    # Mimic followers of sampled joints, with limits: (column of the driver, factor,
    # offset, lower, upper), SI; a sample that takes one beyond them is dropped.
    followers: tuple[tuple[int, float, float, float, float], ...] = ()
    # The plane (rank 2) or line (rank 1) a probe of samples lies in: its point
    # nearest the origin, then its axes (measures.fit_flat); () if none.
    flat: tuple[tuple[float, ...], ...] = ()
    flat_tolerance: float = 0.0  # m: samples this close to it lie in it

    @property
    def n_chunks(self) -> int:
        return -(-self.samples // self.chunk)

    def chunk_range(self, c: int) -> tuple[int, int]:
        start = c * self.chunk
        return start, min(self.samples, start + self.chunk)

    @functools.cached_property
    def model_key(self) -> str:
        """What the cached chain depends on (not N, the seed or the voxel)."""
        h = hashlib.sha256(self.urdf_z)
        h.update(repr((self.mimics, self.frame, self.joints, self.base_q)).encode())
        return h.hexdigest()


def sample_values(spec: WorkspaceSpec, c: int) -> np.ndarray:
    """Chunk c's samples: (m, k) joint values, SI, uniform in [lower, upper)."""
    start, stop = spec.chunk_range(c)
    rng = np.random.default_rng([spec.seed, c])
    u = rng.random((stop - start, len(spec.joints)))
    lo, hi = np.asarray(spec.lower), np.asarray(spec.upper)
    return lo + u * (hi - lo)


# -- the chain, evaluated for many samples at once -----------------------------------------


def _skew(a: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


@dataclass
class _Step:
    R0: np.ndarray  # 3 x 3: the joint's placement (constant joints before it folded in)
    t0: np.ndarray  # 3
    kind: str  # "revolute" or "prismatic"
    axis: np.ndarray  # unit, in the joint's frame
    column: int  # the sampled joint that drives it
    factor: float  # q = factor * value + offset (1, 0 for a sampled joint)
    offset: float
    K: np.ndarray = field(init=False)
    K2: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.K = _skew(self.axis)
        self.K2 = self.K @ self.K


class Chain:
    """The joints between the root and a frame, as numpy steps."""

    def __init__(self, kin: Kinematics, spec: WorkspaceSpec) -> None:
        import pinocchio as pin

        model = kin.model
        fid = kin.frame_id(spec.frame)
        frame = model.frames[fid]
        data = model.createData()
        q = np.asarray(spec.base_q, float)
        pin.forwardKinematics(model, data, q)
        columns = {name: k for k, name in enumerate(spec.joints)}
        self.k = len(spec.joints)
        self.steps: list[_Step] = []
        R, t = np.eye(3), np.zeros(3)  # constant transform not yet folded into a step
        by_id = {j.idx_q: j for j in kin.joints}
        for jid in list(model.supports[frame.parentJoint])[1:]:
            j = model.joints[jid]
            info = by_id[j.idx_q]
            drive = _driver(kin, info.name, columns)
            if drive is None or info.kind not in ("revolute", "continuous", "prismatic"):
                M = data.liMi[jid]
                t = t + R @ M.translation
                R = R @ M.rotation
                continue
            M = model.jointPlacements[jid]
            kind = "prismatic" if info.kind == "prismatic" else "revolute"
            assert info.axis is not None
            self.steps.append(
                _Step(R @ M.rotation, t + R @ M.translation, kind, np.array(info.axis), *drive)
            )
            R, t = np.eye(3), np.zeros(3)
        P = frame.placement
        self.R_end, self.t_end = R @ P.rotation, t + R @ P.translation
        self.moving = {spec.joints[s.column] for s in self.steps}

    def evaluate(self, values: np.ndarray, rank: int = 3) -> tuple[np.ndarray, ...]:
        """Positions (m, 3), manipulability (m,) and orientation weights (m,:
        measures.orientation_weights) for (m, k) sampled values."""
        end, J = self.jacobian(values)
        return end, manipulability(J, rank), wm.orientation_weights(J, rank)

    def jacobian(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions (m, 3) and position Jacobians (3, k, m: component-major), world axes.

        Inside, arrays are component-major, R (3, 3, m) and p (3, m): each product
        by a constant matrix is nine vector expressions (no BLAS, no threads)."""
        m = values.shape[0]
        R = np.zeros((3, 3, m))
        for i in range(3):
            R[i, i] = 1.0
        p = np.zeros((3, m))
        moves = []
        for s in self.steps:
            p = p + _rmul(R, s.t0)
            R = _rmul(R, s.R0)
            w = _rmul(R, s.axis)
            x = s.factor * values[:, s.column] + s.offset
            if s.kind == "revolute":
                R = R + np.sin(x) * _rmul(R, s.K) + (1.0 - np.cos(x)) * _rmul(R, s.K2)
            else:
                p = p + w * x
            moves.append((s, w, p))
        end = p + _rmul(R, self.t_end)
        J = np.zeros((3, self.k, m))
        for s, w, o in moves:
            col = _cross(w, end - o) if s.kind == "revolute" else w
            J[:, s.column] += col if s.factor == 1.0 else s.factor * col
        return np.ascontiguousarray(end.T), J


def _rmul(R: np.ndarray, C: np.ndarray) -> np.ndarray:
    """R @ C for R (3, 3, m) and a constant C, (3, 3) -> (3, 3, m) or (3,) -> (3, m);
    terms whose coefficient is 0 are skipped, 1 taken as they are."""
    C2 = C.reshape(3, -1)
    out = np.empty((3, C2.shape[1], R.shape[2]))
    for j in range(C2.shape[1]):
        terms = [(k, float(C2[k, j])) for k in range(3) if C2[k, j] != 0.0]
        for i in range(3):
            if not terms:
                out[i, j] = 0.0
                continue
            k, c = terms[0]
            acc = R[i, k] if c == 1.0 else c * R[i, k]
            for k, c in terms[1:]:
                acc = acc + c * R[i, k]
            out[i, j] = acc
    return out if C.ndim == 2 else out[:, 0]


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b for (3, m) stacks."""
    return np.stack(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def manipulability(J: np.ndarray, rank: int) -> np.ndarray:
    """The product of the `rank` largest singular values of each 3 x k J (given as
    (3, k, m)): sqrt of the sum of J J^T's principal minors of size `rank` (its
    determinant for rank 3)."""
    x, y, z = J[0], J[1], J[2]  # the rows of each J, (k, m)
    a, b, c = (x * x).sum(axis=0), (y * y).sum(axis=0), (z * z).sum(axis=0)  # J J^T
    d, e, f = (x * y).sum(axis=0), (x * z).sum(axis=0), (y * z).sum(axis=0)
    if rank >= 3:
        s = a * (b * c - f * f) - d * (d * c - f * e) + e * (d * f - b * e)
    elif rank == 2:
        s = (a * b - d * d) + (a * c - e * e) + (b * c - f * f)
    else:
        s = a + b + c
    return np.sqrt(np.maximum(s, 0.0))


def _driver(kin: Kinematics, name: str, columns: Mapping[str, int]):
    """(column, factor, offset) of the sampled joint that drives `name`, through
    any chain of mimics; None when no sampled joint does."""
    factor, offset = 1.0, 0.0
    seen = set()
    while name not in columns:
        if name not in kin.mimics or name in seen:
            return None
        seen.add(name)
        other, f, o = kin.mimics[name]
        # q = factor * q_name + offset and q_name = f * q_other + o
        factor, offset = factor * f, factor * o + offset
        name = other
    return columns[name], factor, offset


_CHAINS: dict[str, Chain] = {}  # per process: model key -> chain
MAX_CACHED = 4


def chain_of(spec: WorkspaceSpec) -> Chain:
    """The spec's chain, built once per process (per worker)."""
    chain = _CHAINS.get(spec.model_key)
    if chain is None:
        if len(_CHAINS) >= MAX_CACHED:
            _CHAINS.pop(next(iter(_CHAINS)))
        chain = _CHAINS[spec.model_key] = Chain(kinematics_of_text(spec), spec)
    return chain


def kinematics_of_text(spec: WorkspaceSpec) -> Kinematics:
    """Kinematics from the URDF text a task carries (checked before, by the client)."""
    import pinocchio as pin

    from ..sources.robot_source import captured_stderr

    with captured_stderr():  # urdfdom's warnings were said once, by the client
        model = pin.buildModelFromXML(zlib.decompress(spec.urdf_z).decode("utf-8"))
    mimics = {n: (d, f, o) for n, d, f, o in spec.mimics}
    return Kinematics(model, "workspace", mimics)


# -- voxel maps ------------------------------------------------------------------


@dataclass
class CellMap:
    """Occupied cells, sorted by key: per cell the sample count, the first sample
    index that reached it and the extent codes of its samples along each axis
    (measures.py). The voxels of the frame's positions, or the pixels (bins)
    of the plane (line) it moves in."""

    keys: np.ndarray  # int64
    count: np.ndarray  # int64
    first: np.ndarray  # int64: the smallest sample index in the cell
    lo: np.ndarray  # (M, D) uint16
    hi: np.ndarray

    @staticmethod
    def empty(dims: int) -> CellMap:
        z = np.zeros(0, np.int64)
        e = np.zeros((0, dims), np.uint16)
        return CellMap(z, z, z, e, e)

    @staticmethod
    def of(coords: np.ndarray, size: float, index: np.ndarray) -> CellMap:
        idx, lo, hi = wm.cells(coords, size)
        ones = np.ones(len(idx), np.int64)
        return CellMap(*_reduce(wm.pack(idx), [(ones, np.add), (index, np.minimum)], [lo, hi]))

    def __len__(self) -> int:
        return len(self.keys)

    def merged(self, other: CellMap) -> CellMap:
        a, b = _in_key_order(self, other)
        return CellMap(
            *_reduce(
                np.concatenate([a.keys, b.keys]),
                [(np.concatenate([a.count, b.count]), np.add)]
                + [(np.concatenate([a.first, b.first]), np.minimum)],
                [np.concatenate([a.lo, b.lo]), np.concatenate([a.hi, b.hi])],
            )
        )

    def before(self, n: int) -> CellMap:
        """The cells the first n samples reached (with the whole run's counts and extents)."""
        keep = self.first < n
        return CellMap(
            self.keys[keep], self.count[keep], self.first[keep], self.lo[keep], self.hi[keep]
        )


@dataclass
class VoxelMap:
    """The occupied voxels (`cells`), with per voxel the sum and maximum of the
    manipulability and the sum of the orientation weights (measures.py);
    the pixels (bins) of the plane (line) the frame moves in, when the spec names
    one (`flat`), and the samples' largest distance from it; and what the samples
    give exactly (count, bounding box, reach)."""

    cells: CellMap
    wsum: np.ndarray  # float64
    wmax: np.ndarray
    wn: np.ndarray
    second: np.ndarray  # int64: the second smallest sample index in the voxel, or NO_SECOND
    samples: int
    lo: np.ndarray  # 3: the samples' bounding box
    hi: np.ndarray
    reach: float  # the largest distance of a sample from the root (world origin)
    rejected: int = 0  # samples dropped: a mimic follower left its limits
    flat: CellMap | None = None
    off_flat: float = 0.0
    # Per voxel, 1 where a sample lies within EDGE_BAND of an edge of the surface
    # (a sampled joint near a limit: rank 2 only, else None); such voxels count half.
    edge: np.ndarray | None = None

    @staticmethod
    def empty() -> VoxelMap:
        f, z = np.zeros(0), np.zeros(0, np.int64)
        inf = np.full(3, np.inf)
        return VoxelMap(CellMap.empty(3), f, f, f, z, 0, inf, -inf, 0.0)

    def __len__(self) -> int:
        return len(self.cells)

    @property
    def keys(self) -> np.ndarray:
        return self.cells.keys

    @property
    def count(self) -> np.ndarray:
        return self.cells.count

    @property
    def first(self) -> np.ndarray:
        return self.cells.first

    def indices(self) -> np.ndarray:
        """(M, 3) integer voxel indices: centres at index * voxel."""
        return wm.unpack(self.keys, 3)


def voxel_keys(points: np.ndarray, voxel: float) -> np.ndarray:
    """One int64 key per point: the voxel (centred at integer multiples of `voxel`)
    it falls in, the x index in the high bits."""
    idx = np.floor(points / voxel + 0.5).astype(np.int64)
    _check_indices(idx, points, voxel)
    return wm.pack(idx)


def _check_indices(idx: np.ndarray, points: np.ndarray, voxel: float) -> None:
    if idx.size and np.abs(idx).max() > MAX_INDEX:
        raise InputError(
            f"--voxel {num(voxel)}: the frame gets {num(float(np.abs(points).max()))} m from "
            f"the origin, more than {MAX_INDEX} voxels; choose a larger voxel"
        )


def _reduce(keys, columns, extents, seconds=None) -> tuple:
    """Entries with the same key merged: each column by its ufunc (sums added in a
    fixed order), extent codes (M, D) by minimum (the first) and maximum (the
    second). Returns the keys, the columns, then the extents; and with `seconds`
    (the second smallest sample index of each entry, NO_SECOND for none; the
    second column holds the smallest), the second smallest index of each key."""
    order = np.argsort(keys, kind="stable")
    sk = keys[order]
    if not len(sk):
        return (sk, *(c for c, _ in columns), *extents, *([seconds] if seconds is not None else []))
    starts = np.concatenate([[0], np.flatnonzero(sk[1:] != sk[:-1]) + 1])
    merged = [f.reduceat(c[order], starts) for c, f in columns]
    lo, hi = extents
    out = (
        sk[starts],
        *merged,
        np.minimum.reduceat(lo[order], starts, axis=0),
        np.maximum.reduceat(hi[order], starts, axis=0),
    )
    if seconds is None:
        return out
    # The two smallest of each key's entries' (first, second) pairs: the smallest
    # is the least first; the second, the least of the other firsts and the seconds.
    firsts = columns[1][0][order]
    size = np.diff(np.append(starts, len(sk)))
    least_first = np.repeat(merged[1], size)  # sample indices are distinct: one entry each
    others = np.minimum.reduceat(np.where(firsts == least_first, NO_SECOND, firsts), starts)
    least = np.minimum.reduceat(seconds[order], starts)
    return (*out, np.minimum(others, least))


def _in_key_order(a, b):
    """The two maps with the one whose first key is smaller first: the order of a
    concatenation (and so of each sum) is the keys', whatever the order of merging."""
    if len(a.keys) and len(b.keys) and a.keys[0] > b.keys[0]:
        return b, a
    return a, b


def accumulate(
    points: np.ndarray,
    w: np.ndarray,
    voxel: float,
    start: int,
    index: np.ndarray | None = None,
    rejected: int = 0,
    wn: np.ndarray | None = None,
    flat: tuple = (),
    edge: np.ndarray | None = None,
) -> VoxelMap:
    """The map of one chunk of samples (sample indices start, start + 1, ..., or
    `index` when some were dropped); `wn` the samples' orientation weights, `flat`
    the plane or line of the spec (measures.fit_flat)."""
    m = len(points)
    if index is None:
        index = np.arange(start, start + m, dtype=np.int64)
    if wn is None:
        wn = np.ones(m)
    idx, lo_code, hi_code = wm.cells(points, voxel)
    _check_indices(idx, points, voxel)
    ones = np.ones(m, np.int64)
    columns = [(ones, np.add), (index, np.minimum), (w, np.add), (w, np.maximum), (wn, np.add)]
    if edge is not None:
        columns.append((edge.astype(np.int8), np.maximum))
    keys, count, first, wsum, wmax, wnsum, *edges, lo_c, hi_c, second = _reduce(
        wm.pack(idx), columns, [lo_code, hi_code], np.full(m, NO_SECOND, np.int64)
    )
    cells = CellMap(keys, count, first, lo_c, hi_c)
    flat_map, off = None, 0.0
    if flat:
        coords, off = wm.flat_coordinates(points, flat)
        flat_map = CellMap.of(coords, voxel, index)
    if m:
        lo, hi = points.min(axis=0), points.max(axis=0)
        reach = float(np.sqrt((points * points).sum(axis=1)).max())
    else:
        lo, hi, reach = np.full(3, np.inf), np.full(3, -np.inf), 0.0
    return VoxelMap(
        cells,
        wsum,
        wmax,
        wnsum,
        second,
        m,
        lo,
        hi,
        reach,
        rejected,
        flat_map,
        off,
        edges[0] if edges else None,
    )


def combine(a: VoxelMap, b: VoxelMap) -> VoxelMap:
    """Both maps in one. Commutative bit for bit; not associative in the last bit
    of the sums, which is why the reduction tree is fixed (TreeReducer)."""
    a, b = _in_key_order(a, b)
    columns = [
        (np.concatenate([a.count, b.count]), np.add),
        (np.concatenate([a.first, b.first]), np.minimum),
        (np.concatenate([a.wsum, b.wsum]), np.add),
        (np.concatenate([a.wmax, b.wmax]), np.maximum),
        (np.concatenate([a.wn, b.wn]), np.add),
    ]
    if a.edge is not None and b.edge is not None:
        columns.append((np.concatenate([a.edge, b.edge]), np.maximum))
    keys, count, first, wsum, wmax, wn, *edges, lo_c, hi_c, second = _reduce(
        np.concatenate([a.keys, b.keys]),
        columns,
        [np.concatenate([a.cells.lo, b.cells.lo]), np.concatenate([a.cells.hi, b.cells.hi])],
        np.concatenate([a.second, b.second]),
    )
    flat = a.flat if b.flat is None else b.flat if a.flat is None else a.flat.merged(b.flat)
    return VoxelMap(
        CellMap(keys, count, first, lo_c, hi_c),
        wsum,
        wmax,
        wn,
        second,
        samples=a.samples + b.samples,
        lo=np.minimum(a.lo, b.lo),
        hi=np.maximum(a.hi, b.hi),
        reach=max(a.reach, b.reach),
        rejected=a.rejected + b.rejected,
        flat=flat,
        off_flat=max(a.off_flat, b.off_flat),
        edge=edges[0] if edges else None,
    )


def chunk_map(spec: WorkspaceSpec, c: int) -> VoxelMap:
    """The task: chunk c's samples, positions and manipulability, reduced to a map."""
    values = sample_values(spec, c)
    start = spec.chunk_range(c)[0]
    index, rejected = None, 0
    if spec.followers:
        keep = np.ones(len(values), bool)
        for col, f, o, lo, hi in spec.followers:
            q = f * values[:, col] + o
            keep &= (q >= lo - LIMIT_TOLERANCE) & (q <= hi + LIMIT_TOLERANCE)
        rejected = int(np.count_nonzero(~keep))
        index = start + np.flatnonzero(keep).astype(np.int64)
        values = values[keep]
    chain = chain_of(spec)
    points, w, wn = np.empty((len(values), 3)), np.empty(len(values)), np.empty(len(values))
    edge = np.zeros(len(values), bool) if spec.rank == 2 else None
    for b in range(0, len(values), BLOCK):
        block = slice(b, b + BLOCK)
        points[block], J = chain.jacobian(values[block])
        w[block] = manipulability(J, spec.rank)
        wn[block] = wm.orientation_weights(J, spec.rank)
        if edge is not None:
            edge[block] = _near_an_edge(J, spec, values[block])
    return accumulate(points, w, spec.voxel, start, index, rejected, wn, spec.flat, edge)


EDGE_BAND = 0.125  # of the voxel: samples this near a surface's edge mark their voxel


def _near_an_edge(J: np.ndarray, spec: WorkspaceSpec, values: np.ndarray) -> np.ndarray:
    """Samples whose frame lies within EDGE_BAND voxels of the surface's edge: a
    sampled joint (not a full turn) nearer a limit than that much of the frame's
    motion, by the norm of its column of J (3, k, m). A voxel the edge crosses holds
    about half of a whole voxel's patch."""
    near = np.zeros(len(values), bool)
    for j, (lo, hi) in enumerate(zip(spec.lower, spec.upper)):
        if hi - lo >= 2 * math.pi - 1e-12:
            continue
        speed = np.sqrt((J[:, j, :] ** 2).sum(axis=0))
        gap = np.minimum(values[:, j] - lo, hi - values[:, j])
        near |= gap * speed < spec.voxel * EDGE_BAND
    return near


class TreeReducer:
    """Combines leaves pushed in chunk order along one fixed binary tree: pairs of
    equal height merge as soon as both exist (a binary counter), and at the end
    the partial results collapse from the right. The tree depends on the number
    of leaves only; `merge` may be a plain function or a Dask submission."""

    def __init__(self, merge: Callable) -> None:
        self.merge = merge
        self.stack: list[tuple[int, object]] = []

    def push(self, leaf) -> None:
        height, item = 0, leaf
        while self.stack and self.stack[-1][0] == height:
            _, left = self.stack.pop()
            item = self.merge(left, item)
            height += 1
        self.stack.append((height, item))

    def result(self):
        if not self.stack:
            raise ValueError("no leaves")
        _, item = self.stack.pop()
        while self.stack:
            _, left = self.stack.pop()
            item = self.merge(left, item)
        return item


PROBE_BLOCK = 1 << 14  # samples timed to estimate a run


def estimate_seconds(spec: WorkspaceSpec) -> float:
    """About how long this process would take for the whole run: a block of
    PROBE_BLOCK samples evaluated and reduced, timed, scaled to N (the best of two,
    the first also building the chain)."""
    import time

    probe = WorkspaceSpec(**{**_fields(spec), "samples": min(spec.samples, PROBE_BLOCK)})
    best = math.inf
    for _ in range(2):
        t0 = time.perf_counter()
        chunk_map(probe, 0)
        best = min(best, time.perf_counter() - t0)
    return best * spec.samples / probe.samples


def run_local(spec: WorkspaceSpec, progress: Callable[[int], None] | None = None) -> VoxelMap:
    """Every chunk in this process, one after another (`--workers 1`)."""
    tree = TreeReducer(combine)
    for c in range(spec.n_chunks):
        tree.push(chunk_map(spec, c))
        if progress is not None:
            progress(spec.chunk_range(c)[1])
    return tree.result()


# -- building the spec from the user's request -------------------------------------------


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
    for follower, (driver, _, _) in kin.mimics.items():
        if follower in on_chain:
            while driver in kin.mimics:
                driver = kin.mimics[driver][0]
            moving.add(driver)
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
    return info.lower, info.upper


def reach_bound(chain: Chain, spec: WorkspaceSpec) -> float:
    """An upper bound of the frame's distance from the origin: every offset of the
    chain at full length, and prismatic strokes at their far ends."""
    total = float(np.linalg.norm(chain.t_end))
    for s in chain.steps:
        total += float(np.linalg.norm(s.t0))
        if s.kind == "prismatic":
            lo, hi = spec.lower[s.column], spec.upper[s.column]
            total += abs(s.factor) * max(abs(lo), abs(hi)) + abs(s.offset)
    return total


SAMPLES_PER_CELL = 30  # --voxel auto: at least about this many samples per cell


EXTENT_SAMPLES = 4096  # --voxel auto: samples that size the set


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
    probe = WorkspaceSpec(**{**_fields(spec), "samples": EXTENT_SAMPLES, "seed": 0})
    points, _, _ = chain.evaluate(sample_values(probe, 0), rank)
    half = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0))) / 2
    if not half > 0:
        return 0.0, 0.0
    h0 = half / 15
    cells = np.unique(np.floor((points - points.min(axis=0)) / h0).astype(np.int64), axis=0)
    return half, len(cells) * h0**rank


def _probe(chain: Chain, spec: WorkspaceSpec) -> tuple[np.ndarray, np.ndarray]:
    """Positions and Jacobians at a few configurations (RANK_SAMPLES, seed 0)."""
    probe = WorkspaceSpec(**{**_fields(spec), "samples": RANK_SAMPLES, "seed": 0})
    return chain.jacobian(sample_values(probe, 0))


def motion_shape(chain: Chain, spec: WorkspaceSpec, bound: float) -> WorkspaceSpec:
    """The spec with the dimension the frame moves in (the largest rank of J over a
    few configurations: a planar arm's is 2), and the plane or line those
    configurations lie in, if they do (to FLAT_TOLERANCE of the reach bound)."""
    points, J = _probe(chain, spec)
    scale = max(float(np.abs(J).max()), 1e-300)
    rank = int(max(np.linalg.matrix_rank(j, tol=1e-9 * scale) for j in J.transpose(2, 0, 1)))
    rank = max(1, rank)
    return WorkspaceSpec(
        **{
            **_fields(spec),
            "rank": rank,
            "flat": wm.fit_flat(points, rank, bound),
            "flat_tolerance": wm.FLAT_TOLERANCE * bound,
        }
    )


def moving_columns(chain: Chain, spec: WorkspaceSpec) -> list[bool]:
    """For each sampled joint: does it move the frame's origin (a column of J that
    is not zero at some of a few configurations)?"""
    _, J = _probe(chain, spec)
    size = np.abs(J).max(axis=(0, 2))  # per column
    scale = max(float(size.max()), 1e-300)
    return [bool(s > 1e-12 * scale) for s in size]


def _fields(spec: WorkspaceSpec) -> dict:
    return {f: getattr(spec, f) for f in spec.__dataclass_fields__}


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
    if joints is not None and not any(moving_columns(Chain(kin, spec), spec)):
        raise InputError(
            f"no joint of --joints moves the origin of frame '{frame}' (they turn it about "
            "itself): its workspace is one point"
        )
    if joints is None:  # leave out what turns the frame about its own origin only
        moving = moving_columns(Chain(kin, spec), spec)
        still = [j.name for j, m in zip(infos, moving) if not m]
        if len(still) == len(infos):
            raise InputError(
                f"no joint moves the origin of frame '{frame}': its workspace is one point"
            )
        if still:
            infos = [j for j, m in zip(infos, moving) if m]
            spec = _spec(kin, urdf_text, frame, infos, base_q, voxel, samples, seed)
    chain = Chain(kin, spec)
    bound = reach_bound(chain, spec)
    spec = motion_shape(chain, spec, bound)
    if voxel is None:
        rank = min(3, spec.rank)
        half, extent = _set_size(chain, spec, rank)
        size = nice_voxel(half or bound, spec.samples, rank, extent)
        spec = WorkspaceSpec(**{**_fields(spec), "voxel": size})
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
        drive = _driver(kin, name, columns)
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


# -- the report --------------------------------------------------------------------


def volumes_at(vmap: VoxelMap, voxel: float, n: int) -> float:
    """The reachable volume the first n samples give."""
    return float(np.count_nonzero(vmap.first < n)) * voxel**3


def interior_count(vmap: VoxelMap) -> int:
    """The occupied voxels whose neighbours (faces, edges and corners) are all
    occupied, along every axis the map spans (a planar map in z = 0: the eight in
    its plane): a lower estimate of the volume of the sampled set, as the
    occupied voxels are an upper one."""
    return wm.cell_measure(vmap.keys, vmap.count, vmap.cells.lo, vmap.cells.hi, 3)[1]


def kind_of(spec: WorkspaceSpec, vmap: VoxelMap) -> str:
    """volume, plane, surface, line or curve: the shape of the set the frame moves in."""
    if spec.rank >= 3:
        return "volume"
    flat = bool(spec.flat) and vmap.flat is not None and vmap.off_flat <= spec.flat_tolerance
    if spec.rank == 2:
        return "plane" if flat else "surface"
    return "line" if flat else "curve"


MEASURE_UNITS = {"volume": "m^3", "plane": "m^2", "surface": "m^2", "line": "m", "curve": "m"}


def measure_of(spec: WorkspaceSpec, vmap: VoxelMap, n: int | None = None) -> dict:
    """The set's measure in the dimension the frame moves in, from the first n
    samples (all by default): the estimate, and the occupied and interior cells'
    measures beside it (measures.py explains each)."""
    kind = kind_of(spec, vmap)
    h = spec.voxel
    size = h ** min(3, spec.rank)
    out: dict[str, Any] = {"kind": kind, "unit": MEASURE_UNITS[kind]}
    grid = vmap.cells if kind in ("volume", "surface", "curve") else vmap.flat
    assert grid is not None
    keep = grid.first < (n if n is not None else vmap.samples + 1)
    cells = grid.before(n) if n is not None else grid
    if kind in ("surface", "curve"):
        if kind == "surface":
            w = vmap.wn[keep] / vmap.count[keep]
            if vmap.edge is not None:
                w = np.where(vmap.edge[keep] > 0, w / 2, w)
            once = vmap.second[keep] >= (n if n is not None else NO_SECOND)
            est = float(w.sum() + 2 * w[once].sum())
        else:
            est = wm.chord_sum(cells.count, cells.lo, cells.hi)
        interior: float | None = None
    else:
        dims = {"volume": 3, "plane": 2, "line": 1}[kind]
        est, inner = wm.cell_measure(cells.keys, cells.count, cells.lo, cells.hi, dims)
        interior = sig(inner * size)
    out.update(estimate=sig(est * size), occupied=sig(len(cells) * size), interior=interior)
    out["cells"] = len(cells)
    if kind == "plane":
        out["normal"] = np.cross(spec.flat[1], spec.flat[2]).tolist()
    elif kind == "line":
        out["direction"] = list(spec.flat[1])
    return out


def parse_dexterous(text: str) -> tuple[float, bool]:
    """'50%' (of the largest manipulability sampled) or an absolute value."""
    from ..numbers import parse_number

    t = text.strip()
    relative = t.endswith("%")
    value = parse_number(t[:-1] if relative else t)
    if value is None or value < 0 or (relative and value > 100):
        raise ValueError(f"expected a percentage (50%) or a manipulability >= 0, got {text!r}")
    return (value / 100 if relative else value), relative


def report(
    spec: WorkspaceSpec,
    vmap: VoxelMap,
    kin: Kinematics,
    source: str,
    dexterous: tuple[float, bool] = (0.5, True),
    degrees: bool = True,
    held: Mapping[str, float] | None = None,
) -> dict:
    """The figures of a run, JSON-ready (SI lengths; joint ranges in user units)."""
    v3 = spec.voxel**3
    n = spec.samples
    interior = interior_count(vmap)
    measure = measure_of(spec, vmap)
    marks = sorted({max(1, n // 4), max(1, n // 2), n})
    convergence = [
        {
            "samples": k,
            "volume": sig(volumes_at(vmap, spec.voxel, k)),
            "estimate": measure["estimate"] if k == n else measure_of(spec, vmap, k)["estimate"],
        }
        for k in marks
    ]
    wmax = float(vmap.wmax.max()) if len(vmap) else 0.0
    value, relative = dexterous
    threshold = value * wmax if relative else value
    dexterous_voxels = vmap.wmax >= threshold
    dex = int(np.count_nonzero(dexterous_voxels))
    dex_estimate = None
    if measure["kind"] == "volume":
        fill, _ = wm.cell_fill(vmap.keys, vmap.count, vmap.cells.lo, vmap.cells.hi, 3)
        dex_estimate = sig(float(fill[dexterous_voxels].sum()) * v3)
    ranges = {}
    for name, lo, hi in zip(spec.joints, spec.lower, spec.upper):
        info = kin.joint(name)
        ranges[name] = [info.user_value(lo, degrees), info.user_value(hi, degrees)]
    units = {n: kin.joint(n).unit(degrees) for n in [*spec.joints, *(held or {})]}
    return {
        "units": {
            "lengths": "m",
            "volume": "m^3",
            "joints": units,
            "manipulability": manipulability_unit(kin, spec),
        },
        "source": source,
        "frame": spec.frame,
        "samples": n,
        "seed": spec.seed,
        "voxel": spec.voxel,
        "joints": ranges,
        "held": dict(held or {}),
        "rejected": vmap.rejected,
        "voxels": len(vmap),
        "volume_estimate": measure["estimate"] if measure["kind"] == "volume" else 0.0,
        "volume": sig(len(vmap) * v3),
        "interior_voxels": interior,
        "interior_volume": sig(interior * v3),
        "measure": measure,
        "volume_note": VOLUME_NOTE,
        "convergence": convergence,
        "bbox": {"min": vmap.lo.tolist(), "max": vmap.hi.tolist()},
        "max_reach": vmap.reach,
        "manipulability": {
            "rank": spec.rank,
            "max": wmax,
            "mean": float(vmap.wsum.sum() / max(1, vmap.samples)),
        },
        "dexterous": {
            "threshold": threshold,
            "of_max": value if relative else None,
            "voxels": dex,
            "volume": sig(dex * v3),
            "estimate": dex_estimate,
        },
    }


VOLUME_NOTE = (
    "volume_estimate counts interior voxels (all 26 neighbours occupied) as full and "
    "boundary voxels by the fraction of them the set fills (the extent of their samples "
    "across a face, else one half); volume (every occupied voxel counted full) is an "
    "upper bound, interior_volume a lower one; all three converge to the set's volume "
    "as the voxel shrinks and the samples grow; a frame that moves on a surface or a "
    "curve has no volume (0): see measure"
)


def sig(x: float) -> float:
    """`x` to 12 significant digits: a count times voxel^3 without float noise
    (0.131513, not 0.13151300000000002)."""
    return float(f"{x:.12g}")


def manipulability_unit(kin: Kinematics, spec: WorkspaceSpec) -> str:
    """What the manipulability is and its unit: a product of r singular values, each
    m/rad for revolute columns and m/m (no unit) for prismatic ones."""
    kinds = {kin.joint(n).kind == "prismatic" for n in spec.joints}
    r = spec.rank
    if kinds == {False}:
        unit = "m/rad" if r == 1 else f"m^{r}/rad^{r}"
    elif kinds == {True}:
        unit = "none (m/m)"
    else:
        unit = f"between none and m^{r}/rad^{r} (m/rad per revolute column, m/m per prismatic)"
    return f"product of the {r} singular values of the position Jacobian; unit {unit}"


def render_json(rep: dict) -> str:
    return json.dumps(rep, indent=2)


def _g(x: float) -> str:
    return f"{x:.6g}"


SHAPE_WORDS = {
    "volume": "volume",
    "plane": "area",
    "surface": "area",
    "line": "length",
    "curve": "length",
}


def render_table(rep: dict) -> str:
    n = rep["samples"]
    lines = [
        f"workspace of {rep['frame']} ({rep['source']}): {n} samples of "
        f"{len(rep['joints'])} joints, seed {rep['seed']}, voxel {num(rep['voxel'])} m",
    ]
    for name, (lo, hi) in rep["joints"].items():
        lines.append(f"  {name:<22} {_g(lo)} .. {_g(hi)} {rep['units']['joints'][name]}")
    for name, value in rep["held"].items():
        lines.append(f"  {name:<22} held at {_g(value)} {rep['units']['joints'][name]}")
    if rep["rejected"]:
        lines.append(f"{rep['rejected']} samples rejected: a mimic follower left its limits")
    lines += _measure_lines(rep)
    lo, hi = rep["bbox"]["min"], rep["bbox"]["max"]
    lines.append(
        "bounding box        "
        + "  ".join(f"{a} {_g(lo[i])} .. {_g(hi[i])}" for i, a in enumerate("xyz"))
        + " m"
    )
    lines.append(f"max reach           {_g(rep['max_reach'])} m from the root (world origin)")
    man = rep["manipulability"]
    lines.append(f"manipulability      max {_g(man['max'])}, mean {_g(man['mean'])}")
    dex = rep["dexterous"]
    of = f", {_g(100 * dex['of_max'])} % of the max" if dex["of_max"] is not None else ""
    if dex["estimate"] is not None:
        lines.append(
            f"dexterous volume    {_g(dex['estimate'])} m^3 (estimate, as the reachable one; "
            f"{dex['voxels']} voxels whose best manipulability >= {_g(dex['threshold'])}{of},"
            f" {_g(dex['volume'])} m^3 counted full)"
        )
    else:
        lines.append(
            f"dexterous voxels    {dex['voxels']} ({_g(dex['volume'])} m^3 counted full) whose "
            f"best manipulability >= {_g(dex['threshold'])}{of}"
        )
    lines.append(f"(manipulability: {rep['units']['manipulability']})")
    return "\n".join(lines)


def _measure_lines(rep: dict) -> list[str]:
    """The measure, its bounds and how it was counted; the voxel map's volumes; the
    convergence of the estimate."""
    m, u = rep["measure"], rep["measure"]["unit"]
    kind, word = m["kind"], SHAPE_WORDS[m["kind"]]
    h = num(rep["voxel"])
    head = f"reachable {word:<9} {_g(m['estimate'])} {u}"
    if m["interior"] is not None:
        head += f" (estimate; between {_g(m['interior'])} and {_g(m['occupied'])} {u})"
    lines = [head]
    if kind == "volume":
        lines += [
            f"  occupied          {_g(rep['volume'])} m^3 ({rep['voxels']} voxels of "
            f"{_g(rep['voxel'] ** 3)} m^3, each counted full: an upper bound)",
            f"  interior          {_g(rep['interior_volume'])} m^3 ({rep['interior_voxels']} "
            "voxels whose 26 neighbours are all occupied: a lower bound)",
            "  the estimate counts interior voxels full and boundary voxels by the fraction "
            "of them the set fills",
        ]
    elif kind in ("plane", "line"):
        axis = "normal" if kind == "plane" else "direction"
        cell = "pixels" if kind == "plane" else "bins"
        lines.append(
            f"  the frame moves in a {kind} ({axis} {' '.join(_g(x) for x in m[axis])}): "
            f"{m['cells']} {cell} of {h} m in it are occupied, the estimate counts "
            "interior ones full and boundary ones by the fraction of them the set fills"
        )
    else:
        per = "1/|n|_1 of the surface's normal" if kind == "surface" else "its samples' chord"
        lines.append(
            f"  the frame moves on a {kind}, not in a {'plane' if kind == 'surface' else 'line'}:"
            f" {rep['voxels']} voxels of {h} m are crossed ({_g(m['occupied'])} {u} at one "
            f"voxel {'face' if kind == 'surface' else 'edge'} each), each weighted by {per}"
        )
    if kind != "volume":
        lines.append(
            f"voxel map           {rep['voxels']} voxels, {_g(rep['volume'])} m^3 (a {kind} "
            "has no volume: these are the voxels it crosses)"
        )
    conv = rep["convergence"]
    lines.append(f"{word} with the first samples (estimate; occupied volume):")
    for c in conv:
        lines.append(
            f"  with {c['samples']:>12} samples  {_g(c['estimate'])} {u}; {_g(c['volume'])} m^3"
        )
    if len(conv) >= 2 and conv[-2]["estimate"] > 0:
        change = 100 * (conv[-1]["estimate"] / conv[-2]["estimate"] - 1)
        lines.append(f"  change of the estimate over the last doubling  {change:+.2f} %")
    return lines


# -- outputs -----------------------------------------------------------------------

COLUMNS = ("x", "y", "z", "count", "manipulability_mean", "manipulability_max")


def voxel_table(vmap: VoxelMap, voxel: float) -> np.ndarray:
    """(M, 6): voxel centre x y z (m), count, mean and max manipulability."""
    centres = vmap.indices() * voxel
    mean = vmap.wsum / np.maximum(vmap.count, 1)
    return np.column_stack([centres, vmap.count.astype(float), mean, vmap.wmax])


def npy_bytes(table: np.ndarray) -> bytes:
    import io

    buf = io.BytesIO()
    np.save(buf, table, allow_pickle=False)
    return buf.getvalue()


def csv_bytes(table: np.ndarray) -> bytes:
    rows = [",".join(("x_m", "y_m", "z_m", "count", "manipulability_mean", "manipulability_max"))]
    for x, y, z, c, mean, mx in table.tolist():
        rows.append(f"{num(x)},{num(y)},{num(z)},{int(c)},{num(mean)},{num(mx)}")
    return ("\n".join(rows) + "\n").encode()


def colours(w: np.ndarray) -> np.ndarray:
    """(M, 3) uint8 colours of manipulability, 0 dark blue to the max yellow
    (a viridis-like ramp, in numpy)."""
    stops = np.array(
        [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]], float
    )
    top = float(w.max()) if len(w) else 0.0
    t = w / top if top > 0 else np.zeros_like(w)
    pos = np.clip(t, 0, 1) * (len(stops) - 1)
    i = np.minimum(pos.astype(int), len(stops) - 2)
    f = (pos - i)[:, None]
    return np.rint(stops[i] * (1 - f) + stops[i + 1] * f).astype(np.uint8)


def ply_bytes(table: np.ndarray) -> bytes:
    """An ASCII PLY point cloud: voxel centres coloured by their best manipulability,
    with the count and both manipulabilities as extra properties."""
    rgb = colours(table[:, 5])
    head = [
        "ply",
        "format ascii 1.0",
        "comment robosim workspace: voxel centres (m), coloured by max manipulability",
        f"element vertex {len(table)}",
        "property double x",
        "property double y",
        "property double z",
        "property uchar red",
        "property uchar green",
        "property uchar blue",
        "property int count",
        "property double manipulability_mean",
        "property double manipulability_max",
        "end_header",
    ]
    rows = [
        f"{num(x)} {num(y)} {num(z)} {r} {g} {b} {int(c)} {num(mean)} {num(mx)}"
        for (x, y, z, c, mean, mx), (r, g, b) in zip(table.tolist(), rgb.tolist())
    ]
    return ("\n".join(head + rows) + "\n").encode()


OUTPUT_WRITERS = {".npy": npy_bytes, ".csv": csv_bytes, ".ply": ply_bytes}
