"""`(place (x y z) (roll pitch yaw) DRAWING ...)`: primitives moved and turned in the
drawing frame D, as URDF's <visual> and <collision> origins place their geometry.

The primitive is drawn in its own frame P = Trans(xyz) · Rz(yaw) · Ry(pitch) · Rx(roll)
(URDF's fixed-axis roll, pitch, yaw; the angles are kept in radians here).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .base import MeshLoader, Point, Primitive, UrdfFiles, fmt_point
from .mass import MassProperties
from .rotation import matrix_rpy, rotation_matrix
from .shape import Shape


@dataclass(frozen=True)
class Placed(Primitive):
    inner: Primitive
    xyz: Point
    rpy: Point  # radians

    kind = "place"

    def _matrix(self) -> np.ndarray:
        return rotation_matrix(self.rpy)

    def _apply(self, points: np.ndarray) -> np.ndarray:
        return points @ self._matrix().T + np.asarray(self.xyz, float)

    def describe(self) -> str:
        r, p, y = self.rpy
        degrees = (math.degrees(r), math.degrees(p), math.degrees(y))
        return f"(place {fmt_point(self.xyz)} {fmt_point(degrees)} {self.inner.describe()})"

    def to_json(self) -> dict:
        return {
            "command": "place",
            "xyz": list(self.xyz),
            "rpy": list(self.rpy),
            "primitive": self.inner.to_json(),
        }

    def mass_properties(self, density: float, meshes: MeshLoader) -> MassProperties | None:
        inner = self.inner.mass_properties(density, meshes)
        if inner is None:
            return None
        r = self._matrix()
        return MassProperties(
            inner.mass, self._apply(inner.com[None, :])[0], r @ inner.inertia @ r.T
        )

    def bounds(self) -> np.ndarray | None:
        b = self.inner.bounds()
        if b is None:
            return None
        corners = np.array(
            [[b[i, 0], b[j, 1], b[k, 2]] for i in (0, 1) for j in (0, 1) for k in (0, 1)]
        )
        moved = self._apply(corners)
        return np.array([moved.min(axis=0), moved.max(axis=0)])

    def manifold(self, sections: int):
        solid = self.inner.manifold(sections)
        if solid is None:
            return None
        m = np.hstack([self._matrix(), np.asarray(self.xyz, float)[:, None]])
        return solid.transform(m)

    def shapes(self, sections: int, meshes: MeshLoader) -> list[Shape]:
        return [
            Shape(self._apply(s.vertices), s.faces, s.segments, s.rgba)
            for s in self.inner.shapes(sections, meshes)
        ]

    def urdf_origin(self, files: UrdfFiles) -> tuple[Point, Point, str] | None:
        inner = self.inner.urdf_origin(files)
        if inner is None:
            return None
        center, rpy, element = inner
        if not any(center) and not any(rpy):  # exactly the placement written
            return self.xyz, self.rpy, element
        r = self._matrix()
        moved = self._apply(np.asarray([center], float))[0]
        turned = matrix_rpy(r @ rotation_matrix(rpy))
        return (float(moved[0]), float(moved[1]), float(moved[2])), turned, element

    def urdf_geometry(self, files: UrdfFiles) -> tuple[Point, str] | None:
        origin = self.urdf_origin(files)
        return None if origin is None else (origin[0], origin[2])

    def input_files(self):
        return self.inner.input_files()

    def missing_meshes(self):
        return self.inner.missing_meshes()
