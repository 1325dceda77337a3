"""Many configurations' frame poses (`robosim fk --batch`, paths): Pinocchio's
own forward kinematics, so that every pose is bit for bit what
`pin.framesForwardKinematics` gives row by row, on every core
(robosim_cli.parallel).

A batch of some thousand rows runs several rows per Pinocchio call, on a model
of a few copies of the robot side by side (kinematics/replicas.py: the same
operations on the same numbers). Otherwise per row `pin.framesForwardKinematics`
for a model of few frames, else `pin.forwardKinematics` and
`pin.updateFramePlacement` of the asked frames only (the same SE3 product
framesForwardKinematics does for all of them). Either way one copy of each
placement's 12 numbers from a view of Pinocchio's own memory: no Python object
per row beyond the row's view of q."""

from __future__ import annotations

import functools
import math
import mmap
from collections.abc import Callable, Sequence

import numpy as np
import pinocchio as pin

from ..parallel import can_fork, chunk_ranges, ordered_map
from .replicas import WORTH_ROWS, Replicas, frames_view

MIN_ROWS = 10_000  # per chunk: some ms of Pinocchio, far above a fork and a hand-over
CHUNKS_PER_WORKER = 8  # a progress line that moves, and cores that finish together
# Pinocchio's framesForwardKinematics (every frame, one call) is cheaper than
# forwardKinematics and an updateFramePlacement call per asked frame while the
# model has at most this many frames per asked frame (each costs some ns in C++,
# a Python call some hundred); both compute each frame's oMf the same way.
FRAMES_PER_UPDATE = 30
BLOCK_ROWS = 1024  # rows computed between two writes: buffers that stay in the cache


def batch_poses(
    model: pin.Model,
    qs: np.ndarray,
    frame_ids: Sequence[int],
    *,
    workers: int | None = 1,
    progress: Callable[[int], None] | None = None,
) -> np.ndarray:
    """N x F x 4 x 4 world poses of the frames at each row of qs (N x nq), in
    `workers` processes (None: one per core; 1: this process).
    `progress(rows_done)` is called here, in this process, in row order.

    Forked workers write their rows straight into the result, an array in
    memory shared with them: no pose is pickled or sent."""
    shape = (qs.shape[0], len(frame_ids), 4, 4)
    if len(pose_chunks(qs.shape[0], workers)) > 1 and workers != 1 and can_fork():
        size = math.prod(shape)  # a pool: the workers' writes must reach this process
        out = np.frombuffer(mmap.mmap(-1, max(1, size * 8)), float)[:size].reshape(shape)
    else:
        out = np.empty(shape)

    def put(start: int, block: np.ndarray) -> None:
        out[start : start + len(block)] = block

    write_poses(model, qs, frame_ids, put, workers=workers, progress=progress)
    return out


def write_poses(
    model: pin.Model,
    qs: np.ndarray,
    frame_ids: Sequence[int],
    write: Callable[[int, np.ndarray], None],
    *,
    workers: int | None = 1,
    progress: Callable[[int], None] | None = None,
) -> None:
    """batch_poses, each block of rows handed to write(first_row, poses) as it is
    done (poses: rows x F x 4 x 4, a buffer used again after: copy it), in the
    process that computed it, a forked worker's (os.pwrite to a file descriptor
    the worker inherited works), blocks in no particular order."""
    ranges = pose_chunks(qs.shape[0], workers)
    ids = list(frame_ids)
    side = Replicas.of(model, ids) if qs.shape[0] >= WORTH_ROWS else None
    task = functools.partial(_poses_of, model, side, qs, ids, write)
    done = None if progress is None else (lambda k: progress(ranges[k - 1].stop))
    for _ in ordered_map(task, ranges, workers=workers, progress=done):
        pass


def pose_chunks(n: int, workers: int | None) -> list[range]:
    """The chunks of rows write_poses hands to its workers."""
    return chunk_ranges(n, workers, per_worker=CHUNKS_PER_WORKER, min_size=MIN_ROWS)


def _poses_of(
    model: pin.Model,
    side: Replicas | None,
    qs: np.ndarray,
    ids: list[int],
    write: Callable[[int, np.ndarray], None],
    rows: range,
) -> None:
    """write() the frames' 4x4 world poses at qs[rows], block by block: small
    buffers, used again, so no fresh memory (no page faults) per block."""
    data = model.createData() if side is None else side.data
    views = [joined(data, f) for f in ids] if side is None else []
    step = BLOCK_ROWS if side is None else (BLOCK_ROWS // side.copies) * side.copies
    step = max(1, min(step, len(rows)))
    buf, poses = np.empty((step, len(ids), 12)), np.empty((step, len(ids), 4, 4))
    for start in range(rows.start, rows.stop, step):
        block = qs[start : min(rows.stop, start + step)]
        if side is None:
            placements(model, data, block, ids, views, buf)
        else:
            side.placements(block, buf)
        homogeneous(buf[: len(block)], poses[: len(block)])
        write(start, poses[: len(block)])


def placements(
    model: pin.Model,
    data: pin.Data,
    qs: np.ndarray,
    ids: list[int],
    views: list[np.ndarray | None],
    buf: np.ndarray,
) -> None:
    """buf[:len(qs)] (rows x F x 12): each frame's rotation (column-major) and
    translation at each row of qs, as Pinocchio's data.oMf holds them; views:
    joined(data, id) of each frame."""
    fk, update, every = pin.forwardKinematics, pin.updateFramePlacement, None
    if model.nframes <= FRAMES_PER_UPDATE * len(ids):  # one call for all beats one per frame
        every = pin.framesForwardKinematics
    first = views[0] if views else None
    if len(ids) == 1 and first is not None:  # the common case, one frame: no inner loop
        fid, put = ids[0], buf[:, 0].__setitem__
        if every is not None:
            for i, q in enumerate(qs):
                every(model, data, q)
                put(i, first)
            return
        for i, q in enumerate(qs):
            fk(model, data, q)
            update(model, data, fid)
            put(i, first)
        return
    for i, q in enumerate(qs):
        (fk if every is None else every)(model, data, q)
        for k, fid in enumerate(ids):
            if every is None:
                update(model, data, fid)
            view = views[k]
            if view is not None:
                buf[i, k] = view
            else:  # see joined(): the rotation and the translation one by one
                placement = data.oMf[fid]
                buf[i, k, :9] = placement.rotation.T.reshape(9)
                buf[i, k, 9:] = placement.translation


def joined(data: pin.Data, fid: int) -> np.ndarray | None:
    """A read-only view of the 12 numbers of data.oMf[fid] in Pinocchio's memory
    (replicas.frames_view), or None (the caller then copies the two parts)."""
    view = frames_view(data, fid, 1)
    return None if view is None else view[0]


def homogeneous(block: np.ndarray, out: np.ndarray) -> None:
    """n x F x 12 placements (placements()) into n x F x 4 x 4 matrices."""
    out[..., :3, :3] = block[..., :9].reshape(*block.shape[:-1], 3, 3).swapaxes(-1, -2)
    out[..., :3, 3] = block[..., 9:]
    out[..., 3, :3] = 0.0
    out[..., 3, 3] = 1.0
