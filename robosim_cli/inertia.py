"""Mass properties of the drawing primitives, exact, and of their union.

Each primitive's inertia is about its own centre of mass in the axes of the
object's frames (D and J differ only by a translation, and every primitive is
axis-aligned in D), so a link's inertia is the parallel-axis sum.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .values import Box, Cone, Cylinder, Mesh, Primitive, Sphere


@dataclass(frozen=True)
class MassProperties:
    mass: float
    com: np.ndarray  # (3,)
    inertia: np.ndarray  # (3, 3) about the centre of mass

    def scaled(self, mass: float) -> MassProperties:
        k = mass / self.mass
        return MassProperties(mass, self.com, self.inertia * k)


def box_properties(lo, hi, density: float) -> MassProperties | None:
    lo, hi = np.minimum(lo, hi), np.maximum(lo, hi)
    a, b, c = hi - lo
    volume = a * b * c
    if volume <= 0:
        return None
    m = density * volume
    inertia = np.diag([b * b + c * c, a * a + c * c, a * a + b * b]) * m / 12
    return MassProperties(m, (lo + hi) / 2, inertia)


def cylinder_properties(base, r: float, h: float, density: float) -> MassProperties:
    """Solid cylinder, base disc at `base`, axis along z (h < 0: along -z)."""
    length = abs(h)
    m = density * math.pi * r * r * length
    ixx = m * (3 * r * r + length * length) / 12
    centre = np.asarray(base, float) + (0, 0, h / 2)
    return MassProperties(m, centre, np.diag([ixx, ixx, m * r * r / 2]))


def sphere_properties(center, r: float, density: float) -> MassProperties:
    m = density * 4 / 3 * math.pi * r**3
    return MassProperties(m, np.asarray(center, float), np.eye(3) * 2 / 5 * m * r * r)


def cone_properties(base, r: float, h: float, density: float) -> MassProperties:
    """Solid cone, base disc at `base`, apex at base + (0 0 h)."""
    m = density * math.pi * r * r * abs(h) / 3
    ixx = 3 / 20 * m * r * r + 3 / 80 * m * h * h  # about the centre of mass
    centre = np.asarray(base, float) + (0, 0, h / 4)
    return MassProperties(m, centre, np.diag([ixx, ixx, 3 / 10 * m * r * r]))


def mesh_properties(mesh: Mesh, density: float) -> MassProperties | None:
    """trimesh's mass properties of a mesh file (imports trimesh only when used)."""
    import trimesh

    from .meshes import MeshCache

    parts = MeshCache().load(mesh.path, mesh.scale, pos=mesh.pos)
    offsets = np.cumsum([0] + [len(p.vertices) for p in parts[:-1]])
    tm = trimesh.Trimesh(
        np.vstack([p.vertices for p in parts]),
        np.vstack([p.faces + o for p, o in zip(parts, offsets)]),
    )
    if not tm.is_volume:
        # An open mesh has no well-defined volume: use its convex hull.
        tm = tm.convex_hull
    if tm.volume <= 0:
        return None
    tm.density = density
    return MassProperties(float(tm.mass), np.asarray(tm.center_mass), np.asarray(tm.moment_inertia))


def primitive_properties(p: Primitive, density: float) -> MassProperties | None:
    """None for what has no volume (lines, flat boxes)."""
    if isinstance(p, Box):
        return box_properties(np.asarray(p.corner1, float), np.asarray(p.corner2, float), density)
    if isinstance(p, Cylinder):
        return cylinder_properties(p.base, p.radius, p.height, density)
    if isinstance(p, Sphere):
        return sphere_properties(p.center, p.radius, density)
    if isinstance(p, Cone):
        return cone_properties(p.base, p.radius, p.height, density)
    if isinstance(p, Mesh):
        return mesh_properties(p, density)
    return None


UNION_SECTIONS = 128  # facets of round primitives when overlapping parts are merged


def _bounds(p: Primitive) -> np.ndarray | None:
    """Axis-aligned bounds (2, 3) of a solid primitive in D."""
    if isinstance(p, Box):
        a, b = np.asarray(p.corner1, float), np.asarray(p.corner2, float)
        return np.array([np.minimum(a, b), np.maximum(a, b)])
    if isinstance(p, (Cylinder, Cone)):
        c = np.asarray(p.base, float)
        lo = c + (-p.radius, -p.radius, min(0.0, p.height))
        hi = c + (p.radius, p.radius, max(0.0, p.height))
        return np.array([lo, hi])
    if isinstance(p, Sphere):
        c = np.asarray(p.center, float)
        return np.array([c - p.radius, c + p.radius])
    return None  # meshes: their bounds need the file; lines have no volume


def overlapping(primitives) -> bool:
    """Whether two solid primitives' bounding boxes share volume."""
    boxes = [b for b in (_bounds(p) for p in primitives) if b is not None]
    for i, a in enumerate(boxes):
        for b in boxes[i + 1 :]:
            if np.all(np.minimum(a[1], b[1]) - np.maximum(a[0], b[0]) > 1e-12):
                return True
    return False


def union_properties(primitives, density: float) -> MassProperties | None:
    """Mass properties of the union of overlapping primitives (each volume counted
    once), from manifold3d's boolean union of finely tessellated solids."""
    import manifold3d as m3

    solids = []
    for p in primitives:
        if isinstance(p, Box):
            lo = np.minimum(p.corner1, p.corner2)
            size = np.abs(np.subtract(p.corner2, p.corner1))
            if np.all(size > 0):
                solids.append(m3.Manifold.cube(tuple(size)).translate(tuple(lo)))
        elif isinstance(p, (Cylinder, Cone)):
            top = p.radius if isinstance(p, Cylinder) else 0.0
            low, high = (p.radius, top) if p.height > 0 else (top, p.radius)
            solid = m3.Manifold.cylinder(abs(p.height), low, high, UNION_SECTIONS)
            shift = np.asarray(p.base, float) + (0, 0, min(0.0, p.height))
            solids.append(solid.translate(tuple(shift)))
        elif isinstance(p, Sphere):
            solids.append(m3.Manifold.sphere(p.radius, UNION_SECTIONS).translate(tuple(p.center)))
    parts = [primitive_properties(p, density) for p in primitives if isinstance(p, Mesh)]
    if solids:
        union = m3.Manifold.batch_boolean(solids, m3.OpType.Add).to_mesh()
        vertices = np.asarray(union.vert_properties, float)[:, :3]
        parts.append(solid_properties(vertices, np.asarray(union.tri_verts), density))
    return combine(parts)


def solid_properties(
    vertices: np.ndarray, faces: np.ndarray, density: float
) -> MassProperties | None:
    """Mass properties of a closed, outward-facing triangle mesh (divergence theorem:
    a signed tetrahedron from the origin per face)."""
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    det = np.einsum("ij,ij->i", a, np.cross(b, c))  # 6 x signed volume
    volume = det.sum() / 6
    if volume <= 0:
        return None
    s = a + b + c
    centre = (det[:, None] * s).sum(axis=0) / 24 / volume
    # Second moment about the origin, per tetrahedron det/120 (s s^T + a a^T + b b^T + c c^T).
    outer = (
        np.einsum("i,ij,ik->jk", det, s, s)
        + np.einsum("i,ij,ik->jk", det, a, a)
        + np.einsum("i,ij,ik->jk", det, b, b)
        + np.einsum("i,ij,ik->jk", det, c, c)
    ) / 120
    mass = density * volume
    second = density * outer - mass * np.outer(centre, centre)  # about the centre of mass
    inertia = np.trace(second) * np.eye(3) - second
    return MassProperties(mass, centre, inertia)


def combine(parts: list[MassProperties]) -> MassProperties | None:
    """The compound body: total mass, common centre, parallel-axis shifted inertia."""
    parts = [p for p in parts if p is not None and p.mass > 0]
    if len(parts) <= 1:
        return parts[0] if parts else None
    mass = sum(p.mass for p in parts)
    com = sum(p.mass * p.com for p in parts) / mass
    inertia = np.zeros((3, 3))
    for p in parts:
        d = p.com - com
        inertia += p.inertia + p.mass * (d @ d * np.eye(3) - np.outer(d, d))
    return MassProperties(mass, com, inertia)


def inertia_problem(inertia: np.ndarray) -> str | None:
    """Why a tensor is not a physical inertia, or None."""
    if not np.allclose(inertia, inertia.T, atol=1e-12):
        return "is not symmetric"
    moments = np.linalg.eigvalsh(inertia)
    if moments.min() <= 0:
        return (
            f"is not positive definite (principal moments {', '.join(f'{m:g}' for m in moments)})"
        )
    a, b, c = sorted(moments)
    if a + b < c * (1 - 1e-9):
        return f"breaks the triangle inequality (principal moments {a:g} + {b:g} < {c:g})"
    return None


def placeholder(mass: float = 1e-3) -> MassProperties:
    """A small valid body for links that have no volume: a 1 cm solid sphere."""
    r = 0.01
    return MassProperties(mass, np.zeros(3), np.eye(3) * 2 / 5 * mass * r * r)
