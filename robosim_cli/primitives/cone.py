"""`(command "cone" BASE RADIUS HEIGHT)`: a solid cone, base disc at BASE, apex at
BASE + (0 0 HEIGHT). URDF has no cone: it becomes a small generated STL file."""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

import numpy as np

from ..numbers import num
from .base import MeshLoader, Point, UrdfFiles
from .cylinder import Axial
from .mass import MassProperties
from .shape import Shape, trimesh_shape

CONE_SECTIONS = 48  # facets of the generated STL


@dataclass(frozen=True)
class Cone(Axial):
    kind = "cone"

    def _radii(self) -> tuple[float, float]:
        return self.radius, 0.0

    def mass_properties(self, density: float, meshes: MeshLoader) -> MassProperties:
        r, h = self.radius, self.height
        m = density * math.pi * r * r * abs(h) / 3
        ixx = 3 / 20 * m * r * r + 3 / 80 * m * h * h  # about the centre of mass
        centre = np.asarray(self.base, float) + (0, 0, h / 4)
        return MassProperties(m, centre, np.diag([ixx, ixx, 3 / 10 * m * r * r]))

    def shapes(self, sections: int, meshes: MeshLoader) -> list[Shape]:
        import trimesh

        m = trimesh.creation.cone(radius=self.radius, height=abs(self.height), sections=sections)
        if self.height < 0:  # a half turn about x keeps the mesh closed and outward-facing
            m.apply_transform(trimesh.transformations.rotation_matrix(math.pi, (1, 0, 0)))
        m.apply_translation(self.base)
        return [trimesh_shape(m)]

    def urdf_geometry(self, files: UrdfFiles) -> tuple[Point, str]:
        from xml.sax.saxutils import quoteattr  # here: its import (urllib's) is slow

        stem = f"cone_r{num(self.radius)}_h{num(self.height)}"
        filename = files.generated(stem, cone_stl(self.radius, self.height))
        return self.base, f"<mesh filename={quoteattr(filename)}/>"


def cone_stl(radius: float, height: float, sections: int = CONE_SECTIONS) -> bytes:
    """A closed cone (base disc on z = 0, apex at z = height) as binary STL."""
    ring = [
        (
            radius * math.cos(2 * math.pi * k / sections),
            radius * math.sin(2 * math.pi * k / sections),
            0.0,
        )
        for k in range(sections)
    ]
    apex, centre = (0.0, 0.0, height), (0.0, 0.0, 0.0)
    tris: list[tuple[Point, Point, Point]] = []
    for k in range(sections):
        a, b = ring[k], ring[(k + 1) % sections]
        side, base = (a, b, apex), (centre, b, a)
        if height < 0:  # keep normals outward when the cone points down
            side, base = (b, a, apex), (centre, a, b)
        tris += [side, base]
    out = [b"robosim cone".ljust(80, b" "), struct.pack("<I", len(tris))]
    for p, q, r in tris:
        u = [q[i] - p[i] for i in range(3)]
        v = [r[i] - p[i] for i in range(3)]
        n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
        length = math.sqrt(sum(c * c for c in n)) or 1.0
        out.append(struct.pack("<12fH", *(c / length for c in n), *p, *q, *r, 0))
    return b"".join(out)
