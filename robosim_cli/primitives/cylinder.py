"""`(command "cylinder" BASE RADIUS HEIGHT)`: a solid cylinder along +z from its base
centre (a negative height goes along -z, as AutoCAD's)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..numbers import num
from .base import MeshLoader, Point, Primitive, UrdfFiles, fmt_point
from .mass import MassProperties

if TYPE_CHECKING:  # what it draws: built by the commands that draw
    from .shape import Shape


@dataclass(frozen=True)
class Axial(Primitive):
    """A solid of revolution about z from a base disc: what cylinders and cones share."""

    base: Point  # centre of the bottom face
    radius: float
    height: float  # along +z (negative: along -z)

    def describe(self) -> str:
        return f'(command "{self.kind}" {fmt_point(self.base)} {self.radius:g} {self.height:g})'

    def to_json(self) -> dict:
        return {
            "command": self.kind,
            "base": list(self.base),
            "radius": self.radius,
            "height": self.height,
        }

    def bounds(self) -> np.ndarray:
        c, r = np.asarray(self.base, float), self.radius
        lo = c + (-r, -r, min(0.0, self.height))
        hi = c + (r, r, max(0.0, self.height))
        return np.array([lo, hi])

    def _radii(self) -> tuple[float, float]:
        """Radius at the base and at the far end."""
        raise NotImplementedError

    def manifold(self, sections: int):
        import manifold3d as m3

        bottom, top = self._radii()
        low, high = (bottom, top) if self.height > 0 else (top, bottom)
        solid = m3.Manifold.cylinder(abs(self.height), low, high, sections)
        shift = np.asarray(self.base, float) + (0, 0, min(0.0, self.height))
        return solid.translate(tuple(shift))


@dataclass(frozen=True)
class Cylinder(Axial):
    """A cylinder along z from its base centre."""

    kind = "cylinder"

    def _radii(self) -> tuple[float, float]:
        return self.radius, self.radius

    def mass_properties(self, density: float, meshes: MeshLoader) -> MassProperties:
        r, length = self.radius, abs(self.height)
        m = density * math.pi * r * r * length
        ixx = m * (3 * r * r + length * length) / 12
        centre = np.asarray(self.base, float) + (0, 0, self.height / 2)
        return MassProperties(m, centre, np.diag([ixx, ixx, m * r * r / 2]))

    def shapes(self, sections: int, meshes: MeshLoader) -> list[Shape]:
        import trimesh

        from .shape import trimesh_shape

        m = trimesh.creation.cylinder(
            radius=self.radius, height=abs(self.height), sections=sections
        )
        m.apply_translation(np.asarray(self.base) + (0.0, 0.0, self.height / 2))
        return [trimesh_shape(m)]

    def urdf_geometry(self, files: UrdfFiles) -> tuple[Point, str]:
        c = self.base
        center = (c[0], c[1], c[2] + self.height / 2)
        return center, f'<cylinder radius="{num(self.radius)}" length="{num(abs(self.height))}"/>'
