"""Closed collision meshes as solids, for `robosim path`'s collision checks.

coal tests a mesh (a BVH of triangles) as a surface: a link wholly inside a
mesh obstacle touches none of its triangles and is not in collision, though
the same obstacle as a `<box>` holds it. A mesh that is closed bounds a solid,
and here a point is told inside or outside it.

- Closed: after merging vertices that coincide to MERGE_DECIMALS decimals (as
  trimesh merges them when it loads a mesh), every edge is shared by exactly
  two triangles: trimesh's `is_watertight`. An open mesh (a sheet, a box
  without its lid) stays a surface.
- Inside: a ray from the point crosses the surface an odd number of times
  (Moller-Trumbore against every triangle). Three rays in unrelated
  directions vote, so a ray through an edge or a vertex, counted twice or
  not at all, is outvoted.

The triangles come from coal's own BVH (what coal tests), read once per mesh.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

MERGE_DECIMALS = 8  # trimesh's merge tolerance: vertices within 1e-8 are one
# Unrelated directions, none along an axis or a diagonal (faces of boxes and
# meshes made by hand lie along those).
RAYS = np.array(
    [
        [0.5773502691896258, 0.5345224838248488, 0.6172133998483676],
        [-0.6123724356957945, 0.7071067811865476, 0.3535533905932737],
        [0.2672612419124244, -0.4082482904638631, 0.8728715609439696],
    ]
)
RAYS = RAYS / np.linalg.norm(RAYS, axis=1, keepdims=True)


@dataclass
class Surface:
    """A collision mesh's triangles, in its own frame."""

    vertices: np.ndarray  # (V, 3)
    triangles: np.ndarray  # (T, 3) vertex indices

    @cached_property
    def closed(self) -> bool:
        return is_closed(self.vertices, self.triangles)

    @cached_property
    def _box(self) -> tuple[np.ndarray, np.ndarray]:
        return self.vertices.min(axis=0), self.vertices.max(axis=0)

    @cached_property
    def _corners(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        v0 = self.vertices[self.triangles[:, 0]]
        return (
            v0,
            self.vertices[self.triangles[:, 1]] - v0,
            self.vertices[self.triangles[:, 2]] - v0,
        )

    def contains(self, point: np.ndarray) -> bool:
        """Whether `point` (in the mesh's frame) lies inside the closed mesh."""
        p = np.asarray(point, float)
        lo, hi = self._box
        if not (lo[0] <= p[0] <= hi[0] and lo[1] <= p[1] <= hi[1] and lo[2] <= p[2] <= hi[2]):
            return False
        votes = sum(_crossings(self._corners, p, d) % 2 for d in RAYS)
        return votes >= 2


def is_closed(vertices: np.ndarray, triangles: np.ndarray) -> bool:
    """Watertight, as trimesh says: every edge shared by exactly two triangles once
    coinciding vertices are merged (see the module)."""
    if not len(triangles):
        return False
    _, merged = np.unique(np.round(vertices, MERGE_DECIMALS), axis=0, return_inverse=True)
    t = merged.reshape(-1)[triangles]
    edges = np.sort(t[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    return bool(np.all(counts == 2))


def _crossings(
    corners: tuple[np.ndarray, np.ndarray, np.ndarray], p: np.ndarray, d: np.ndarray
) -> int:
    """How many triangles the ray p + t d (t > 0) crosses (Moller-Trumbore)."""
    v0, e1, e2 = corners
    pvec = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, pvec)
    ok = np.abs(det) > 1e-300
    inv = np.zeros_like(det)
    inv[ok] = 1.0 / det[ok]
    tvec = p - v0
    u = np.einsum("ij,ij->i", tvec, pvec) * inv
    qvec = np.cross(tvec, e1)
    v = (qvec @ d) * inv
    t = np.einsum("ij,ij->i", e2, qvec) * inv
    return int(np.count_nonzero(ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)))


def surface_of(bvh) -> Surface:
    """The triangles of a coal BVH model (a loaded collision mesh)."""
    vertices = np.array(bvh.vertices(), float).reshape(-1, 3)
    triangles = np.array(
        [(t[0], t[1], t[2]) for t in map(bvh.tri_indices, range(bvh.num_tris))], dtype=np.int64
    ).reshape(-1, 3)
    return Surface(vertices, triangles)
