"""Mass properties of a link's primitives together: analytic when they are
disjoint, of their boolean union (shared volume counted once) when they overlap."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..primitives import MeshLoader, Primitive
from ..primitives.mass import MassProperties, combine, solid_properties

UNION_SECTIONS = 128  # facets of round primitives when overlapping parts are merged
MAX_UNION = 64  # solids of one link merged by a boolean union at most
TEST_SECTIONS = 48  # facets when testing whether two solids really intersect


def overlapping(primitives: Sequence[Primitive]) -> bool:
    """Whether two solid primitives share volume: their bounding boxes first (cheap),
    then, only for those, the solids themselves (a box and a sphere whose boxes
    overlap may still not touch: they keep their exact formulas)."""
    solids = [(p, b) for p in primitives if (b := p.bounds()) is not None]
    if len(solids) > MAX_UNION:
        return False  # too many for a boolean union: each solid by its exact formula
    for i, (p, a) in enumerate(solids):
        for q, b in solids[i + 1 :]:
            if np.all(np.minimum(a[1], b[1]) - np.maximum(a[0], b[0]) > 1e-12):
                if _intersect(p, q):
                    return True
    return False


def _intersect(p: Primitive, q: Primitive) -> bool:
    s, t = p.manifold(TEST_SECTIONS), q.manifold(TEST_SECTIONS)
    if s is None or t is None:
        return True  # no solid to test with: take the bounding boxes' word
    shared = (s ^ t).volume()
    return bool(shared > 1e-9 * min(s.volume(), t.volume()))


def body_properties(
    primitives: Sequence[Primitive], density: float, meshes: MeshLoader
) -> MassProperties | None:
    """The link body's mass properties in D; None when it has no volume."""
    if overlapping(primitives):
        return union_properties(primitives, density, meshes)
    return combine([p.mass_properties(density, meshes) for p in primitives])


def union_properties(
    primitives: Sequence[Primitive], density: float, meshes: MeshLoader
) -> MassProperties | None:
    """Mass properties of the union of overlapping primitives (each volume counted
    once), from manifold3d's boolean union of finely tessellated solids. Primitives
    without a solid for the union (meshes) are added by their own properties."""
    import manifold3d as m3

    solids = []
    parts: list[MassProperties | None] = []
    for p in primitives:
        solid = p.manifold(UNION_SECTIONS)
        if solid is not None:
            solids.append(solid)
        else:  # a mesh; lines and flat boxes have no volume (None)
            parts.append(p.mass_properties(density, meshes))
    if solids:
        union = m3.Manifold.batch_boolean(solids, m3.OpType.Add).to_mesh()
        vertices = np.asarray(union.vert_properties, float)[:, :3]
        parts.append(solid_properties(vertices, np.asarray(union.tri_verts), density))
    return combine(parts)
