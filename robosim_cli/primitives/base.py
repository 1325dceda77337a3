"""What every drawing primitive knows, and the two services it may be handed.

A primitive is drawn in its object's drawing frame D. Each kind is one class
(box.py, cylinder.py, ...) that knows its description in the language, its
JSON, its mass properties, its bounds, its solid for boolean unions, its
triangle mesh and its URDF geometry, so no other code switches on the kind.

Heavy libraries stay out of the module level: trimesh and manifold3d are
imported inside the methods that use them.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, ClassVar, Protocol

import numpy as np

from ..errors import Pos
from .mass import MassProperties

if TYPE_CHECKING:
    import manifold3d
    from typing_extensions import Self

    from .shape import MeshReference, Shape

Point = tuple[float, float, float]
RGBA = tuple[float, float, float, float]


class MeshLoader(Protocol):
    """Reads mesh files (the model's `MeshCache`): parts in file units times `scale`."""

    def load(
        self, path: Path, scale: Point = (1.0, 1.0, 1.0), pos: Pos | None = None
    ) -> list[Shape]: ...


class UrdfFiles(Protocol):
    """Where a URDF writer keeps generated mesh files and how it names mesh paths."""

    def generated(self, stem: str, data: bytes) -> str:
        """Store a generated mesh `stem`.stl; the filename the URDF writes for it."""
        ...

    def mesh_path(self, path: Path) -> str:
        """The filename the URDF writes for an existing mesh file."""
        ...


def fmt_point(x: Point) -> str:
    return "(" + " ".join(f"{c:g}" for c in x) + ")"


@dataclass(frozen=True)
class Primitive:
    """Base of the primitive classes, each a frozen dataclass; `pos` is the call that
    drew it, `rgba` its own colour (`(color (r g b a) ...)`, over the link's) and
    `label` its URDF <visual>/<collision> name (`(named "n" ...)`); all keyword-only,
    so each kind's own fields come first."""

    kind: ClassVar[str]  # the AutoCAD command, or "mesh"
    lines_only: ClassVar[bool] = False  # no surface: not a collision, no URDF form
    pos: Pos | None = field(default=None, kw_only=True)
    rgba: RGBA | None = field(default=None, kw_only=True)
    label: str | None = field(default=None, kw_only=True)

    def located(self, pos: Pos) -> Self:
        """The same primitive, drawn at `pos`."""
        return replace(self, pos=pos)

    def described(self) -> str:
        """The primitive as the language writes it, with its colour and name."""
        text = self.describe()
        if self.rgba is not None:
            text = f"(color ({' '.join(f'{c:g}' for c in self.rgba)}) {text})"
        if self.label is not None:
            escaped = self.label.replace("\\", "\\\\").replace('"', '\\"')
            text = f'(named "{escaped}" {text})'
        return text

    def json(self) -> dict:
        """to_json, with "color" and "name" when the primitive has them."""
        out = self.to_json()
        if self.rgba is not None:
            out["color"] = list(self.rgba)
        if self.label is not None:
            out["name"] = self.label
        return out

    def describe(self) -> str:
        """The primitive as the language writes it."""
        raise NotImplementedError

    def to_json(self) -> dict:
        raise NotImplementedError

    def mass_properties(self, density: float, meshes: MeshLoader) -> MassProperties | None:
        """Exact mass properties in D; None for what has no volume."""
        return None

    def bounds(self) -> np.ndarray | None:
        """Axis-aligned bounds (2, 3) in D of a solid; None for lines, or when the
        bounds need a file (meshes)."""
        return None

    def manifold(self, sections: int) -> manifold3d.Manifold | None:
        """The solid for a boolean union (round shapes with `sections` facets), or None
        when the primitive is added to a union by its own mass properties."""
        return None

    def shapes(self, sections: int, meshes: MeshLoader) -> list[Shape]:
        """Triangle meshes (or line segments) in D."""
        raise NotImplementedError

    def urdf_geometry(self, files: UrdfFiles) -> tuple[Point, str] | None:
        """(centre in D, the <geometry> element's content), or None: no URDF form."""
        return None

    def urdf_origin(self, files: UrdfFiles) -> tuple[Point, Point, str] | None:
        """(xyz in D, rpy in radians, the <geometry> element's content), or None."""
        geometry = self.urdf_geometry(files)
        return None if geometry is None else (geometry[0], (0.0, 0.0, 0.0), geometry[1])

    def input_files(self) -> tuple[Path, ...]:
        """The files the primitive reads (a compile must never overwrite them)."""
        return ()

    def missing_meshes(self) -> tuple[MeshReference, ...]:
        """The meshes it draws whose file is not there (kept as references)."""
        return ()
