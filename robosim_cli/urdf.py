"""Stage 5: the kinematic tree -> URDF text (plus generated mesh files for cones).

The URDF carries no trace of inheritance: every link, joint and visual is
written out in full. Boxes, cylinders and spheres become URDF primitives;
cones (which URDF lacks) become small STL files; polylines have no URDF form
and are kept for `export` only.
"""

from __future__ import annotations

import math
import os
import struct
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

from .tree import JointSpec, LinkSpec, RobotSpec
from .values import Box, Cone, Cylinder, Mesh, Point, Polyline, Sphere

CONE_SECTIONS = 48


@dataclass
class UrdfDocument:
    text: str
    files: dict[Path, bytes] = field(default_factory=dict)  # generated meshes, by path
    polylines: int = 0  # polylines left out (URDF has no line geometry)


def num(x: float) -> str:
    """A float in 15 significant digits (hides 0.1 - 0.09 noise), no '-0'."""
    if x == 0 or abs(x) < 1e-15:
        return "0"
    return format(float(x), ".15g")


def vec(v) -> str:
    return " ".join(num(c) for c in v)


def to_urdf(robot: RobotSpec, out_dir: Path, mesh_folder: str | None = None) -> UrdfDocument:
    """URDF for `robot`; mesh paths are written relative to `out_dir`."""
    doc = UrdfDocument("")
    mesh_folder = mesh_folder or f"{robot.name}_meshes"
    lines = ['<?xml version="1.0"?>', f"<robot name={quoteattr(robot.name)}>"]
    for link in robot.links:
        lines.extend(_link(link, out_dir, mesh_folder, doc))
    for joint in robot.joints:
        lines.extend(_joint(joint))
    lines.append("</robot>")
    doc.text = "\n".join(lines) + "\n"
    return doc


def _link(link: LinkSpec, out_dir: Path, mesh_folder: str, doc: UrdfDocument) -> list[str]:
    body: list[str] = _inertial(link)
    material = None
    if link.rgba is not None:
        material = (
            f"      <material name={quoteattr(link.name + '_color')}>"
            f'<color rgba="{vec(link.rgba)}"/></material>'
        )
    for i, prim in enumerate(link.primitives):
        if isinstance(prim, Polyline):
            doc.polylines += 1
            continue
        body += _shape("visual", prim, link, f"{i}", out_dir, mesh_folder, doc, material)
    for i, prim in enumerate(link.collisions):
        body += _shape("collision", prim, link, f"c{i}", out_dir, mesh_folder, doc, None)
    if not body:
        return [f"  <link name={quoteattr(link.name)}/>"]
    return [f"  <link name={quoteattr(link.name)}>", *body, "  </link>"]


def _shape(tag, prim, link, key, out_dir, mesh_folder, doc, material) -> list[str]:
    """A <visual> or <collision>: the primitive drawn in D, placed in J."""
    center, geometry = _geometry(prim, link, key, out_dir, mesh_folder, doc)
    lp = link.local_point
    xyz = (center[0] - lp[0], center[1] - lp[1], center[2] - lp[2])
    return [
        f"    <{tag}>",
        f'      <origin xyz="{vec(xyz)}" rpy="0 0 0"/>',
        f"      <geometry>{geometry}</geometry>",
        *([material] if material else []),
        f"    </{tag}>",
    ]


def _inertial(link: LinkSpec) -> list[str]:
    m = link.inertial
    if m is None:
        return []
    i = m.inertia
    return [
        "    <inertial>",
        f'      <origin xyz="{vec(m.com)}" rpy="0 0 0"/>',
        f'      <mass value="{num(m.mass)}"/>',
        f'      <inertia ixx="{num(i[0, 0])}" ixy="{num(i[0, 1])}" ixz="{num(i[0, 2])}" '
        f'iyy="{num(i[1, 1])}" iyz="{num(i[1, 2])}" izz="{num(i[2, 2])}"/>',
        "    </inertial>",
    ]


def _geometry(prim, link: LinkSpec, i: str, out_dir: Path, mesh_folder: str, doc: UrdfDocument):
    if isinstance(prim, Box):
        a, b = prim.corner1, prim.corner2
        center = tuple((x + y) / 2 for x, y in zip(a, b))
        size = tuple(abs(y - x) for x, y in zip(a, b))
        return center, f'<box size="{vec(size)}"/>'
    if isinstance(prim, Cylinder):
        c = prim.base
        center = (c[0], c[1], c[2] + prim.height / 2)
        return center, (f'<cylinder radius="{num(prim.radius)}" length="{num(abs(prim.height))}"/>')
    if isinstance(prim, Sphere):
        return prim.center, f'<sphere radius="{num(prim.radius)}"/>'
    if isinstance(prim, Cone):
        rel = f"{mesh_folder}/{link.name}_cone_r{num(prim.radius)}_h{num(prim.height)}.stl"
        doc.files[out_dir / rel] = cone_stl(prim.radius, prim.height)
        return prim.base, f"<mesh filename={quoteattr(rel)}/>"
    if isinstance(prim, Mesh):
        rel = os.path.relpath(prim.path, out_dir.resolve())
        scale = "" if prim.scale == (1.0, 1.0, 1.0) else f' scale="{vec(prim.scale)}"'
        return (0.0, 0.0, 0.0), f"<mesh filename={quoteattr(Path(rel).as_posix())}{scale}/>"
    raise TypeError(f"no URDF geometry for {prim!r}")


def _joint(j: JointSpec) -> list[str]:
    out = [
        f"  <joint name={quoteattr(j.name)} type={quoteattr(j.type)}>",
        f"    <parent link={quoteattr(j.parent)}/>",
        f"    <child link={quoteattr(j.child)}/>",
        f'    <origin xyz="{vec(j.xyz)}" rpy="{vec(j.rpy)}"/>',
    ]
    if j.mimic is not None:
        other, factor, offset = j.mimic
        attrs = f'multiplier="{num(factor)}" offset="{num(offset)}"'
        out.append(f"    <mimic joint={quoteattr(other)} {attrs}/>")
    if j.type != "fixed":
        out.append(f'    <axis xyz="{vec(j.axis)}"/>')
        limit = f'effort="{num(j.effort)}" velocity="{num(j.velocity)}"'
        if j.type in ("revolute", "prismatic"):
            limit = f'lower="{num(j.lower)}" upper="{num(j.upper)}" ' + limit
        out.append(f"    <limit {limit}/>")
    out.append("  </joint>")
    return out


def cone_stl(radius: float, height: float, sections: int = CONE_SECTIONS) -> bytes:
    """A closed cone (base disc on z = 0, apex at z = height) as binary STL."""
    ring = [
        (
            radius * math.cos(2 * math.pi * k / sections),
            radius * math.sin(2 * math.pi * k / sections),
            0.0,
        )
        for k in range(sections)
    ]
    apex, centre = (0.0, 0.0, height), (0.0, 0.0, 0.0)
    tris: list[tuple[Point, Point, Point]] = []
    for k in range(sections):
        a, b = ring[k], ring[(k + 1) % sections]
        side, base = (a, b, apex), (centre, b, a)
        if height < 0:  # keep normals outward when the cone points down
            side, base = (b, a, apex), (centre, a, b)
        tris += [side, base]
    out = [b"robosim cone".ljust(80, b" "), struct.pack("<I", len(tris))]
    for p, q, r in tris:
        u = [q[i] - p[i] for i in range(3)]
        v = [r[i] - p[i] for i in range(3)]
        n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
        length = math.sqrt(sum(c * c for c in n)) or 1.0
        out.append(struct.pack("<12fH", *(c / length for c in n), *p, *q, *r, 0))
    return b"".join(out)
