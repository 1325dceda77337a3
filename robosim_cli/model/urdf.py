"""The robot -> URDF text (plus generated mesh files for cones).

The URDF carries no trace of inheritance: every link, joint and visual is
written out in full. Each primitive gives its own URDF geometry (cones, which
URDF lacks, become small STL files); polylines have no URDF form and are kept
for `export` only.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from ..language.record import Record
from ..primitives import Primitive
from .balls import expand_balls
from .closures import URDF_NAMESPACE, urdf_elements
from .joints import JointSpec
from .links import LinkSpec
from .robot import RobotSpec
from .xml_text import num, quoteattr, vec


class UrdfDocument(Record):
    """The URDF text and its generated files (a plain class, language/record.py)."""

    __slots__ = FIELDS = ("text", "files", "polylines")

    def __init__(
        self, text: str, files: dict[Path, bytes] | None = None, polylines: int = 0
    ) -> None:
        self.text = text
        self.files = {} if files is None else files  # generated meshes, by path
        self.polylines = polylines  # polylines left out (URDF has no line geometry)


SAFE_NAME = r"[^A-Za-z0-9_.-]+"  # compiled when first used (re caches it)
MAX_STEM = 64  # characters of a link name kept in a generated file name


def file_stem(name: str) -> str:
    """A link name as part of a file name: letters, digits, _ . - only, no leading dot
    (so never '..'), bounded in length."""
    stem = re.sub(SAFE_NAME, "_", name).lstrip(".")[:MAX_STEM]
    return stem or "link"


class _LinkFiles:
    """The `UrdfFiles` of one link: generated meshes go to `mesh_folder`, beside the
    URDF in `out_dir`; mesh paths are written relative to `out_dir` (absolute when
    the URDF has no folder of its own: on stdout)."""

    def __init__(
        self, doc: UrdfDocument, out_dir: Path, folder: str, link: str, absolute: bool
    ) -> None:
        self.doc, self.out_dir, self.folder, self.link = doc, out_dir, folder, link
        self.absolute = absolute
        self.used = False  # a file named: the link's text is its own

    def generated(self, stem: str, data: bytes) -> str:
        self.used = True
        base = f"{self.folder}/{file_stem(self.link)}_{stem}"
        rel, k = f"{base}.stl", 1
        while self.doc.files.get(self.out_dir / rel, data) != data:  # two names, one stem
            rel, k = f"{base}_{k}.stl", k + 1
        self.doc.files[self.out_dir / rel] = data
        return (self.out_dir.resolve() / rel).as_posix() if self.absolute else rel

    def mesh_path(self, path: Path) -> str:
        self.used = True
        if self.absolute:
            return Path(path).resolve().as_posix()
        return Path(os.path.relpath(path, self.out_dir.resolve())).as_posix()


def to_urdf(
    robot: RobotSpec, out_dir: Path, mesh_folder: str | None = None, absolute: bool = False
) -> UrdfDocument:
    """URDF for `robot`; mesh paths are written relative to `out_dir`, or absolute."""
    doc = UrdfDocument("")
    folder = mesh_folder or f"{file_stem(robot.name)}_meshes"
    # XML has no control characters
    name = "".join(c if c.isprintable() else "_" for c in robot.urdf_name or robot.name)
    driven = [j.name for j in robot.joints if j.driven]
    taken = {*(lk.name for lk in robot.links), *(j.name for j in robot.joints)}
    joints, ball_links, balls = expand_balls(robot.joints, taken)  # URDF has no ball joint
    extension = urdf_elements(robot.closures, driven) + balls
    xmlns = f" xmlns:robosim={quoteattr(URDF_NAMESPACE)}" if extension else ""
    lines = ['<?xml version="1.0"?>', f"<robot name={quoteattr(name)}{xmlns}>"]
    bodies: dict[tuple, tuple[list[str], int]] = {}
    for link in robot.links:
        files = _LinkFiles(doc, out_dir, folder, link.name, absolute)
        lines.extend(_link(link, files, doc, bodies))
    lines += [f"  <link name={quoteattr(n)}/>" for n in ball_links]  # massless
    for joint in joints:
        lines.extend(_joint(joint))
    lines.extend(extension)
    lines.append("</robot>")
    doc.text = "\n".join(lines) + "\n"
    return doc


def _link(
    link: LinkSpec, files: _LinkFiles, doc: UrdfDocument, bodies: dict[tuple, tuple[list[str], int]]
) -> list[str]:
    # A link made again from another (model/replay.py) holds the same inertial and
    # primitives: the same body, unless it names the link (a material, a file).
    key = (id(link.inertial), id(link.primitives), id(link.collisions), link.local_point)
    kept = bodies.get(key)
    if kept is not None:
        body, polylines = kept
        doc.polylines += polylines
    else:
        before = doc.polylines
        body = _body(link, files, doc)
        if not files.used and link.rgba is None and all(p.rgba is None for p in link.primitives):
            bodies[key] = (body, doc.polylines - before)  # the link holds what the key names
    if not body:
        return [f"  <link name={quoteattr(link.name)}/>"]
    return [f"  <link name={quoteattr(link.name)}>", *body, "  </link>"]


def _body(link: LinkSpec, files: _LinkFiles, doc: UrdfDocument) -> list[str]:
    """The lines inside a <link>: its inertial, visuals and collisions."""
    body: list[str] = _inertial(link)
    materials = _Materials(link)
    for prim in link.primitives:
        if prim.lines_only:
            doc.polylines += 1
            continue
        body += _shape("visual", prim, link, files, materials.of(prim))
    for prim in link.collisions:
        body += _shape("collision", prim, link, files, None)
    return body


class _Materials:
    """A link's <material> elements: its `color` slot's (LINK_color) and, for a visual
    of its own colour (`(color ...)` around it), LINK_color_2, _3, ... one a colour."""

    def __init__(self, link: LinkSpec) -> None:
        self.link = link.name
        self.names: dict[tuple[float, ...], str] = {}
        if link.rgba is not None:
            self.names[tuple(link.rgba)] = f"{link.name}_color"
        self.default = link.rgba

    def of(self, prim: Primitive) -> str | None:
        rgba = prim.rgba if prim.rgba is not None else self.default
        if rgba is None:
            return None
        name = self.names.setdefault(tuple(rgba), f"{self.link}_color_{len(self.names) + 1}")
        return f'      <material name={quoteattr(name)}><color rgba="{vec(rgba)}"/></material>'


def _shape(
    tag: str, prim: Primitive, link: LinkSpec, files: _LinkFiles, material: str | None
) -> list[str]:
    """A <visual> or <collision>: the primitive drawn in D, placed in J."""
    origin = prim.urdf_origin(files)
    if origin is None:
        return []
    center, rpy, element = origin
    lp = link.local_point
    xyz = (center[0] - lp[0], center[1] - lp[1], center[2] - lp[2])
    named = f" name={quoteattr(prim.label)}" if prim.label is not None else ""
    return [
        f"    <{tag}{named}>",
        f'      <origin xyz="{vec(xyz)}" rpy="{vec(rpy)}"/>',
        f"      <geometry>{element}</geometry>",
        *([material] if material else []),
        f"    </{tag}>",
    ]


def _inertial(link: LinkSpec) -> list[str]:
    m = link.inertial
    if m is None:
        return []
    i = m.inertia.tolist()
    return [
        "    <inertial>",
        f'      <origin xyz="{vec(m.com)}" rpy="0 0 0"/>',
        f'      <mass value="{num(m.mass)}"/>',
        f'      <inertia ixx="{num(i[0][0])}" ixy="{num(i[0][1])}" ixz="{num(i[0][2])}" '
        f'iyy="{num(i[1][1])}" iyz="{num(i[1][2])}" izz="{num(i[2][2])}"/>',
        "    </inertial>",
    ]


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
    if j.type not in ("fixed", "floating"):  # a floating joint has no axis and no limits
        out.append(f'    <axis xyz="{vec(j.axis)}"/>')
        limit = f'effort="{num(j.effort)}" velocity="{num(j.velocity)}"'
        if j.type in ("revolute", "prismatic"):
            limit = f'lower="{num(j.lower)}" upper="{num(j.upper)}" ' + limit
        if j.limit:
            out.append(f"    <limit {limit}/>")
    if j.damping is not None or j.friction is not None:
        pairs = (("damping", j.damping), ("friction", j.friction))
        kept = [f'{k}="{num(v)}"' for k, v in pairs if v is not None]
        out.append(f"    <dynamics {' '.join(kept)}/>")
    out.append("  </joint>")
    return out
