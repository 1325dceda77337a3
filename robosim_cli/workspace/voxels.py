"""The voxel map of a workspace run: where the frame gets to.

Each chunk of samples is reduced at once to a `VoxelMap` (occupancy count, the
sum and the maximum of the manipulability, and the first sample index that
reached each voxel), so memory is bounded by the map, never by N: raw positions
never leave a chunk (`chunk_map`, the task). Maps combine in a tree whose shape
depends on the number of chunks only (`TreeReducer`), so the same seed and N
give the same map, bit for bit, whatever runs the chunks: this process
(`run_local`) or a Dask cluster (engine.py).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..kinematics.layer import LIMIT_TOLERANCE
from ..numbers import num
from . import measures as wm
from .chain import Chain, chain_of, manipulability
from .measures import MAX_INDEX
from .spec import WorkspaceSpec, sample_values

BLOCK = 1 << 16  # samples evaluated at once inside a chunk (bounds the temporaries)
NO_SECOND = np.iinfo(np.int64).max  # the second sample index of a voxel that holds one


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
    if not isinstance(chain, Chain):  # closed loops: samples that do not assemble are dropped
        return _loop_chunk(chain, spec, values, start, index, rejected)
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


def _loop_chunk(chain, spec: WorkspaceSpec, values, start, index, rejected) -> VoxelMap:
    """chunk_map's reduction for a LoopChain (workspace/loop_chain.py)."""
    ok, points, J = chain.solve(values)
    if index is None:
        index = start + np.arange(len(values), dtype=np.int64)
    rejected += int(np.count_nonzero(~ok))
    points, J, index, values = points[ok], J[:, :, ok], index[ok], values[ok]
    w, wn = manipulability(J, spec.rank), wm.orientation_weights(J, spec.rank)
    edge = _near_an_edge(J, spec, values) if spec.rank == 2 else None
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

    probe = dataclasses.replace(spec, samples=min(spec.samples, PROBE_BLOCK))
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
