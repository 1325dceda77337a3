"""`robosim check` of a URDF: a mesh whose size says its units are wrong.

A mesh file exported in millimetres and written without `scale="0.001 0.001
0.001"` draws its link 1000 times too large; URDF readers load it without a
word. A mesh is taken to be in the wrong unit when it is more than RATIO times
the robot's other links (the median of their largest extents, boxes, cylinders,
spheres and meshes alike) and more than MIN_EXTENT across, or more than
HUGE across while every other link is under SMALL. When the whole robot is in
millimetres its links agree with each other: its joint origins (the median
distance of the nonzero ones) are the measure then.

Mesh files that are missing or unreadable are said elsewhere (the drawing
commands' warnings, `mesh_files`' errors) and skipped here.
"""

from __future__ import annotations

import math
import statistics
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import Diagnostic, InputError, Note
from .meshes import find_mesh, no_file_name
from .source import RobotSource
from .urdf_diagnostics import UrdfText
from .urdf_physics import NO_MESH, _At, _half_extents, _vector
from .urdf_xml import element_positions

RATIO = 100.0  # times the other links: a unit 1000 (mm) or 100 (cm) times too small
MIN_EXTENT = 2.0  # m: a mesh smaller than this is a plausible link whatever its neighbours
HUGE, SMALL = 20.0, 2.0  # m: a mesh this large among links all smaller is out of scale
REACH_RATIO = 10.0  # a mesh over HUGE and this many times the robot's reach is out of scale
UNITS = ((1000.0, "millimetres", 0.001), (100.0, "centimetres", 0.01))


def mesh_unit_diagnostics(located: UrdfText, src: RobotSource) -> list[Diagnostic]:
    """A warning at each <mesh> whose size says it is in millimetres (or centimetres),
    once per file: the other <mesh> elements that use it the same way are notes;
    and an error at each <mesh> with a zero scale (`zero_scale_errors`)."""
    from ..model.mesh_files import MeshCache

    try:
        root, positions = element_positions(located.text)
    except ET.ParseError:
        return []  # the reading of the file said why
    at = _At(located, positions)
    cache = MeshCache()
    # per link: (the <mesh> element, its size in m, visual or collision) and its largest size
    meshes: dict[str, list[tuple[ET.Element, float, str]]] = {}
    sizes: dict[str, float] = {}
    for link in root.findall("link"):
        name = link.get("name", "")
        for shape in [*link.findall("visual"), *link.findall("collision")]:
            geometry = shape.find("geometry")
            element = geometry[0] if geometry is not None and len(geometry) else None
            size = _size(element, src, cache) if element is not None else None
            if element is None or size is None or not size > 0:
                continue
            if element.tag == "mesh":
                meshes.setdefault(name, []).append((element, size, shape.tag))
            sizes[name] = max(sizes.get(name, 0.0), size)
    offsets = [_offset(j) for j in root.findall("joint")]
    joint_scale = statistics.median([d for d in offsets if d > 0] or [math.nan])
    robot = _Measures(joint_scale, _reach(root))
    # the findings by (file, scale) as written: one warning, the other uses noted
    said: dict[tuple[str, str], list[Diagnostic]] = {}
    for name, found in meshes.items():
        others = [s for other, s in sizes.items() if other != name]
        for element, size, kind in found:
            finding = _finding(element, size, others, robot)
            if finding is None:
                continue
            key = (element.get("filename", ""), element.get("scale", ""))
            uses = said.setdefault(key, [])
            where = at("note", f"link '{name}' uses it too (its <{kind}>)", element)
            uses.append(at("warning", finding, element) if not uses else where)
    out = []
    for first, *rest in said.values():
        notes = tuple(Note(d.pos, d.message) for d in rest)
        out.append(Diagnostic(first.severity, first.message, first.pos, notes))
    return out + zero_scale_errors(root, at, src) + unnamed_mesh_errors(root, at)


def unnamed_mesh_errors(root: ET.Element, at: _At) -> list[Diagnostic]:
    """An error at each <mesh> that names no file (`no_file_name`): import refuses
    it the same way; the drawing commands leave it out with their warning."""
    out = []
    for element in root.iter("mesh"):
        if (unnamed := no_file_name(element.get("filename", ""))) is not None:
            message = f"{unnamed}: import refuses it, and the drawing commands leave it out"
            out.append(at("error", message, element))
    return out


def zero_scale_errors(root: ET.Element, at: _At, src: RobotSource) -> list[Diagnostic]:
    """An error at each <mesh> whose scale has a 0 and whose file is not found: a
    scale of 0 flattens the mesh to nothing. Import refuses it, and so do the
    drawing commands, but only once they read the file (they leave a missing mesh
    out first; check says theirs for a file that is found); Pinocchio loads it,
    its geometry flattened."""
    out = []
    for element in root.iter("mesh"):
        scale = _vector(element, "scale") if element.get("scale") else None
        filename = element.get("filename", "")
        if scale is None or all(scale) or isinstance(find_mesh(filename, src), Path):
            continue
        message = (
            f"<mesh> attribute 'scale' is {element.get('scale')!r}: it must not be zero (a "
            "scale of 0 flattens the mesh to nothing; import refuses it, and the drawing "
            f"commands refuse it once {filename!r} is found; Pinocchio loads it flattened)"
        )
        out.append(at("error", message, element))
    return out


@dataclass(frozen=True)
class _Measures:
    """What a mesh is measured by besides the other links, in m."""

    joints: float  # the median of the nonzero joint offsets (NaN without one)
    reach: float | None  # the longest chain of joint offsets from a root (None: no joint)


def _finding(element: ET.Element, size: float, others: list[float], robot: _Measures):
    """The warning's text for a mesh `size` m across, or None when it fits: measured
    against the other links, else (a robot drawn all in millimetres) its joints, else
    (millimetre meshes most of the links) the robot's reach."""
    links = statistics.median(others) if others else math.nan
    for measure, what in ((links, "the robot's other links"), (robot.joints, "its joint offsets")):
        if not measure > 0:  # none to measure by (NaN compares False)
            continue
        ratio = size / measure
        huge = what != "its joint offsets" and size > HUGE and max(others) < SMALL
        if (ratio > RATIO and size > MIN_EXTENT) or huge:
            return _say(element, size, ratio, f"{ratio:.0f} times {what} ({measure:.3g} m)")
    reach = robot.reach
    if reach is None or not size > max(HUGE, REACH_RATIO * reach):
        return None
    # the unit: the one that brings the mesh nearest a typical joint offset
    ratio = size / robot.joints if robot.joints > 0 else math.inf
    if reach > 0:
        measured = f"{size / reach:.0f} times the robot's reach ({reach:.3g} m"
        return _say(element, size, ratio, measured + ", its longest chain of joint offsets)")
    return _say(element, size, ratio, "while every joint offset of the robot is 0 m")


def _say(element: ET.Element, size: float, ratio: float, measured: str) -> str:
    """The warning: `measured` says against what; `ratio` (to a typical link) picks the unit."""
    _, unit, scale = next((u for u in UNITS if ratio > u[0] / 3), UNITS[-1])
    written = _vector(element, "scale") if element.get("scale") else [1.0, 1.0, 1.0]
    fixed = " ".join(f"{scale * s:.6g}" for s in written or [1.0, 1.0, 1.0])
    return (
        f"mesh {element.get('filename', '')!r} is {size:.3g} m across, {measured}: it is "
        f'probably in {unit}; give it scale="{fixed}"'
    )


def _reach(root: ET.Element) -> float | None:
    """The longest chain of joint offsets from a root of the tree, in m: the sum of
    the lengths of their <origin> xyz (no link is farther from the root); None for
    a file without joints."""
    joints = root.findall("joint")
    if not joints:
        return None
    below: dict[str, list[tuple[str, float]]] = {}
    for joint in joints:
        parent, child = joint.find("parent"), joint.find("child")
        if parent is not None and child is not None:
            hop = (child.get("link", ""), _offset(joint))
            below.setdefault(parent.get("link", ""), []).append(hop)
    longest: dict[str, float] = {}

    def down(link: str, seen: frozenset[str]) -> float:
        if link not in longest:
            hops = [(child, d) for child, d in below.get(link, []) if child not in seen]
            longest[link] = max((d + down(c, seen | {c}) for c, d in hops), default=0.0)
        return longest[link]

    return max(down(link, frozenset({link})) for link in below)


def _size(element: ET.Element, src: RobotSource, cache) -> float | None:
    """The largest extent in m of a box, cylinder, sphere or mesh (scaled); None for
    what does not read (said by other checks)."""
    if element.tag in NO_MESH:
        half = _half_extents(element)
        return 2 * max(half) if half is not None else None
    if element.tag != "mesh":
        return None
    path = find_mesh(element.get("filename", ""), src)
    scale = _vector(element, "scale") if element.get("scale") else [1.0, 1.0, 1.0]
    if not isinstance(path, Path) or scale is None:  # a MissingMesh, or a bad scale
        return None
    try:
        parts = cache.load(path, (abs(scale[0]), abs(scale[1]), abs(scale[2])))
    except InputError:
        return None
    points = np.vstack([p.vertices for p in parts])
    extent = points.max(axis=0) - points.min(axis=0)
    return float(extent.max())


def _offset(joint: ET.Element) -> float:
    xyz = _vector(joint.find("origin"), "xyz")
    return float(np.linalg.norm(xyz)) if xyz is not None else 0.0
