"""Link geometry as triangle meshes: from a compiled program's primitives, or
from a URDF's visuals (boxes, cylinders, spheres, STL/OBJ/DAE meshes).

Imports trimesh, so only the commands that draw (export, render) load it.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import trimesh

from .errors import CompileError, InputError, error
from .scene import DEFAULT_SECTIONS, MESH_GREY, PALETTE, LinkGeometry, Visual
from .tree import RobotSpec
from .values import Box, Cone, Cylinder, Mesh, Polyline, Sphere


def _triangles(mesh: trimesh.Trimesh, rgba) -> Visual:
    return Visual(
        np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64), None, tuple(rgba)
    )


def box_mesh(lo, hi) -> trimesh.Trimesh:
    """A box by two corners: its 8 vertices are exactly the corners."""
    lo, hi = np.minimum(lo, hi), np.maximum(lo, hi)
    return trimesh.creation.box(bounds=np.array([lo, hi]))


def cylinder_mesh(base, radius: float, height: float, sections: int) -> trimesh.Trimesh:
    m = trimesh.creation.cylinder(radius=radius, height=abs(height), sections=sections)
    m.apply_translation(np.asarray(base) + (0.0, 0.0, height / 2))
    return m


def cone_mesh(base, radius: float, height: float, sections: int) -> trimesh.Trimesh:
    m = trimesh.creation.cone(radius=radius, height=abs(height), sections=sections)
    if height < 0:  # a half turn about x keeps the mesh closed and outward-facing
        m.apply_transform(trimesh.transformations.rotation_matrix(math.pi, (1, 0, 0)))
    m.apply_translation(base)
    return m


def sphere_mesh(center, radius: float, sections: int) -> trimesh.Trimesh:
    m = trimesh.creation.uv_sphere(radius=radius, count=[sections, max(4, sections // 2)])
    m.apply_translation(center)
    return m


def program_geometry(robot: RobotSpec, sections: int = DEFAULT_SECTIONS) -> list[LinkGeometry]:
    """Each link's primitives in its frame J (drawn in D = J · Trans(-local_point))."""
    cache = MeshCache()
    out = []
    for i, link in enumerate(robot.links):
        rgba = link.rgba or PALETTE[i % len(PALETTE)]
        shift = -np.asarray(link.local_point, float)
        geom = LinkGeometry(link.name)
        for prim in link.primitives:
            if isinstance(prim, Polyline):
                pts = np.asarray(prim.points, float) + shift
                n = len(pts)
                pairs = [(k, k + 1) for k in range(n - 1)] + ([(n - 1, 0)] if prim.closed else [])
                geom.visuals.append(Visual(pts, None, np.array(pairs, np.int64), rgba))
                continue
            if isinstance(prim, Mesh):
                for v in cache.load(prim.path, prim.scale, link.rgba, prim.pos):
                    geom.visuals.append(Visual(v.vertices + shift, v.faces, None, v.rgba))
                continue
            if isinstance(prim, Box):
                m = box_mesh(prim.corner1, prim.corner2)
            elif isinstance(prim, Cylinder):
                m = cylinder_mesh(prim.base, prim.radius, prim.height, sections)
            elif isinstance(prim, Cone):
                m = cone_mesh(prim.base, prim.radius, prim.height, sections)
            elif isinstance(prim, Sphere):
                m = sphere_mesh(prim.center, prim.radius, sections)
            else:
                raise TypeError(f"no mesh for {prim!r}")
            m.apply_translation(shift)
            geom.visuals.append(_triangles(m, rgba))
        out.append(geom)
    return out


class MeshCache:
    """Mesh files loaded once each, split by material, with their colours."""

    def __init__(self) -> None:
        self._cache: dict[Path, list[Visual]] = {}

    def load(self, path: Path, scale=(1.0, 1.0, 1.0), rgba=None, pos=None) -> list[Visual]:
        """The file's parts; an unreadable file is an error (at `pos`, the mesh call)."""
        if path not in self._cache:
            try:
                self._cache[path] = _load_mesh_file(path)
            except InputError as exc:
                if pos is None:
                    raise
                raise CompileError([error(exc.message, pos)]) from exc
        s = np.asarray(scale, float)
        return [
            Visual(v.vertices * s, v.faces, None, tuple(rgba) if rgba is not None else v.rgba)
            for v in self._cache[path]
        ]


def _load_mesh_file(path: Path) -> list[Visual]:
    try:
        loaded = trimesh.load(path)  # merges duplicate vertices: STL files repeat them per face
    except (ValueError, OSError, KeyError, IndexError, TypeError, AttributeError) as exc:
        # trimesh's loaders fail with whatever their parser hit; say what it means
        raise InputError(f"cannot read mesh {path}: not a valid {path.suffix} file") from exc
    if isinstance(loaded, trimesh.Scene):
        meshes = [g for g in loaded.dump(concatenate=False) if isinstance(g, trimesh.Trimesh)]
    elif isinstance(loaded, trimesh.Trimesh):
        meshes = [loaded]
    else:
        meshes = []
    parts = [_triangles(m, _mesh_colour(m)) for m in meshes if len(m.faces)]
    if not parts:
        raise InputError(f"cannot read mesh {path}: it holds no triangles")
    return parts


def _mesh_colour(mesh: trimesh.Trimesh):
    """The colour a mesh file gives (DAE/OBJ materials), else None -> grey."""
    visual = mesh.visual
    material = getattr(visual, "material", None)
    colour = None
    if material is not None:
        factor = getattr(material, "baseColorFactor", None)
        colour = factor if factor is not None else getattr(material, "diffuse", None)
    elif getattr(visual, "kind", None) in ("face", "vertex"):
        colour = visual.main_color
    if colour is None:
        return MESH_GREY
    c = np.asarray(colour, float).ravel()[:4]
    if c.max() > 1.0:
        c = c / 255.0
    if len(c) == 3:
        c = np.append(c, 1.0)
    return tuple(float(x) for x in c)


# -- URDF visuals -------------------------------------------------------------------


def _origin(el) -> np.ndarray:
    m = np.eye(4)
    if el is None:
        return m
    xyz = [float(v) for v in (el.get("xyz") or "0 0 0").split()]
    r, p, y = (float(v) for v in (el.get("rpy") or "0 0 0").split())
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    m[:3, :3] = [  # URDF: Rz(yaw) · Ry(pitch) · Rx(roll)
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    m[:3, 3] = xyz
    return m


def _rgba(text: str | None):
    if not text:
        return None
    vals = [float(v) for v in text.split()]
    return tuple(vals + [1.0] * (4 - len(vals)))[:4]


def resolve_mesh_path(filename: str, base_dir: Path, package_dirs) -> Path | None:
    """A URDF mesh filename as a file: package://, package:/// (seen in
    example-robot-data), file:// or relative to the URDF's folder."""
    if filename.startswith("package://"):
        rest = filename[len("package://") :].lstrip("/")
        for d in package_dirs:
            if (Path(d) / rest).is_file():
                return Path(d) / rest
        return None
    if filename.startswith("file://"):
        p = Path(filename[len("file://") :])
    else:
        p = Path(filename)
        if not p.is_absolute():
            p = base_dir / p
    return p if p.is_file() else None


def urdf_geometry(
    urdf_text: str,
    base_dir: Path,
    package_dirs=(),
    sections: int = DEFAULT_SECTIONS,
    warn=None,
) -> list[LinkGeometry]:
    root = ET.fromstring(urdf_text)
    materials = {}
    for mat in root.findall("material"):
        colour = mat.find("color")
        if colour is not None:
            materials[mat.get("name")] = _rgba(colour.get("rgba"))
    cache = MeshCache()
    out = []
    for link in root.iter("link"):
        geom = LinkGeometry(link.get("name"))
        for visual in link.findall("visual"):
            origin = _origin(visual.find("origin"))
            rgba = None
            mat = visual.find("material")
            if mat is not None:
                colour = mat.find("color")
                rgba = (
                    _rgba(colour.get("rgba"))
                    if colour is not None
                    else materials.get(mat.get("name"))
                )
            shape = visual.find("geometry")
            shape = shape[0] if shape is not None and len(shape) else None
            for v in _urdf_shape(shape, rgba, base_dir, package_dirs, sections, cache, warn):
                verts = v.vertices @ origin[:3, :3].T + origin[:3, 3]
                geom.visuals.append(Visual(verts, v.faces, None, v.rgba))
        out.append(geom)
    return out


def _urdf_shape(shape, rgba, base_dir, package_dirs, sections, cache, warn) -> list[Visual]:
    if shape is None:
        return []
    colour = rgba or MESH_GREY
    tag = shape.tag
    if tag == "box":
        size = np.array([float(v) for v in shape.get("size").split()])
        return [_triangles(box_mesh(-size / 2, size / 2), colour)]
    if tag == "cylinder":
        r, h = float(shape.get("radius")), float(shape.get("length"))
        return [_triangles(cylinder_mesh((0, 0, -h / 2), r, h, sections), colour)]
    if tag == "sphere":
        return [_triangles(sphere_mesh((0, 0, 0), float(shape.get("radius")), sections), colour)]
    if tag == "mesh":
        filename = shape.get("filename", "")
        path = resolve_mesh_path(filename, base_dir, package_dirs)
        if path is None:
            if warn:
                warn(f"mesh not found, left out: {filename}")
            return []
        scale = [float(v) for v in (shape.get("scale") or "1 1 1").split()]
        return cache.load(path, scale, rgba)
    return []
