"""`robosim check` of a URDF: numbers that look like the wrong unit, each at its
element: the robot's size (at the <origin> or the geometry of its largest
length), its mass (at the heaviest link's <mass>), a prismatic joint's limits
and a joint's velocity (at the <limit>), with the fix in URDF terms.

The rules and their bounds are those of a program's (`model.units`: `size_slip`,
`mass_slip`, `stroke_slip`, `speed_slip`), so `check` of a URDF says what the
program it imports to says. The size is that of the joint origins and of the
boxes, cylinders and spheres at q = 0; meshes are measured by `urdf_mesh_units`
(a mesh read here too would be read twice).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

from ..errors import Diagnostic
from ..model.units import (
    STROKE_RATIO,
    density_slip,
    kg,
    mass_slip,
    size_slip,
    speed_slip,
    stroke_slip,
)
from ..primitives.rotation import rotation_matrix
from .urdf_diagnostics import UrdfText
from .urdf_physics import NO_MESH, _At, _half_extents, _numbers, _vector, located_tree

MOVING = ("revolute", "continuous", "prismatic")
CORNERS = np.array([(i, k, m) for i in (-1, 1) for k in (-1, 1) for m in (-1, 1)], float)


@dataclass
class _Size:
    """The robot's extent at q = 0 and where its largest single length is written."""

    points: list[np.ndarray] = field(default_factory=lambda: [np.zeros(3)])
    biggest: float = 0.0
    where: tuple[str, ET.Element] | None = None  # (what it is, the element)
    meshes: bool = False

    def length(self, length: float, what: str, element: ET.Element) -> None:
        if length > self.biggest:
            self.biggest, self.where = length, (what, element)

    @property
    def across(self) -> float:
        cloud = np.array(self.points)
        return float(np.linalg.norm(cloud.max(axis=0) - cloud.min(axis=0)))


def unit_diagnostics(located: UrdfText) -> list[Diagnostic]:
    """A warning at each number of the URDF that looks like the wrong unit."""
    tree = located_tree(located)
    if tree is None:
        return []
    root, at = tree
    size = _robot_size(root)
    out = []
    across = size.across
    slip = size_slip(across)
    if slip is not None and size.where is not None:
        out.append(_say_size(across, size, slip, at))
    out += _mass(root, at)
    for joint in root.findall("joint"):
        limit = joint.find("limit")
        if limit is None or joint.get("type") not in MOVING:
            continue
        if slip is None and joint.get("type") == "prismatic":
            out += _stroke(joint, limit, across, at)
        out += _speed(joint, limit, at)
    return out


def _placement(element: ET.Element | None) -> np.ndarray:
    """The 4 x 4 of an <origin> (identity without one, or with numbers that do not read)."""
    out = np.eye(4)
    xyz, rpy = _vector(element, "xyz"), _vector(element, "rpy")
    if xyz is not None and rpy is not None:
        out[:3, :3], out[:3, 3] = rotation_matrix((rpy[0], rpy[1], rpy[2])), xyz
    return out


def _robot_size(root: ET.Element) -> _Size:
    """Joint origins and the corners of boxes, cylinders and spheres, in the robot's
    frame at q = 0 (the first link's), and the largest of their lengths."""
    size = _Size()
    by_child = {}
    for joint in root.findall("joint"):
        child = joint.find("child")
        if child is not None:
            by_child[child.get("link", "")] = joint
    frames: dict[str, np.ndarray] = {}

    def frame(link: str, seen: frozenset[str] = frozenset()) -> np.ndarray:
        if link not in frames:
            joint = by_child.get(link)
            parent = joint.find("parent") if joint is not None else None
            if joint is None or parent is None or link in seen:  # a root (or a loop)
                frames[link] = np.eye(4)
            else:
                up = frame(parent.get("link", ""), seen | {link})
                frames[link] = up @ _placement(joint.find("origin"))
        return frames[link]

    for joint in root.findall("joint"):
        child = joint.find("child")
        if child is None:
            continue
        size.points.append(frame(child.get("link", ""))[:3, 3])
        origin = joint.find("origin")
        xyz = _vector(origin, "xyz")
        if origin is not None and xyz is not None:
            size.length(math.dist(xyz, (0.0, 0.0, 0.0)), f"joint '{joint.get('name')}'", origin)
    for link in root.findall("link"):
        for shape in [*link.findall("visual"), *link.findall("collision")]:
            _add_shape(size, link.get("name", ""), shape, frame(link.get("name", "")))
    return size


def _add_shape(size: _Size, link: str, shape: ET.Element, frame: np.ndarray) -> None:
    geometry = shape.find("geometry")
    element = geometry[0] if geometry is not None and len(geometry) else None
    if element is None:
        return
    size.meshes |= element.tag == "mesh"
    half = _half_extents(element) if element.tag in NO_MESH else None
    if half is None:
        return
    placed = frame @ _placement(shape.find("origin"))
    corners = CORNERS * np.asarray(half)
    size.points.extend(corners @ placed[:3, :3].T + placed[:3, 3])
    size.length(2 * float(np.linalg.norm(half)), f"link '{link}'", element)


def _say_size(across: float, size: _Size, slip: tuple[str, str], at: _At) -> Diagnostic:
    unit, fix = slip
    assert size.where is not None
    what, element = size.where
    if size.meshes:
        fix += ' (a mesh file in millimetres takes scale="0.001 0.001 0.001")'
    message = (
        f"the robot is {across:.4g} m across at q = 0; its largest length, the <{element.tag}> "
        f"of {what}, is {size.biggest:.4g} m: looks like {unit}: URDF's lengths are metres; "
        f"{fix}"
    )
    return at("warning", message, element)


def _mass(root: ET.Element, at: _At) -> list[Diagnostic]:
    masses = []
    for link in root.findall("link"):
        element = link.find("inertial/mass")
        value = _numbers(element, ("value",))
        if element is not None and value is not None:
            masses.append((value[0], link.get("name", ""), element))
    total = sum(m for m, _, _ in masses)
    if masses and not mass_slip(total):
        return _densities(root, at)
    if not masses:
        return []
    own, name, element = max(masses, key=lambda m: m[0])
    message = (
        f"the robot weighs {kg(total)} kg (link '{name}' {kg(own)} kg): looks like grams: "
        f'URDF\'s masses are kg; divide by 1000 (value="{own / 1000:.6g}")'
    )
    return [at("warning", message, element)]


def _densities(root: ET.Element, at: _At) -> list[Diagnostic]:
    """A warning at each <mass> denser in its link's boxes, cylinders and spheres
    (the visual's or the collision's, the larger) than any material; a link with a
    mesh is left out (its volume needs the file)."""
    out = []
    for link in root.findall("link"):
        element = link.find("inertial/mass")
        value = _numbers(element, ("value",))
        groups = [link.findall(kind) for kind in ("visual", "collision")]
        volumes = [_volume(shapes) for shapes in groups if shapes]
        sized = [v for v in volumes if v is not None]
        if value is None or element is None or not sized or len(sized) < len(volumes):
            continue  # no mass, no geometry, or a mesh
        slip = density_slip(value[0], max(sized))
        if slip is not None:
            message = f"link '{link.get('name')}': {slip} URDF's masses are kg"
            out.append(at("warning", message, element))
    return out


def _volume(shapes: list[ET.Element]) -> float | None:
    """The summed volume (m³) of boxes, cylinders and spheres; None with a mesh."""
    total = 0.0
    for shape in shapes:
        geometry = shape.find("geometry")
        element = geometry[0] if geometry is not None and len(geometry) else None
        half = _half_extents(element) if element is not None and element.tag in NO_MESH else None
        if element is None or half is None:
            return None
        a, b, c = half
        total += 4 / 3 * math.pi * a**3 if element.tag == "sphere" else 0.0
        total += 8 * a * b * c if element.tag == "box" else 0.0
        total += math.tau * a * a * c if element.tag == "cylinder" else 0.0
    return total


def _stroke(joint: ET.Element, limit: ET.Element, across: float, at: _At) -> list[Diagnostic]:
    bounds = _numbers(limit, ("lower", "upper"))
    reach = stroke_slip(bounds[0], bounds[1], across) if bounds is not None else None
    if bounds is None or reach is None:
        return []
    lo, hi = bounds

    def attrs(factor: float) -> str:
        return f'lower="{lo / factor:g}" upper="{hi / factor:g}"'

    message = (
        f"the limits {attrs(1)} of prismatic joint '{joint.get('name')}' reach {reach:g} m, "
        f"beyond {STROKE_RATIO:g} times the robot's size of {across:.3g} m: looks like "
        f"millimetres or centimetres; a prismatic joint's limits are metres: "
        f"{attrs(1000)} for millimetres, {attrs(100)} for centimetres"
    )
    return [at("warning", message, limit)]


def _speed(joint: ET.Element, limit: ET.Element, at: _At) -> list[Diagnostic]:
    value = _numbers(limit, ("velocity",))
    slip = speed_slip(joint.get("type", ""), value[0]) if value is not None else None
    if slip is None:
        return []
    looks, fixed = slip
    message = f"velocity of joint '{joint.get('name')}' is {looks}: velocity=\"{fixed:.6g}\""
    return [at("warning", message, limit)]
