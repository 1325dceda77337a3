"""`(mesh "part.stl" SCALE)`: a mesh file (stl, obj, dae, glb, gltf, ply), scaled.

A mesh whose file is not there (a URDF imported without its meshes) is kept as a
reference: the name as written (a package:// name, which the language does not
look up, or a file not found), written unchanged to the URDF; what must read it
(mass from geometry) is an error at the call, the drawing commands leave it out.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import CompileError, Pos, error
from ..numbers import vec
from .base import MeshLoader, Point, Primitive, UrdfFiles, fmt_point
from .mass import MassProperties
from .shape import MeshReference, Shape


@dataclass(frozen=True)
class Mesh(Primitive):
    path: Path | None  # the file (where it would be, when not found); None: package://
    scale: Point
    reference: str = ""  # the name as written when no file was found: a reference
    name_pos: Pos | None = field(default=None, compare=False)  # where the name is written

    kind = "mesh"

    def describe(self) -> str:
        return f'(mesh "{self.reference or self.path}" {fmt_point(self.scale)})'

    def to_json(self) -> dict:
        out: dict = {"command": "mesh", "file": self.reference or str(self.path)}
        if self.reference:
            out["found"] = False
        return {**out, "scale": list(self.scale)}

    def missing_meshes(self) -> tuple[MeshReference, ...]:
        at = self.name_pos or self.pos
        return (MeshReference(self.reference, self.path, at),) if self.reference else ()

    def mass_properties(self, density: float, meshes: MeshLoader) -> MassProperties | None:
        """Of the file's triangles as one body; an open mesh (no well-defined volume)
        by its convex hull. Imports trimesh only when used. A reference (no file)
        is an error at the call: the link's mass is computed from its geometry."""
        if self.reference:
            what = (
                f"mesh file not found: {self.path}"
                if self.path is not None
                else f"mesh {self.reference!r} is a package:// name, which the compiler "
                "does not look up"
            )
            raise CompileError(
                [
                    error(
                        f"{what}; the link's mass properties are computed from its "
                        "geometry, which needs the file: give the link (mass M), (inertia "
                        "...) and (com ...), or (inertial ...), or put the file there",
                        self.pos,
                    )
                ]
            )
        assert self.path is not None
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
        return () if self.reference or self.path is None else (self.path,)

    def shapes(self, sections: int, meshes: MeshLoader) -> list[Shape]:
        """The file's parts; none for a reference (the drawing commands say so)."""
        if self.reference or self.path is None:
            return []
        return meshes.load(self.path, self.scale, pos=self.pos)

    def urdf_geometry(self, files: UrdfFiles) -> tuple[Point, str]:
        """A package:// reference unchanged; a file (there or not) as the URDF's
        files name one: relative to its folder."""
        from xml.sax.saxutils import quoteattr  # here: its import (urllib's) is slow

        scale = "" if self.scale == (1.0, 1.0, 1.0) else f' scale="{vec(self.scale)}"'
        name = files.mesh_path(self.path) if self.path is not None else self.reference
        return (0.0, 0.0, 0.0), f"<mesh filename={quoteattr(name)}{scale}/>"
