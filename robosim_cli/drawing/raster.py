"""A z-buffer rasteriser in numpy: flat-coloured triangles to an RGBA image,
the nearest surface at every pixel.

Triangles are given in raster coordinates (x to the right and y down, in
pixels; z toward the viewer, any unit). A pixel belongs to a triangle when its
centre lies inside or on an edge of it, so triangles that share an edge leave
no gap between them, and the depth test keeps, at every pixel, the triangle
nearest the viewer (exact ties are broken the same way on every run). The work
is vectorised over batches of triangles: each triangle fills the run of pixels
it covers on each row of its bounding box (scanlines).
"""

from __future__ import annotations

import numpy as np

BATCH_FRAGMENTS = 1 << 21  # bounding-box pixels per batch of triangles, about
EDGE_EPS = 1e-7  # a centre this close outside an edge (relative to the area) counts as on it


def rasterise(tris: np.ndarray, rgba: np.ndarray, width: int, height: int) -> np.ndarray:
    """An (height, width, 4) float image of the triangles `tris` (n, 3, 3) coloured
    `rgba` (n, 4); pixels no triangle covers are (0, 0, 0, 0)."""
    zbuf = np.full(width * height, -np.inf)
    owner = np.full(width * height, -1, dtype=np.int64)
    tris = np.asarray(tris, float).reshape(-1, 3, 3)
    x, y = tris[:, :, 0], tris[:, :, 1]
    j0 = np.ceil(x.min(axis=1) - 0.5).clip(0, None)
    j1 = np.floor(x.max(axis=1) - 0.5).clip(None, width - 1)
    i0 = np.ceil(y.min(axis=1) - 0.5).clip(0, None)
    i1 = np.floor(y.max(axis=1) - 0.5).clip(None, height - 1)
    area = (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0])
    keep = (j1 >= j0) & (i1 >= i0) & (np.abs(area) > 1e-12) & np.isfinite(tris).all(axis=(1, 2))
    index = np.flatnonzero(keep)
    plane = _planes(tris[index], area[index], j0[index], i0[index])
    box = np.stack([j0, j1, i0, i1], 1)[index].astype(np.int64)
    # Batches of triangles whose boxes hold about BATCH_FRAGMENTS pixels in all.
    cost = np.cumsum((box[:, 1] - box[:, 0] + 1) * (box[:, 3] - box[:, 2] + 1))
    cuts = np.searchsorted(
        cost,
        np.arange(BATCH_FRAGMENTS, cost[-1] if len(cost) else 0, BATCH_FRAGMENTS),
        side="right",
    )
    for m in np.split(np.arange(len(index)), np.unique(cuts)):
        if len(m):
            _spans(plane[m], index[m], box[m], width, zbuf, owner)
    image = np.zeros((width * height, 4))
    hit = owner >= 0
    image[hit] = np.asarray(rgba, float)[owner[hit]]
    return image.reshape(height, width, 4)


def _planes(t: np.ndarray, area: np.ndarray, j0: np.ndarray, i0: np.ndarray) -> np.ndarray:
    """Per triangle (n, 4, 3): the three barycentric weights and the depth as affine
    functions (value at the centre of the box's first pixel, step per column, per row)."""
    x, y, z = t[:, :, 0], t[:, :, 1], t[:, :, 2]
    inv = 1.0 / area
    # w0 = ((x2 - x1)(cy - y1) - (cx - x1)(y2 - y1)) / area, w1 likewise from vertex 2 to 0.
    a0, b0 = -(y[:, 2] - y[:, 1]) * inv, (x[:, 2] - x[:, 1]) * inv
    a1, b1 = -(y[:, 0] - y[:, 2]) * inv, (x[:, 0] - x[:, 2]) * inv
    cx, cy = j0 + 0.5, i0 + 0.5
    w0 = a0 * (cx - x[:, 1]) + b0 * (cy - y[:, 1])
    w1 = a1 * (cx - x[:, 2]) + b1 * (cy - y[:, 2])
    dz0, dz1 = z[:, 0] - z[:, 2], z[:, 1] - z[:, 2]
    zc = z[:, 2] + w0 * dz0 + w1 * dz1
    za, zb = a0 * dz0 + a1 * dz1, b0 * dz0 + b1 * dz1
    rows = [(w0, a0, b0), (w1, a1, b1), (1.0 - w0 - w1, -a0 - a1, -b0 - b1), (zc, za, zb)]
    return np.stack([np.stack(r, 1) for r in rows], 1)


def _spans(plane, ids, box, width, zbuf, owner) -> None:
    """Scan each triangle row by row: the run of pixel centres inside all three edges,
    then the depth test of every pixel of every run."""
    rows = box[:, 3] - box[:, 2] + 1
    tri = np.repeat(np.arange(len(ids)), rows)
    di = np.arange(len(tri)) - np.repeat(np.cumsum(rows) - rows, rows)
    lo = np.zeros(len(tri))
    hi = (box[:, 1] - box[:, 0]).astype(float)[tri]
    for k in range(3):
        c = plane[tri, k, 0] + plane[tri, k, 2] * di + EDGE_EPS
        a = plane[tri, k, 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            bound = -c / a  # c + a * dj >= 0
        lo = np.where(a > 0, np.maximum(lo, bound), lo)
        hi = np.where(a < 0, np.minimum(hi, bound), hi)
        hi = np.where((a == 0) & (c < 0), -1.0, hi)
    lo, hi = np.ceil(lo).astype(np.int64), np.floor(hi).astype(np.int64)
    count = np.maximum(hi - lo + 1, 0)
    run = np.repeat(np.arange(len(tri)), count)
    dj = lo[run] + np.arange(len(run)) - np.repeat(np.cumsum(count) - count, count)
    t, di = tri[run], di[run]
    depth = plane[t, 3, 0] + plane[t, 3, 1] * dj + plane[t, 3, 2] * di
    pix = (box[t, 2] + di) * width + box[t, 0] + dj
    np.maximum.at(zbuf, pix, depth)
    won = depth >= zbuf[pix]
    owner[pix[won]] = ids[t[won]]
