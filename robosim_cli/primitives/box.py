"""`(command "box" CORNER CORNER)`: an axis-aligned box by two opposite corners."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..numbers import vec
from .base import MeshLoader, Point, Primitive, UrdfFiles, fmt_point
from .mass import MassProperties

if TYPE_CHECKING:  # what it draws: built by the commands that draw
    from .shape import Shape


@dataclass(frozen=True)
class Box(Primitive):
    """An axis-aligned box by two opposite corners."""

    corner1: Point
    corner2: Point

    kind = "box"

    def describe(self) -> str:
        return f'(command "box" {fmt_point(self.corner1)} {fmt_point(self.corner2)})'

    def to_json(self) -> dict:
        return {"command": "box", "corner1": list(self.corner1), "corner2": list(self.corner2)}

    def bounds(self) -> np.ndarray:
        a, b = np.asarray(self.corner1, float), np.asarray(self.corner2, float)
        return np.array([np.minimum(a, b), np.maximum(a, b)])

    def mass_properties(self, density: float, meshes: MeshLoader) -> MassProperties | None:
        lo, hi = self.bounds()
        a, b, c = hi - lo
        volume = a * b * c
        if volume <= 0:
            return None
        m = density * volume
        inertia = np.diag([b * b + c * c, a * a + c * c, a * a + b * b]) * m / 12
        return MassProperties(m, (lo + hi) / 2, inertia)

    def manifold(self, sections: int):
        import manifold3d as m3

        lo, hi = self.bounds()
        size = hi - lo
        if not np.all(size > 0):
            return None
        return m3.Manifold.cube(tuple(size)).translate(tuple(lo))

    def shapes(self, sections: int, meshes: MeshLoader) -> list[Shape]:
        """Its 8 vertices are exactly the corners."""
        import trimesh

        from .shape import trimesh_shape

        return [trimesh_shape(trimesh.creation.box(bounds=self.bounds()))]

    def urdf_geometry(self, files: UrdfFiles) -> tuple[Point, str]:
        a, b = self.corner1, self.corner2
        center = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2)
        size = tuple(abs(y - x) for x, y in zip(a, b))
        return center, f'<box size="{vec(size)}"/>'
