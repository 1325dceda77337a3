"""How big a workspace is: the estimate of its volume, area or length from a
map of cells (voxels of the frame's world positions, or pixels and bins in the
plane or on the line the frame moves in), and the shape words (plane,
surface, line, curve).

A cell is *occupied* when a sample falls in it; counting occupied cells
overstates the set by its boundary layer (each boundary cell counts as full)
and counting *interior* cells (every neighbour occupied: 26 for voxels, 8 for
pixels, 2 for bins) understates it. The estimate counts interior cells as
full and boundary cells by how much of them the set fills:

- a boundary cell on a face across one axis (its one empty face neighbour on
  one side, and every empty neighbour on that side): the extent of its
  samples along that axis, as a fraction of the cell, by the unbiased range
  of n uniform samples (range x (n + 1) / (n - 1)); exact for a face at any
  offset from the grid;
- every other boundary cell (on an edge, a corner, an oblique face): one half,
  the mean fill of the cells a plane at a random offset crosses.

A surface in 3-D (a frame whose Jacobian has rank 2, off a plane) crosses
about A |n|_1 / h^2 voxels of edge h, n its unit normal, so each voxel counts
the mean of 1/|n|_1 over its samples, n from the position Jacobian (the
adjugate of J J^T is |J1 x J2|^2 n n^T). A curve (rank 1, off a line) counts
in each voxel the diagonal of its samples' bounding box (the chord of the
curve through the voxel), by the same unbiased range.

Extents inside a cell are kept as 16-bit codes of the offset from the cell's
centre (`SUB` steps per cell), merged by minimum and maximum: exact, and the
same whatever order maps merge in.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

INDEX_BITS = 21  # bits per axis of a cell key
INDEX_OFFSET = 1 << (INDEX_BITS - 1)
MAX_INDEX = INDEX_OFFSET - 1  # cells per axis on each side of the origin
SUB = 65535  # extent codes per cell
# A boundary cell with no empty face neighbour (only an edge or corner neighbour
# empty): the set leaves out about a corner of it. Mirror of the cells whose
# filled part is a corner (about a quarter, by the product of their extents), as
# the cells a plane cuts mirror each other: three quarters. Calibrated on a ball
# and a box rotated off every axis (+1.5 % and +0.6 %; one half gives -4 %).
CORNER_EMPTY = 0.75
FLAT_TOLERANCE = 1e-9  # samples within this fraction of the reach of a plane (line) lie in it


def cells(coords: np.ndarray, size: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Integer cell indices (m, D) of cells of edge `size` centred at integer
    multiples of it, and the 16-bit codes of each point's offset inside its cell,
    rounded down (for minima) and up (for maxima)."""
    scaled = coords / size
    idx = np.floor(scaled + 0.5).astype(np.int64)
    off = (scaled - idx + 0.5) * SUB
    lo = np.clip(np.floor(off), 0, SUB).astype(np.uint16)
    hi = np.clip(np.ceil(off), 0, SUB).astype(np.uint16)
    return idx, lo, hi


def pack(idx: np.ndarray) -> np.ndarray:
    """One int64 key per row of D <= 3 indices, the first index in the high bits."""
    u = idx + np.int64(INDEX_OFFSET)
    key = np.zeros(len(idx), np.int64)
    for a in range(idx.shape[1]):
        key = (key << np.int64(INDEX_BITS)) | u[:, a]
    return key


def unpack(keys: np.ndarray, dims: int) -> np.ndarray:
    """(M, dims) integer indices of keys made by `pack`."""
    mask = np.int64((1 << INDEX_BITS) - 1)
    cols = [(keys >> np.int64(INDEX_BITS * (dims - 1 - a))) & mask for a in range(dims)]
    return np.stack(cols, axis=1).reshape(len(keys), dims) - np.int64(INDEX_OFFSET)


def neighbours(keys: np.ndarray, dims: int) -> dict[tuple[int, ...], np.ndarray]:
    """For each of the 3^dims - 1 neighbour offsets, whether that neighbour of each
    cell is occupied. `keys` sorted."""
    steps = [np.int64(1) << np.int64(INDEX_BITS * (dims - 1 - a)) for a in range(dims)]
    out = {}
    for d in itertools.product((-1, 0, 1), repeat=dims):
        if not any(d):
            continue
        shifted = keys + sum(np.int64(d[a]) * steps[a] for a in range(dims))
        at = np.minimum(np.searchsorted(keys, shifted), len(keys) - 1)
        out[d] = keys[at] == shifted
    return out


def range_factor(count: np.ndarray) -> np.ndarray:
    """(n + 1) / (n - 1): the sample range of n uniform draws, made unbiased; 0 for n = 1."""
    n = count.astype(float)
    return np.where(n >= 2, (n + 1) / np.maximum(n - 1, 1), 0.0)


def cell_measure(
    keys: np.ndarray, count: np.ndarray, lo: np.ndarray, hi: np.ndarray, dims: int
) -> tuple[float, int]:
    """The estimate, in cells, of the set's measure (see the module's text), and the
    number of interior cells. `keys` sorted; lo and hi (M, dims) extent codes."""
    fill, inside = cell_fill(keys, count, lo, hi, dims)
    return float(fill.sum()), int(np.count_nonzero(inside))


def cell_fill(
    keys: np.ndarray, count: np.ndarray, lo: np.ndarray, hi: np.ndarray, dims: int
) -> tuple[np.ndarray, np.ndarray]:
    """Per cell, the fraction of it the set fills, and whether it is interior. A
    boundary cell is *open* across an axis on a side whose face neighbour is empty:
    across both sides (the set is thinner than the cell there) it counts the
    extent of its samples along that axis; across one side of one axis only, with
    every empty neighbour on that side (a face), that extent too; across one side
    of several axes (an edge or corner, or an oblique face), the product of those
    extents, at most one half; open across none (only edge or corner neighbours
    empty), CORNER_EMPTY. Extents need 3 samples; below, one half."""
    if not len(keys):
        return np.zeros(0), np.zeros(0, bool)
    near = neighbours(keys, dims)
    inside = np.ones(len(keys), bool)
    for present in near.values():
        inside &= present
    extent = np.minimum((hi.astype(float) - lo) / SUB * range_factor(count)[:, None], 1.0)
    faces = [
        [~near[tuple(s if b == a else 0 for b in range(dims))] for s in (-1, 1)]
        for a in range(dims)
    ]
    both = [f[0] & f[1] for f in faces]
    one = [f[0] ^ f[1] for f in faces]
    thin = np.ones(len(keys))
    for a in range(dims):
        thin = np.where(both[a], thin * extent[:, a], thin)
    k = sum(o.astype(int) for o in one)
    several = np.ones(len(keys))
    for a in range(dims):
        several = np.where(one[a], several * extent[:, a], several)
    rest = np.where(k >= 2, np.minimum(several, 0.5), np.where(k == 0, CORNER_EMPTY, 0.5))
    any_both = np.logical_or.reduce(both)
    rest = np.where((k == 0) & any_both, 1.0, rest)
    for a in range(dims):
        for side in (-1, 1):
            face = tuple(side if b == a else 0 for b in range(dims))
            on_face = one[a] & ~near[face] & (k == 1)
            for d, present in near.items():
                if d[a] != side:
                    on_face &= present | _across_thin(d, both)
            rest = np.where(on_face, extent[:, a], rest)
    fill = np.where(count >= 3, thin * rest, 0.5)
    return np.where(inside, 1.0, fill), inside


def _across_thin(d: tuple[int, ...], both: list[np.ndarray]) -> np.ndarray:
    """Neighbours across an axis the set is thin along are empty by that, not by a face."""
    out = np.zeros(len(both[0]), bool)
    for b, thin in enumerate(both):
        if d[b]:
            out |= thin
    return out


def chord_sum(count: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
    """A curve's length in voxels: per voxel, the diagonal of its samples' box."""
    extent = (hi.astype(float) - lo) / SUB
    return float((np.sqrt((extent * extent).sum(axis=1)) * range_factor(count)).sum())


def orientation_weights(J: np.ndarray, rank: int) -> np.ndarray:
    """Per sample, 1/|n|_1 of the unit normal n of the surface (rank 2) or 1/|t|_1
    of the unit tangent t of the curve (rank 1) the frame moves on; 1 for rank 3
    and where J is singular. J: (3, k, m)."""
    x, y, z = J[0], J[1], J[2]
    a, b, c = (x * x).sum(axis=0), (y * y).sum(axis=0), (z * z).sum(axis=0)
    if rank >= 3:
        return np.ones(J.shape[2])
    if rank == 2:
        d, e, f = (x * y).sum(axis=0), (x * z).sum(axis=0), (y * z).sum(axis=0)
        diag = [b * c - f * f, a * c - e * e, a * b - d * d]  # the adjugate's: |J1 x J2|^2 n_i^2
    else:
        diag = [a, b, c]
    diag = [np.maximum(v, 0.0) for v in diag]
    norm1 = sum(np.sqrt(v) for v in diag)
    norm2 = np.sqrt(sum(diag))
    with np.errstate(invalid="ignore", divide="ignore"):
        w = norm2 / norm1
    return np.where(norm1 > 0, w, 1.0)


def fit_flat(points: np.ndarray, rank: int, reach: float) -> tuple[tuple[float, ...], ...]:
    """The plane (rank 2) or line (rank 1) the points lie in, to FLAT_TOLERANCE of
    `reach`: its point nearest the world origin, then its axes (2 or 1 unit
    vectors); () when they do not lie in one, or for rank 3."""
    if rank >= 3 or len(points) < 2:
        return ()
    centre = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centre)
    axes = [_signed(v) for v in vt]
    tol = FLAT_TOLERANCE * max(reach, 1e-300)
    if rank == 2:
        normal = axes[2]
        if np.abs((points - centre) @ normal).max() > tol:
            return ()
        u = _in_plane_axis(normal)
        basis = [u, np.cross(normal, u)]
        origin = normal * float(centre @ normal)
    else:
        d = axes[0]
        if off_line(points, centre, d).max() > tol:
            return ()
        basis = [d]
        origin = centre - d * float(centre @ d)
    return tuple(tuple(float(x) for x in row) for row in [origin, *basis])


def flat_coordinates(points: np.ndarray, flat) -> tuple[np.ndarray, float]:
    """Points in the coordinates of the plane or line `fit_flat` gave, and their
    largest distance from it."""
    origin, basis = np.array(flat[0]), np.array(flat[1:])
    rel = points - origin
    coords = rel @ basis.T
    if len(basis) == 2:
        off = np.abs(rel @ np.cross(basis[0], basis[1]))
    else:
        off = off_line(points, origin, basis[0])
    return coords, float(off.max()) if len(off) else 0.0


def off_line(points: np.ndarray, origin: np.ndarray, d: np.ndarray) -> np.ndarray:
    rel = points - origin
    return np.linalg.norm(rel - np.outer(rel @ d, d), axis=1)


def _signed(v: np.ndarray) -> np.ndarray:
    """v with its largest component positive (one of the two unit vectors of a direction)."""
    return v if v[np.argmax(np.abs(v))] > 0 else -v


def _in_plane_axis(normal: np.ndarray) -> np.ndarray:
    """The world axis closest to the plane, projected into it: x, y for the plane z = 0."""
    k = int(np.argmin(np.abs(normal)))
    e = np.zeros(3)
    e[k] = 1.0
    u = e - normal * float(normal @ e)
    return u / math.sqrt(float(u @ u))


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
