"""Each link's geometry in its own frame J: triangles and line segments with a
colour, from a compiled program's primitives or from a URDF's visuals (boxes,
cylinders, spheres, STL/OBJ/DAE meshes). The primitives make their own meshes;
trimesh loads only when one is made or read.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..kinematics.sources import RobotSource, package_file, package_search_text
from ..kinematics.transforms import rpy_matrix, transform_points
from ..model.mesh_files import MESH_GREY, MeshCache
from ..model.robot import RobotSpec
from ..primitives import RGBA, Box, Cylinder, Mesh, Primitive, Sphere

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


@dataclass(frozen=True)
class MissingMesh:
    """A URDF visual's mesh file that was not found, and where robosim looked."""

    filename: str
    looked: str


@dataclass
class LinkGeometry:
    name: str
    visuals: list[Visual] = field(default_factory=list)
    missing: list[MissingMesh] = field(default_factory=list)  # left out


def mesh_inputs(src: RobotSource) -> list[Path]:
    """Every mesh file drawing the source reads, found without reading them (an
    output must not overwrite one)."""
    if src.compiled is not None:
        return [
            Path(p.path)
            for link in src.compiled.robot.links
            for p in link.primitives
            if isinstance(p, Mesh)
        ]
    from ..kinematics.urdf_xml import urdf_root

    found = []
    for link in urdf_root(src.urdf_text).iter("link"):
        for mesh in link.findall("visual/geometry/mesh"):
            path = resolve_mesh_path(mesh.get("filename", ""), src)
            if path is not None:
                found.append(path)
    return found


def link_geometry(
    src: RobotSource, sections: int, warn: Callable[[str], None]
) -> list[LinkGeometry]:
    """The geometry of every link of a source: a program's primitives, or its URDF's
    visuals (missing mesh files are left out, with one warning that says where
    robosim looked, and recorded in each link's `missing`)."""
    if src.compiled is not None:
        return program_geometry(src.compiled.robot, sections)
    return urdf_geometry(src, sections, warn)


def _visuals(
    primitive: Primitive,
    sections: int,
    meshes: MeshCache,
    rgba: RGBA,
    transform: np.ndarray | None = None,
) -> list[Visual]:
    """The primitive's shapes as visuals: `rgba` unless the shape names its own
    colour; placed by the 4 x 4 `transform` when given."""
    out = []
    for s in primitive.shapes(sections, meshes):
        v = s.vertices if transform is None else transform_points(transform, s.vertices)
        out.append(Visual(v, s.faces, s.segments, s.rgba or rgba))
    return out


def program_geometry(robot: RobotSpec, sections: int = DEFAULT_SECTIONS) -> list[LinkGeometry]:
    """Each link's primitives in its frame J (drawn in D = J · Trans(-local_point)).
    The link's colour wins over a mesh file's own."""
    meshes = MeshCache()
    out = []
    for i, link in enumerate(robot.links):
        place = np.eye(4)
        place[:3, 3] = -np.asarray(link.local_point, float)
        geom = LinkGeometry(link.name)
        for prim in link.primitives:
            visuals = _visuals(prim, sections, meshes, PALETTE[i % len(PALETTE)], place)
            if link.rgba is not None:
                visuals = [Visual(v.vertices, v.faces, v.segments, link.rgba) for v in visuals]
            geom.visuals.extend(visuals)
        out.append(geom)
    return out


# -- URDF visuals -------------------------------------------------------------------


def _origin(el: ET.Element | None) -> np.ndarray:
    m = np.eye(4)
    if el is None:
        return m
    xyz = [float(v) for v in (el.get("xyz") or "0 0 0").split()]
    r, p, y = (float(v) for v in (el.get("rpy") or "0 0 0").split())
    m[:3, :3] = rpy_matrix(r, p, y)
    m[:3, 3] = xyz
    return m


def _rgba(text: str | None) -> RGBA | None:
    if not text:
        return None
    vals = [float(v) for v in text.split()] + [1.0] * 4
    return (vals[0], vals[1], vals[2], vals[3])


def resolve_mesh_path(filename: str, src: RobotSource) -> Path | None:
    """A URDF mesh filename as a file: package:// (also package:/// as seen in
    example-robot-data; see `package_file` for where it looks), file:// or
    relative to the URDF's folder."""
    if filename.startswith("package://"):
        return package_file(filename, src)
    if filename.startswith("file://"):
        p = Path(filename[len("file://") :])
    else:
        p = Path(filename)
        if not p.is_absolute():
            p = src.base_dir / p
    return p if p.is_file() else None


def where_looked(filename: str, src: RobotSource) -> str:
    if filename.startswith("package://"):
        return f"package:// names looked for in {package_search_text(src)}"
    if filename.startswith("file://") or Path(filename).is_absolute():
        return "an absolute path"
    return f"relative names looked for in {src.base_dir}"


def urdf_geometry(
    src: RobotSource,
    sections: int = DEFAULT_SECTIONS,
    warn: Callable[[str], None] | None = None,
) -> list[LinkGeometry]:
    from ..kinematics.urdf_xml import urdf_root

    root = urdf_root(src.urdf_text)
    materials = {}
    for named in root.findall("material"):
        colour = named.find("color")
        if colour is not None:
            materials[named.get("name")] = _rgba(colour.get("rgba"))
    meshes = MeshCache()
    out = []
    for link in root.iter("link"):
        geom = LinkGeometry(link.get("name", ""))
        for visual in link.findall("visual"):
            rgba = None
            mat = visual.find("material")
            if mat is not None:
                own = mat.find("color")
                rgba = _rgba(own.get("rgba")) if own is not None else materials.get(mat.get("name"))
            shape = visual.find("geometry")
            element = shape[0] if shape is not None and len(shape) else None
            prim = _urdf_primitive(element, src, geom)
            if prim is None:
                continue
            visuals = _visuals(prim, sections, meshes, MESH_GREY, _origin(visual.find("origin")))
            if rgba is not None:  # the URDF's material wins over the mesh file's
                visuals = [Visual(v.vertices, v.faces, v.segments, rgba) for v in visuals]
            geom.visuals.extend(visuals)
        out.append(geom)
    missing = [m for g in out for m in g.missing]
    if missing and warn:
        warn(missing_text(missing) + "; left out")
    return out


def missing_text(missing: Sequence[MissingMesh], shown: int = 3) -> str:
    """'2 meshes not found (1 file: a.stl); package:// names looked for in ...'."""
    names = list(dict.fromkeys(m.filename for m in missing))
    listed = ", ".join(names[:shown])
    if len(names) > shown:
        listed += f", ... ({len(names) - shown} more)"
    where = "; ".join(dict.fromkeys(m.looked for m in missing))
    meshes = "1 mesh" if len(missing) == 1 else f"{len(missing)} meshes"
    files = "1 file" if len(names) == 1 else f"{len(names)} files"
    return f"{meshes} not found ({files}: {listed}); {where}"


def _urdf_primitive(
    element: ET.Element | None, src: RobotSource, geom: LinkGeometry
) -> Primitive | None:
    """A URDF <geometry> element as the primitive that draws it, centred as URDF's are."""
    if element is None:
        return None
    tag = element.tag
    if tag == "box":
        sx, sy, sz = (float(v) for v in element.get("size", "0 0 0").split())
        return Box((-sx / 2, -sy / 2, -sz / 2), (sx / 2, sy / 2, sz / 2))
    if tag == "cylinder":
        r, h = float(element.get("radius", 0)), float(element.get("length", 0))
        return Cylinder((0.0, 0.0, -h / 2), r, h)
    if tag == "sphere":
        return Sphere((0.0, 0.0, 0.0), float(element.get("radius", 0)))
    if tag == "mesh":
        filename = element.get("filename", "")
        path = resolve_mesh_path(filename, src)
        if path is None:
            geom.missing.append(MissingMesh(filename, where_looked(filename, src)))
            return None
        scale = [float(v) for v in (element.get("scale") or "1").split()]
        sx, sy, sz = scale * 3 if len(scale) == 1 else scale
        return Mesh(path, (sx, sy, sz))
    return None
