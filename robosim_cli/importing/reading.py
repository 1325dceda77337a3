"""A URDF's links and joints as the importer needs them, every element located."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import (
    CompileError,
    Diagnostic,
    Diagnostics,
    Note,
    Pos,
    error,
    escaped,
    has_control,
    warning,
)
from ..sources.meshes import URI_SCHEME, MissingMesh, find_mesh, missing_text
from ..sources.packages import file_uri_problem
from ..sources.source import RobotSource
from ..sources.urdf_closures import Closures
from ..sources.urdf_model import NO_LINK
from ..sources.urdf_xml import element_positions
from .closures import read_loops
from .left_out import SIZE_ATTRIBUTES, empty_shape, left_out_warnings

Vec = tuple[float, float, float]
ZERO: Vec = (0.0, 0.0, 0.0)
SUPPORTED_JOINTS = ("revolute", "continuous", "prismatic", "fixed", "planar", "floating")
BLACK = (0.0, 0.0, 0.0, 1.0)  # urdfdom's colour of a material without <color>


@dataclass(frozen=True)
class Geometry:
    kind: str  # box, cylinder, sphere, mesh
    size: tuple[float, ...] = ()  # box: (x y z); cylinder: (radius, length); sphere: (radius,)
    path: Path | None = None  # mesh file (where it would be, when not found)
    scale: Vec = (1.0, 1.0, 1.0)
    reference: str = ""  # a mesh not found: its name as the URDF writes it


@dataclass(frozen=True)
class Shape:
    xyz: Vec
    rpy: Vec
    geometry: Geometry
    rgba: tuple[float, ...] | None = None
    pos: Pos | None = field(default=None, compare=False)
    name: str | None = None  # the <visual> or <collision> name


@dataclass(frozen=True)
class Inertial:
    mass: float
    com: Vec
    inertia: tuple[float, ...]  # ixx ixy ixz iyy iyz izz in the link frame


@dataclass
class Link:
    name: str
    pos: Pos
    visuals: list[Shape] = field(default_factory=list)
    collisions: list[Shape] = field(default_factory=list)
    inertial: Inertial | None = None
    inertial_pos: Pos | None = None


@dataclass
class Joint:
    name: str
    type: str
    parent: str
    child: str
    pos: Pos
    xyz: Vec = ZERO
    rpy: Vec = ZERO
    axis: Vec = (1.0, 0.0, 0.0)
    limit: dict[str, float] | None = None  # lower upper velocity effort, as written
    mimic: tuple[str, float, float] | None = None
    mimic_pos: Pos | None = None  # its <mimic>
    damping: float | None = None
    friction: float | None = None


@dataclass
class UrdfRobot:
    name: str
    root: str
    links: dict[str, Link]
    joints: dict[str, Joint]  # by child link
    children: dict[str, list[str]]  # link -> child links, in the file's joint order
    warnings: list[Diagnostic]
    loops: Closures = field(default_factory=Closures)  # robosim's closures and driven marks


class _Reader:
    def __init__(self, src: RobotSource) -> None:
        self.src = src
        self.file = src.listing or (str(src.path) if src.path is not None else src.name)
        self.diags = Diagnostics()
        self.root, self.positions = element_positions(src.urdf_text)
        # a material without <color> (a texture only) is urdfdom's default, 0 0 0 1
        self.materials: dict[str, tuple[float, ...]] = {}
        self.textures: list[ET.Element] = []  # <texture> elements: left out, said once
        self.missing: list[MissingMesh] = []  # meshes not found: kept as references

    def pos(self, el: ET.Element) -> Pos:
        line, col = self.positions.get(el, (0, 0))
        return Pos(self.file, line, col) if line else Pos.of_file(self.file)

    def bad(self, message: str, el: ET.Element) -> None:
        self.diags.add(error(message, self.pos(el)))

    def numbers(self, el: ET.Element, attr: str, n: int, default: tuple[float, ...]):
        text = el.get(attr)
        if text is None:
            return default
        try:
            values = tuple(float(x) for x in text.split())
        except ValueError:
            values = ()
        if len(values) != n or not all(math.isfinite(v) for v in values):
            self.bad(f"<{el.tag}> {attr}={text!r} is not {n} finite number(s)", el)
            return default
        return values

    def number(self, el: ET.Element, attr: str, default: float | None) -> float | None:
        got = self.numbers(el, attr, 1, () if default is None else (default,))
        return got[0] if got else None

    def origin(self, parent: ET.Element) -> tuple[Vec, Vec]:
        o = parent.find("origin")
        if o is None:
            return ZERO, ZERO
        xyz = self.numbers(o, "xyz", 3, ZERO)
        rpy = self.numbers(o, "rpy", 3, ZERO)
        return (xyz[0], xyz[1], xyz[2]), (rpy[0], rpy[1], rpy[2])

    # -- links -----------------------------------------------------------------------

    def colour(self, m: ET.Element | None) -> tuple[float, ...] | None:
        """A material's colour as urdfdom resolves it: a named material the robot
        defines (at the top, or inline in an earlier link) wins over an inline colour;
        an inline one of a new name is defined by it for the links after."""
        if m is None:
            return None
        name = m.get("name", "")
        if name in self.materials:
            return self.materials[name]
        if (texture := m.find("texture")) is not None:
            self.textures.append(texture)
        c = m.find("color")
        if c is not None:
            rgba = self.numbers(c, "rgba", 4, ())
            if any(not 0 <= x <= 1 for x in rgba):  # the language reads 2 as 2/255
                self.diags.add(
                    warning(
                        f"<color> rgba={c.get('rgba')!r} is outside 0 .. 1 (the language "
                        "would read a whole number above 1 as 0 .. 255): clamped to 0 .. 1",
                        self.pos(c),
                    )
                )
                rgba = tuple(min(1.0, max(0.0, x)) for x in rgba)
            if name:
                self.materials[name] = rgba or BLACK
            return rgba or BLACK
        if texture is not None:
            self.materials[name] = BLACK
            return BLACK
        return None  # a name nothing defines: no material (Pinocchio's default colour)

    def geometry(self, g: ET.Element | None, owner: ET.Element) -> Geometry | None:
        if g is None or len(g) == 0:
            self.bad(f"<{owner.tag}> has no <geometry>", owner)
            return None
        shape = g[0]
        if (attrs := SIZE_ATTRIBUTES.get(shape.tag)) is not None:  # box, cylinder, sphere
            errors = len(self.diags.items)
            size = self.numbers(shape, "size", 3, (0.0,) * 3) if shape.tag == "box" else None
            size = size or tuple(self.number(shape, a, 0.0) or 0.0 for a in attrs)
            if len(self.diags.items) == errors and (d := empty_shape(shape, size, self.pos(shape))):
                self.diags.add(d)  # a size of 0: URDF readers load it; it draws nothing
                return None
            return Geometry(shape.tag, tuple(size))
        if shape.tag == "mesh":
            name = shape.get("filename", "")
            missing = len(self.missing)
            path = self.mesh_path(name, shape)
            s = self.numbers(shape, "scale", 3, (1.0, 1.0, 1.0))
            reference = name if len(self.missing) > missing else ""
            return Geometry("mesh", (), path, (s[0], s[1], s[2]), reference)
        self.bad(f"geometry <{shape.tag}> cannot be imported (box, cylinder, sphere, mesh)", shape)
        return None

    def mesh_path(self, name: str, el: ET.Element) -> Path | None:
        if has_control(name):
            self.bad(f"mesh file name '{escaped(name)}' holds a control character", el)
            return None
        if (problem := file_uri_problem(name)) is not None:  # as the drawing commands say
            self.bad(problem, el)
            return None
        try:
            return self._mesh_path(name, el)
        except (OSError, ValueError) as exc:  # a name too long, a NUL byte
            shown = name if len(name) <= 80 else f"{name[:60]}... ({len(name)} characters)"
            why = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
            self.bad(f"mesh file name {shown!r} cannot be used: {why}", el)
            return None

    def _mesh_path(self, name: str, el: ET.Element) -> Path | None:
        """The mesh file; one not found is kept as a reference (recorded in
        `missing`, said once): where it would be, None for a package:// name."""
        found = find_mesh(name, self.src, self.pos(el))
        if isinstance(found, Path):
            return found
        # where a file not found would be; None for a package://, file:// or other URI
        where = None if URI_SCHEME.match(name) else self.src.base_dir / name
        if found.kind == "not a file" and where is not None:
            where.stat()  # a name the file system refuses raises OSError: said by mesh_path
        if found.kind not in ("not found", "unsupported"):  # a folder, no name
            self.bad(f"{found.note}: it cannot be imported", el)
            return None
        self.missing.append(found)
        return where

    def shape(self, el: ET.Element, with_colour: bool) -> Shape | None:
        xyz, rpy = self.origin(el)
        geometry = self.geometry(el.find("geometry"), el)
        if geometry is None:
            return None
        rgba = self.colour(el.find("material")) if with_colour else None
        return Shape(xyz, rpy, geometry, rgba, self.pos(el), el.get("name") or None)

    def inertial(self, el: ET.Element) -> Inertial:
        from ..kinematics.transforms import rpy_matrix

        xyz, rpy = self.origin(el)
        m = el.find("mass")
        if m is None:
            self.bad("<inertial> has no <mass>: urdfdom refuses it", el)
        mass = self.number(m, "value", 0.0) if m is not None else 0.0
        i = el.find("inertia")
        names = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        values = [self.number(i, k, 0.0) or 0.0 for k in names] if i is not None else [0.0] * 6
        if any(rpy):  # the tensor turned into the link frame: R I R^T
            import numpy as np

            ixx, ixy, ixz, iyy, iyz, izz = values
            tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
            r = rpy_matrix(*rpy)
            t = r @ tensor @ r.T
            values = [float(t[0, 0]), float(t[0, 1]), float(t[0, 2])]
            values += [float(t[1, 1]), float(t[1, 2]), float(t[2, 2])]
        return Inertial(mass or 0.0, xyz, tuple(values))

    def named(self, el: ET.Element, what: str) -> str:
        """The element's name; a missing, empty or unwritable one is an error."""
        name = el.get("name", "")
        if not name:
            self.bad(f"a <{what}> without a name: urdfdom refuses it", el)
        elif has_control(name):
            self.bad(
                f"{what} name '{escaped(name)}' holds a control character, which no "
                "program name can",
                el,
            )
        return name

    def link(self, el: ET.Element) -> Link:
        link = Link(self.named(el, "link"), self.pos(el))
        for v in el.findall("visual"):
            if (s := self.shape(v, True)) is not None:
                link.visuals.append(s)
        for c in el.findall("collision"):
            if (s := self.shape(c, False)) is not None:
                link.collisions.append(s)
        i = el.find("inertial")
        if i is not None:
            link.inertial = self.inertial(i)
            link.inertial_pos = self.pos(i)
        return link

    # -- joints ----------------------------------------------------------------------

    def joint(self, el: ET.Element) -> Joint | None:
        name, jtype = self.named(el, "joint"), el.get("type", "")
        if jtype not in SUPPORTED_JOINTS:
            what = f"a {jtype} joint" if jtype else "a joint without a type"
            self.bad(
                f"joint {name!r} is {what}, which the language cannot express "
                f"(it has {', '.join(SUPPORTED_JOINTS)} joints)",
                el,
            )
            return None
        parent, child = el.find("parent"), el.find("child")
        if parent is None or child is None or not parent.get("link") or not child.get("link"):
            self.bad(f"joint {name!r} needs <parent link=...> and <child link=...>", el)
            return None
        xyz, rpy = self.origin(el)
        j = Joint(
            name, jtype, parent.get("link", ""), child.get("link", ""), self.pos(el), xyz, rpy
        )
        a = el.find("axis")
        if a is not None:
            axis = self.numbers(a, "xyz", 3, (1.0, 0.0, 0.0))
            j.axis = (axis[0], axis[1], axis[2])
        lim = el.find("limit")
        if lim is None and jtype in ("revolute", "prismatic"):
            self.bad(
                f"{jtype} joint {name!r} has no <limit>: urdfdom refuses it (a {jtype} "
                'joint needs lower, upper, effort and velocity, e.g. <limit lower="-1" '
                'upper="1" effort="10" velocity="1"/>)',
                el,
            )
        if lim is not None and jtype != "fixed":
            j.limit = {}
            for k in ("lower", "upper", "velocity", "effort"):
                value = self.number(lim, k, None)
                if value is not None:
                    j.limit[k] = value
            self.reversed_limits(j, lim)
        mim = el.find("mimic")
        if mim is not None:
            j.mimic = (
                mim.get("joint", ""),
                self.number(mim, "multiplier", 1.0) or 0.0,
                self.number(mim, "offset", 0.0) or 0.0,
            )
            j.mimic_pos = self.pos(mim)
        dyn = el.find("dynamics")
        if dyn is not None:
            j.damping = self.number(dyn, "damping", None)
            j.friction = self.number(dyn, "friction", None)
        return j

    def reversed_limits(self, j: Joint, lim: ET.Element) -> None:
        """lower > upper, which Pinocchio loads: imported as written (no value lies
        within them), with a warning at the <limit> in the file's own units."""
        limit = j.limit or {}
        if j.type in ("revolute", "prismatic") and limit.get("lower", 0) > limit.get("upper", 0):
            unit = "rad" if j.type == "revolute" else "m"
            lower, upper = lim.get("lower", "0"), lim.get("upper", "0")
            message = (
                f"joint {j.name!r} has lower {lower} {unit} > upper {upper} {unit}: its limits "
                "are reversed; imported as written, so no value lies within them (commands "
                "refuse every value for it unless --no-limits)"
            )
            self.diags.add(warning(message, self.pos(lim)))


def _refuse_unreached(
    r: _Reader,
    root: str,
    links: dict[str, Link],
    joints: dict[str, Joint],
    children: dict[str, list[str]],
) -> None:
    """Links the root does not reach (an island, a cycle c <-> d, a joint whose
    parent is its child) are errors at their lines: the program would drop them.
    Each such link has a parent joint (it is no root), so each group hangs in a cycle."""
    reached = {root}
    stack = [root]
    while stack:
        for kid in children.get(stack.pop(), []):
            if kid not in reached:
                reached.add(kid)
                stack.append(kid)
    left = [n for n in links if n not in reached]
    said: set[str] = set()
    for start in left:
        if start in said:
            continue
        seen: list[str] = []
        n = start
        while n not in seen:  # up the parent joints until one repeats: the cycle
            seen.append(n)
            n = joints[n].parent
        cycle = [joints[m] for m in seen[seen.index(n) :]]
        # the group: the cycle's links and every unreached link hanging below them
        group = {j.child for j in cycle}
        stack = list(group)
        while stack:
            for kid in children.get(stack.pop(), []):
                if kid not in group:
                    group.add(kid)
                    stack.append(kid)
        said |= group
        names = [m for m in links if m in group]
        listing = ", ".join(repr(m) for m in names[:20]) + (" ..." if len(names) > 20 else "")
        if len(cycle) == 1:
            j = cycle[0]
            message = (
                f"joint {j.name!r} has link {j.child!r} as both parent and child, so the "
                f"root link {root!r} does not reach it; links left out of the tree: {listing}"
            )
            r.diags.add(
                error(message, j.pos, *[Note(links[m].pos, f"link {m!r}") for m in names[:20]])
            )
            continue
        ring = " -> ".join(j.name for j in reversed(cycle))
        message = (
            f"links {listing} are not reached from the root link {root!r}: their joints "
            f"form a cycle ({ring}); a robot is one tree"
        )
        notes = [Note(links[m].pos, f"link {m!r}") for m in names[1:20]]
        notes += [
            Note(j.pos, f"joint {j.name!r}: {j.parent!r} -> {j.child!r}")
            for j in reversed(cycle[:20])
        ]
        r.diags.add(error(message, links[names[0]].pos, *notes))
    r.diags.raise_if_errors()


def read_urdf(src: RobotSource) -> UrdfRobot:
    """The robot of a URDF source; errors located at their elements (all together)."""
    r = _Reader(src)
    top = r.root
    if top.tag != "robot":
        raise CompileError([error(f"the root element is <{top.tag}>, not <robot>", r.pos(top))])
    for m in top.findall("material"):
        if (texture := m.find("texture")) is not None:
            r.textures.append(texture)
        c = m.find("color")
        rgba = r.numbers(c, "rgba", 4, ()) if c is not None else ()
        r.materials.setdefault(m.get("name", ""), rgba or BLACK)
    links: dict[str, Link] = {}
    for el in top.findall("link"):
        link = r.link(el)
        if link.name in links:
            r.diags.add(
                error(
                    f"link {link.name!r} is defined twice",
                    link.pos,
                    Note(links[link.name].pos, "first here"),
                )
            )
        links[link.name] = link
    joints: dict[str, Joint] = {}
    children: dict[str, list[str]] = {}
    named: dict[str, Pos] = {}
    for el in top.findall("joint"):
        j = r.joint(el)
        if j is None:
            continue
        if j.name in named:  # urdfdom refuses a joint name given twice
            r.diags.add(
                error(
                    f"joint {j.name!r} is defined twice", j.pos, Note(named[j.name], "first here")
                )
            )
            continue
        named[j.name] = j.pos
        for end in (j.parent, j.child):
            if end not in links:
                r.bad(f"joint {j.name!r} names link {end!r}, which the URDF does not define", el)
        if j.child in joints:
            first = joints[j.child]
            r.diags.add(
                error(
                    f"link {j.child!r} is the child of two joints, {first.name!r} and {j.name!r} "
                    "(a closed loop): the language describes trees",
                    j.pos,
                    Note(first.pos, f"joint {first.name!r}"),
                )
            )
            continue
        joints[j.child] = j
        children.setdefault(j.parent, []).append(j.child)
    if not links:
        r.bad(NO_LINK, top)
    r.diags.raise_if_errors()
    roots = [n for n in links if n not in joints]
    if len(roots) != 1:
        notes = [Note(links[n].pos, f"link {n!r} has no parent joint") for n in roots[:20]]
        listing = ", ".join(roots[:20]) + (" ..." if len(roots) > 20 else "")
        what = f"several root links: {listing}" if roots else "no root link (a cycle of joints)"
        raise CompileError(
            [error(f"the URDF has {what}; a robot is one tree", Pos.of_file(r.file), *notes)]
        )
    _refuse_unreached(r, roots[0], links, joints, children)
    loops = read_loops(src.urdf_text, top, set(links), set(named), r.pos, r.diags)
    r.diags.raise_if_errors()
    r.diags.extend(left_out_warnings(top, r.textures, r.pos))
    if r.missing:  # one warning, at the first
        message = (
            f"{missing_text(r.missing)}: kept as references (the program names each as "
            "the URDF does and compile writes it so; drawing leaves out those still missing)"
        )
        r.diags.add(warning(message, r.missing[0].pos))
    name = top.get("name", "") or src.name
    return UrdfRobot(name, roots[0], links, joints, children, r.diags.warnings(), loops)
