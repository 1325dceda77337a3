"""`(command "sphere" CENTRE RADIUS)`: a solid sphere."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..numbers import num
from .base import MeshLoader, Point, Primitive, UrdfFiles, fmt_point
from .mass import MassProperties
from .shape import Shape, trimesh_shape


@dataclass(frozen=True)
class Sphere(Primitive):
    center: Point
    radius: float

    kind = "sphere"

    def describe(self) -> str:
        return f'(command "sphere" {fmt_point(self.center)} {self.radius:g})'

    def to_json(self) -> dict:
        return {"command": "sphere", "center": list(self.center), "radius": self.radius}

    def bounds(self) -> np.ndarray:
        c = np.asarray(self.center, float)
        return np.array([c - self.radius, c + self.radius])

    def mass_properties(self, density: float, meshes: MeshLoader) -> MassProperties:
        r = self.radius
        m = density * 4 / 3 * math.pi * r**3
        return MassProperties(m, np.asarray(self.center, float), np.eye(3) * 2 / 5 * m * r * r)

    def manifold(self, sections: int):
        import manifold3d as m3

        return m3.Manifold.sphere(self.radius, sections).translate(tuple(self.center))

    def shapes(self, sections: int, meshes: MeshLoader) -> list[Shape]:
        import trimesh

        m = trimesh.creation.uv_sphere(radius=self.radius, count=[sections, max(4, sections // 2)])
        m.apply_translation(self.center)
        return [trimesh_shape(m)]

    def urdf_geometry(self, files: UrdfFiles) -> tuple[Point, str]:
        return self.center, f'<sphere radius="{num(self.radius)}"/>'
