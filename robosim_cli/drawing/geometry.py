"""Each link's geometry in its own frame J: triangles and line segments with a
colour, from a compiled program's primitives or from a URDF's visuals (boxes,
cylinders, spheres, STL/OBJ/DAE meshes). The primitives make their own meshes;
trimesh loads only when one is made or read.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..errors import CompileError, Note, Pos, error, remember_source
from ..kinematics.transforms import rpy_matrix, transform_points
from ..model.mesh_files import MESH_GREY, MeshCache
from ..model.robot import RobotSpec
from ..primitives import RGBA, Box, Cylinder, Mesh, Placed, Primitive, Sphere
from ..sources.meshes import MissingMesh, find_mesh, missing_warning, noted_warning
from ..sources.packages import file_uri_problem
from ..sources.source import RobotSource

DEFAULT_SECTIONS = 48  # facets around a cylinder, cone or sphere: looks round at print size

PALETTE: tuple[RGBA, ...] = (  # colours for parts that name none, cycled per link
    (0.89, 0.47, 0.16, 1.0),
    (0.25, 0.49, 0.80, 1.0),
    (0.55, 0.70, 0.30, 1.0),
    (0.80, 0.30, 0.35, 1.0),
    (0.55, 0.45, 0.75, 1.0),
    (0.95, 0.75, 0.25, 1.0),
)


@dataclass(frozen=True)
class Visual:
    """Triangles or line segments in the link frame, with one colour."""

    vertices: np.ndarray  # (N, 3) float
    faces: np.ndarray | None  # (M, 3) int for triangles; None for lines
    segments: np.ndarray | None  # (K, 2) int vertex pairs for lines
    rgba: RGBA

    @property
    def is_lines(self) -> bool:
        return self.faces is None


@dataclass
class LinkGeometry:
    name: str
    visuals: list[Visual] = field(default_factory=list)
    missing: list[MissingMesh] = field(default_factory=list)  # left out
    empty: list[tuple[str, Pos]] = field(default_factory=list)  # size 0: drawn as nothing


def link_geometry(
    src: RobotSource, sections: int, warn: Callable[[str], None], collision: bool = False
) -> list[LinkGeometry]:
    """The geometry of every link of a source: a program's primitives, or its URDF's
    visuals (missing mesh files are left out, with one warning that says where
    robosim looked, and recorded in each link's `missing`). `collision`: the
    collision geometry instead."""
    if src.compiled is not None:
        return program_geometry(src.compiled.robot, sections, collision, src, warn)
    return urdf_geometry(src, sections, warn, collision)


def _visuals(
    primitive: Primitive,
    sections: int,
    meshes: MeshCache,
    rgba: RGBA,
    transform: np.ndarray | None = None,
    shift: np.ndarray | None = None,
) -> list[Visual]:
    """The primitive's shapes as visuals: `rgba` unless the shape names its own
    colour; placed by the 4 x 4 `transform`, or moved by `shift`, when given."""
    out = []
    for s in primitive.shapes(sections, meshes):
        v = s.vertices
        if transform is not None:
            v = transform_points(transform, v)
        if shift is not None:
            v = v + shift  # a plain sum keeps every coordinate exact (and -0.0)
        out.append(Visual(v, s.faces, s.segments, s.rgba or rgba))
    return out


def program_geometry(
    robot: RobotSpec,
    sections: int = DEFAULT_SECTIONS,
    collision: bool = False,
    src: RobotSource | None = None,
    warn: Callable[[str], None] | None = None,
) -> list[LinkGeometry]:
    """Each link's primitives in its frame J (drawn in D = J · Trans(-local_point)).
    A primitive's own colour (`(color ...)` around it) wins over the link's, which
    wins over a mesh file's own."""
    meshes = MeshCache()
    out = []
    for i, link in enumerate(robot.links):
        shift = -np.asarray(link.local_point, float)
        geom = LinkGeometry(link.name)
        for prim in link.collisions if collision else link.primitives:
            prim = _referenced(prim, src, geom)
            visuals = _visuals(prim, sections, meshes, PALETTE[i % len(PALETTE)], shift=shift)
            rgba = prim.rgba if prim.rgba is not None else link.rgba
            if rgba is not None:
                visuals = [Visual(v.vertices, v.faces, v.segments, rgba) for v in visuals]
            geom.visuals.extend(visuals)
        out.append(geom)
    missing = [m for g in out for m in g.missing]
    if missing and warn:
        warn(missing_warning(missing))
    return out


def _referenced(prim: Primitive, src: RobotSource | None, geom: LinkGeometry) -> Primitive:
    """The primitive with the file of its mesh kept as a reference: a package:// name
    looked up as a URDF's are (--package-dir, ROS_PACKAGE_PATH); one not found is
    recorded in the link's `missing` and draws nothing."""
    for ref in prim.missing_meshes():
        if ref.path is None and src is not None:
            found = find_mesh(ref.name, src, ref.pos)
            if isinstance(found, Path):
                return _with_file(prim, found)
            geom.missing.append(found)
        else:
            looked = f"looked for at {ref.path}" if ref.path is not None else "not looked up"
            geom.missing.append(MissingMesh(ref.name, looked, ref.pos))
    return prim


def _with_file(prim: Primitive, path: Path) -> Primitive:
    if isinstance(prim, Placed):
        return replace(prim, inner=_with_file(prim.inner, path))
    return replace(prim, path=path, reference="") if isinstance(prim, Mesh) else prim


# -- URDF visuals -------------------------------------------------------------------


class _Numbers:
    """Numbers of a URDF's attributes, each checked: a bad one is an error at its
    element's line."""

    def __init__(self, src: RobotSource, positions: dict[ET.Element, tuple[int, int]]) -> None:
        # a xacro file's expansion is told under its listing (remembered by its reading)
        self.file = src.listing or str(src.urdf_file or src.name)
        self.positions = positions
        if src.urdf_file is not None:
            remember_source(self.file, src.urdf_text)

    def get(
        self,
        el: ET.Element,
        attr: str,
        counts: tuple[int, ...],
        default: str | None = None,
        positive: bool = False,
        nonzero: bool = False,
    ) -> list[float]:
        text = el.get(attr, default)
        problem = None
        values: list[float] = []
        if text is None:
            problem = "is missing"
        else:
            try:
                values = [float(v) for v in text.split()]
            except ValueError:
                problem = f"is {text!r}, not numbers"
            else:
                if len(values) not in counts:
                    want = " or ".join(str(c) for c in counts)
                    problem = f"is {text!r}: {want} number(s) expected"
                elif not all(math.isfinite(v) for v in values):
                    problem = f"is {text!r}: numbers must be finite"
                elif positive and not all(v > 0 for v in values):
                    problem = f"is {text!r}: it must be positive"
                elif nonzero and not all(v != 0 for v in values):
                    problem = f"is {text!r}: it must not be zero"
        if problem is not None:
            message = f"<{el.tag}> attribute '{attr}' {problem}"
            raise CompileError([error(message, self.pos(el))])
        return values

    def size(self, el: ET.Element, attr: str, count: int) -> list[float]:
        """A size: finite numbers, none negative (0 is a shape that draws nothing)."""
        values = self.get(el, attr, (count,))
        if any(v < 0 for v in values):
            self.get(el, attr, (count,), positive=True)  # the error, at the element
        return values

    def pos(self, el: ET.Element) -> Pos:
        """Where the element starts (the file as a whole when that is not known)."""
        line, col = self.positions.get(el, (0, 0))
        return Pos(self.file, line, col)

    def origin(self, el: ET.Element | None) -> np.ndarray:
        m = np.eye(4)
        if el is None:
            return m
        xyz = self.get(el, "xyz", (3,), "0 0 0")
        r, p, y = self.get(el, "rpy", (3,), "0 0 0")
        m[:3, :3] = rpy_matrix(r, p, y)
        m[:3, 3] = xyz
        return m

    def rgba(self, el: ET.Element | None) -> RGBA | None:
        if el is None or not el.get("rgba"):
            return None
        vals = self.get(el, "rgba", (3, 4)) + [1.0]
        return (vals[0], vals[1], vals[2], vals[3])


def urdf_geometry(
    src: RobotSource,
    sections: int = DEFAULT_SECTIONS,
    warn: Callable[[str], None] | None = None,
    collision: bool = False,
) -> list[LinkGeometry]:
    from ..sources.urdf_xml import element_positions

    root, positions = element_positions(src.urdf_text)
    numbers = _Numbers(src, positions)
    materials = {}
    for named in root.findall("material"):
        colour = named.find("color")
        if colour is not None:
            materials[named.get("name")] = numbers.rgba(colour)
    meshes = MeshCache()
    out = []
    for link in root.iter("link"):
        geom = LinkGeometry(link.get("name", ""))
        for visual in link.findall("collision" if collision else "visual"):
            rgba = None
            mat = visual.find("material")
            if mat is not None:
                own = mat.find("color")
                rgba = numbers.rgba(own) if own is not None else materials.get(mat.get("name"))
            shape = visual.find("geometry")
            element = shape[0] if shape is not None and len(shape) else None
            prim = _urdf_primitive(element, src, geom, numbers)
            if prim is None:
                continue
            place = numbers.origin(visual.find("origin"))
            visuals = _visuals(prim, sections, meshes, MESH_GREY, place)
            if rgba is not None:  # the URDF's material wins over the mesh file's
                visuals = [Visual(v.vertices, v.faces, v.segments, rgba) for v in visuals]
            geom.visuals.extend(visuals)
        out.append(geom)
    missing = [m for g in out for m in g.missing]
    if missing and warn:
        warn(missing_warning(missing))
    empty = [e for g in out for e in g.empty]
    if empty and warn:
        warn(empty_warning(empty))
    return out


def empty_warning(empty: Sequence[tuple[str, Pos]]) -> str:
    """The one warning about the shapes of size 0 left out (without its 'warning: '),
    a note at each element where the URDF is a file."""
    n = len(empty)
    message = (
        f"{'1 shape' if n == 1 else f'{n} shapes'} of size 0 left out: "
        f"{'it draws' if n == 1 else 'they draw'} nothing"
    )
    notes = [Note(pos, text) for text, pos in empty if pos.line > 0]
    return noted_warning(message, notes, "elements")


def _urdf_primitive(
    element: ET.Element | None, src: RobotSource, geom: LinkGeometry, numbers: _Numbers
) -> Primitive | None:
    """A URDF <geometry> element as the primitive that draws it, centred as URDF's are
    (the reverse of each primitive's `urdf_geometry`)."""
    if element is None:
        return None
    tag = element.tag
    sizes = {"box": (("size", 3),), "cylinder": (("radius", 1), ("length", 1))}
    sizes["sphere"] = (("radius", 1),)
    if tag in sizes:
        values = [numbers.size(element, attr, count) for attr, count in sizes[tag]]
        if any(v == 0 for vs in values for v in vs):  # URDF readers load it; it draws nothing
            attrs = " ".join(f'{a}="{element.get(a)}"' for a, _ in sizes[tag])
            geom.empty.append((f"<{tag} {attrs}>", numbers.pos(element)))
            return None
    if tag == "box":
        sx, sy, sz = values[0]
        return Box((-sx / 2, -sy / 2, -sz / 2), (sx / 2, sy / 2, sz / 2))
    if tag == "cylinder":
        (r,), (h,) = values
        return Cylinder((0.0, 0.0, -h / 2), r, h)
    if tag == "sphere":
        (r,) = values[0]
        return Sphere((0.0, 0.0, 0.0), r)
    if tag == "mesh":
        filename = element.get("filename", "")
        pos = numbers.pos(element)
        if (problem := file_uri_problem(filename)) is not None:
            raise CompileError([error(problem, pos)])
        found = find_mesh(filename, src, pos)
        if isinstance(found, MissingMesh):
            geom.missing.append(found)
            return None
        # (a negative scale mirrors, as URDF allows)
        scale = numbers.get(element, "scale", (1, 3), "1 1 1", nonzero=True)
        sx, sy, sz = scale * 3 if len(scale) == 1 else scale
        return Mesh(found, (sx, sy, sz), pos=pos)  # a file it cannot read: an error at pos
    return None
