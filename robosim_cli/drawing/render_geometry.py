"""Geometry for pictures: weld, decimate (vertex clustering) and split a row's
parts into independent triangles and segments that sort well by depth."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .scene import WorldPart

SMALL_PART_FACES = 256  # parts this light keep their geometry when decimating
SPLIT_DIVISIONS = 24  # faces/segments longer than diagonal/this are split for sorting


@dataclass
class _Mesh:
    vertices: np.ndarray  # (N, 3)
    faces: np.ndarray  # (M, 3)
    rgba: np.ndarray  # (4,)
    closed: bool


@dataclass
class Soup:
    """One row's drawable geometry as independent triangles and segments."""

    tris: np.ndarray  # (M, 3, 3)
    normals: np.ndarray  # (M, 3) unit
    tri_rgba: np.ndarray  # (M, 4)
    closed: np.ndarray  # (M,) bool: cull back faces
    segs: np.ndarray  # (K, 2, 3)
    seg_rgba: np.ndarray  # (K, 4)


def _valid_faces(part: WorldPart) -> np.ndarray | None:
    if part.faces is None:
        return None
    f = np.asarray(part.faces, dtype=np.int64).reshape(-1, 3)
    f = f[_usable(part, f)]
    return f if len(f) else None


def _valid_segments(part: WorldPart) -> np.ndarray | None:
    if part.segments is None:
        return None
    s = np.asarray(part.segments, dtype=np.int64).reshape(-1, 2)
    s = s[_usable(part, s)]
    return s if len(s) else None


def _usable(part: WorldPart, index: np.ndarray) -> np.ndarray:
    """Rows of `index` whose vertices exist and are finite."""
    v = np.asarray(part.vertices, dtype=float).reshape(-1, 3)
    ok: np.ndarray = np.asarray(((index >= 0) & (index < len(v))).all(axis=1))
    finite = np.isfinite(v).all(axis=1)
    ok[ok] = finite[index[ok]].all(axis=1)
    return ok


def _weld(vertices: np.ndarray) -> np.ndarray:
    """Index of each vertex among the distinct positions (to 1e-6 of the part's size)."""
    lo = vertices.min(axis=0)
    span = float(np.ptp(vertices, axis=0).max()) or 1.0
    q = np.rint((vertices - lo) * ((2**20 - 1) / span)).astype(np.int64)
    key = (q[:, 0] << 42) | (q[:, 1] << 21) | q[:, 2]
    return np.unique(key, return_inverse=True)[1].reshape(-1)


def is_closed(vertices: np.ndarray, faces: np.ndarray) -> bool:
    """Whether the triangles bound a volume: every edge is shared by exactly two
    faces that run it in opposite directions (after welding coincident vertices)."""
    if len(faces) < 4:
        return False
    f = _weld(np.asarray(vertices, float))[faces]
    f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 2] != f[:, 0])]
    if len(f) < 4:
        return False
    n = int(f.max()) + 1
    a = f.reshape(-1)
    b = f[:, [1, 2, 0]].reshape(-1)
    directed = np.sort(a * n + b)
    if (np.diff(directed) == 0).any():
        return False
    reverse = b * n + a
    i = np.searchsorted(directed, reverse).clip(max=len(directed) - 1)
    return bool((directed[i] == reverse).all())


def _signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    v = vertices[faces]
    return float(np.einsum("ij,ij->i", v[:, 0], np.cross(v[:, 1], v[:, 2])).sum()) / 6.0


def _area(vertices: np.ndarray, faces: np.ndarray) -> float:
    v = vertices[faces]
    return 0.5 * float(np.linalg.norm(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]), axis=1).sum())


def _cluster(
    vertices: np.ndarray, faces: np.ndarray, origin: np.ndarray, cell: float, dims: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Vertex clustering on a grid of `cell`-sized voxels anchored at `origin`."""
    q = np.floor((vertices - origin) / cell).astype(np.int64)
    q = np.clip(q, 0, dims - 1)
    key = (q[:, 0] * dims[1] + q[:, 1]) * dims[2] + q[:, 2]
    uniq, inv = np.unique(key, return_inverse=True)
    inv = inv.reshape(-1)
    count = np.bincount(inv, minlength=len(uniq)).astype(float)[:, None]
    merged = np.stack([np.bincount(inv, vertices[:, k], len(uniq)) for k in range(3)], 1) / count
    f = inv[faces]
    f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 2] != f[:, 0])]
    if len(f):
        # Canonical rotation (smallest index first) keeps the winding, so a face
        # and its back side both survive; only true duplicates merge.
        r = np.argmin(f, axis=1)
        idx = (r[:, None] + np.arange(3)) % 3
        f = np.take_along_axis(f, idx, axis=1)
        f = np.unique(f, axis=0)
    # Drop the vertices no face uses any more.
    used = np.zeros(len(merged), bool)
    used[f.reshape(-1)] = True
    remap = np.cumsum(used) - 1
    return merged[used], remap[f]


Mesh = tuple[np.ndarray, np.ndarray]  # (vertices (N, 3), faces (M, 3))


def decimate(meshes: list[Mesh], face_budget: int) -> list[Mesh]:
    """Reduce meshes (vertices, faces) to about `face_budget` faces in all by vertex
    clustering on one voxel grid sized from their common bounding box.

    Light meshes (a few hundred faces: boxes, cylinders) are kept as they are so
    that small parts do not vanish; a mesh never loses all its faces.
    """
    total = sum(len(f) for _, f in meshes)
    if total <= face_budget or not meshes:
        return meshes
    small = [len(f) <= SMALL_PART_FACES for _, f in meshes]
    kept = sum(len(f) for (_, f), s in zip(meshes, small) if s)
    if kept > face_budget // 2:
        small = [False] * len(meshes)
        kept = 0
    heavy = [i for i, s in enumerate(small) if not s]
    target = max(face_budget - kept, len(heavy))
    allv = np.concatenate([meshes[i][0] for i in heavy])
    lo, hi = allv.min(axis=0), allv.max(axis=0)
    diag = float(np.linalg.norm(hi - lo)) or 1.0
    area = sum(_area(*meshes[i]) for i in heavy)
    # A surface clustered on cells of size h keeps about 2 area / h^2 triangles.
    cell = math.sqrt(2.0 * area / target) if area > 0 else diag / 100
    cell = max(cell, diag * 1e-5)

    def attempt(h: float) -> tuple[list[tuple[np.ndarray, np.ndarray]], int]:
        origin = lo - 0.5 * h
        dims = np.floor((hi - origin) / h).astype(np.int64) + 2
        out = []
        for i in heavy:
            v, f = meshes[i]
            cv, cf = _cluster(v, f, origin, h, dims)
            if len(cf) == 0:  # never lose a part: fall back to its own coarse copy
                cv, cf = v, f[:1]
            out.append((cv, cf))
        return out, sum(len(f) for _, f in out)

    best: tuple[list, int] | None = None
    for _ in range(10):
        result, n = attempt(cell)
        if n <= target and (best is None or n > best[1]):
            best = (result, n)
        if n > target:
            cell *= max(1.04, math.sqrt(n / target) * 1.02)
        elif n < 0.8 * target:
            cell *= max(0.6, math.sqrt(n / target))
        else:
            break
    if best is None:
        best = (result, n)
    reduced = iter(best[0])
    return [meshes[i] if small[i] else next(reduced) for i in range(len(meshes))]


def _split_triangles(tris: np.ndarray, src: np.ndarray, limit: float, cap: int):
    """Bisect triangles on their longest edge until every edge is under `limit`
    (or the count reaches `cap`). `src` maps each triangle to its original."""
    done_t: list[np.ndarray] = []
    done_s: list[np.ndarray] = []
    for _ in range(40):
        e = np.stack(
            [
                np.linalg.norm(tris[:, 1] - tris[:, 0], axis=1),
                np.linalg.norm(tris[:, 2] - tris[:, 1], axis=1),
                np.linalg.norm(tris[:, 0] - tris[:, 2], axis=1),
            ],
            axis=1,
        )
        long = e.max(axis=1) > limit
        total = sum(len(t) for t in done_t) + len(tris)
        if not long.any() or total + int(long.sum()) > cap:
            break
        done_t.append(tris[~long])
        done_s.append(src[~long])
        t, s = tris[long], src[long]
        w = np.argmax(e[long], axis=1)
        idx = (w[:, None] + np.arange(3)) % 3  # rotate: longest edge becomes a-b
        t = np.take_along_axis(t, idx[:, :, None], axis=1)
        a, b, c = t[:, 0], t[:, 1], t[:, 2]
        m = 0.5 * (a + b)
        tris = np.concatenate([np.stack([a, m, c], 1), np.stack([m, b, c], 1)])
        src = np.concatenate([s, s])
    done_t.append(tris)
    done_s.append(src)
    return np.concatenate(done_t), np.concatenate(done_s)


def _split_segments(segs: np.ndarray, rgba: np.ndarray, limit: float):
    length = np.linalg.norm(segs[:, 1] - segs[:, 0], axis=1)
    n = np.clip(np.ceil(length / limit), 1, 64).astype(np.int64)
    if (n == 1).all():
        return segs, rgba
    rep = np.repeat(np.arange(len(segs)), n)
    start = np.cumsum(n) - n
    k = np.arange(len(rep)) - np.repeat(start, n)
    t0 = (k / n[rep])[:, None]
    t1 = ((k + 1) / n[rep])[:, None]
    a, b = segs[rep, 0], segs[rep, 1]
    return np.stack([a + (b - a) * t0, a + (b - a) * t1], 1), rgba[rep]


def prepare_row(parts: list[WorldPart], face_budget: int, split_len: float) -> Soup:
    meshes: list[_Mesh] = []
    segs, seg_rgba = [], []
    for p in parts:
        v = np.asarray(p.vertices, dtype=float).reshape(-1, 3)
        rgba = np.clip(np.asarray(p.rgba, dtype=float).reshape(-1)[:4], 0, 1)
        if len(rgba) < 4:
            rgba = np.concatenate([rgba, np.ones(4 - len(rgba))])
        f = _valid_faces(p)
        if f is not None:
            used, f = np.unique(f, return_inverse=True)  # only the vertices faces use
            mv, f = v[used], f.reshape(-1, 3)
            closed = is_closed(mv, f)
            if closed and _signed_volume(mv, f) < 0:
                f = f[:, ::-1]  # inside out: turn the normals outward for culling
            meshes.append(_Mesh(mv, f, rgba, closed))
        s = _valid_segments(p)
        if s is not None:
            segs.append(v[s])
            seg_rgba.append(np.repeat(rgba[None], len(s), axis=0))

    reduced = decimate([(m.vertices, m.faces) for m in meshes], face_budget)
    tris = [v[f] for v, f in reduced]
    tri_rgba = [np.repeat(m.rgba[None], len(t), axis=0) for m, t in zip(meshes, tris)]
    closed_flags = [np.full(len(t), m.closed) for m, t in zip(meshes, tris)]

    if tris:
        t = np.concatenate(tris)
        n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
        norm = np.linalg.norm(n, axis=1)
        ok = norm > 0
        t, n, norm = t[ok], n[ok], norm[ok]
        normals = n / norm[:, None]
        rgba_all = np.concatenate(tri_rgba)[ok]
        closed_all = np.concatenate(closed_flags)[ok]
        cap = max(int(face_budget * 1.5), len(t) + face_budget // 4)
        t, src = _split_triangles(t, np.arange(len(t)), split_len, cap)
        soup_t, soup_n, soup_c, soup_k = t, normals[src], rgba_all[src], closed_all[src]
    else:
        soup_t = np.zeros((0, 3, 3))
        soup_n = np.zeros((0, 3))
        soup_c = np.zeros((0, 4))
        soup_k = np.zeros(0, bool)
    if segs:
        s, sc = _split_segments(np.concatenate(segs), np.concatenate(seg_rgba), split_len)
    else:
        s, sc = np.zeros((0, 2, 3)), np.zeros((0, 4))
    return Soup(soup_t, soup_n, soup_c, soup_k, s, sc)


def geometry_points(parts: list[WorldPart]) -> list[np.ndarray]:
    pts = []
    for p in parts:
        v = np.asarray(p.vertices, dtype=float).reshape(-1, 3)
        for idx in (_valid_faces(p), _valid_segments(p)):
            if idx is not None:
                pts.append(v[np.unique(idx)])
    return pts
