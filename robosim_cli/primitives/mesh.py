"""`(mesh "part.stl" SCALE)`: a mesh file (stl, obj, dae, glb, gltf, ply), scaled."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from ..numbers import vec
from .base import MeshLoader, Point, Primitive, Shape, UrdfFiles, fmt_point
from .mass import MassProperties


@dataclass(frozen=True)
class Mesh(Primitive):
    path: Path
    scale: Point

    kind = "mesh"

    def describe(self) -> str:
        return f'(mesh "{self.path}" {fmt_point(self.scale)})'

    def to_json(self) -> dict:
        return {"command": "mesh", "file": str(self.path), "scale": list(self.scale)}

    def mass_properties(self, density: float, meshes: MeshLoader) -> MassProperties | None:
        """Of the file's triangles as one body; an open mesh (no well-defined volume)
        by its convex hull. Imports trimesh only when used."""
        import trimesh

        parts = meshes.load(self.path, self.scale, pos=self.pos)
        offsets = np.cumsum([0] + [len(p.vertices) for p in parts[:-1]])
        tm = trimesh.Trimesh(
            np.vstack([p.vertices for p in parts]),
            np.vstack([p.faces + o for p, o in zip(parts, offsets)]),
        )
        if not tm.is_volume:
            from scipy.spatial import QhullError

            try:
                tm = tm.convex_hull
            except (QhullError, ValueError):  # flat or a few triangles: no volume at all
                return None
        if not tm.volume > 0:
            return None
        tm.density = density
        return MassProperties(
            float(tm.mass), np.asarray(tm.center_mass), np.asarray(tm.moment_inertia)
        )

    def input_files(self) -> tuple[Path, ...]:
        return (self.path,)

    def shapes(self, sections: int, meshes: MeshLoader) -> list[Shape]:
        return meshes.load(self.path, self.scale, pos=self.pos)

    def urdf_geometry(self, files: UrdfFiles) -> tuple[Point, str]:
        scale = "" if self.scale == (1.0, 1.0, 1.0) else f' scale="{vec(self.scale)}"'
        return (0.0, 0.0, 0.0), f"<mesh filename={quoteattr(files.mesh_path(self.path))}{scale}/>"
