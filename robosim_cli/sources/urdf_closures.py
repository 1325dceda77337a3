"""Closed loops carried in a URDF: robosim's extension elements.

URDF describes a tree. robosim writes a mechanism's spanning tree as ordinary
links and joints, and each joint that closes a loop as an element in its own XML
namespace, which URDF parsers (urdfdom, yourdfpy, MuJoCo, PyBullet) pass over:

    <robot name="fourbar" xmlns:robosim="urn:robosim:urdf:1">
      ...
      <robosim:closure name="rocker_closes_ground" type="revolute">
        <robosim:parent link="ground" xyz="0.4 0 0"/>
        <robosim:child link="rocker" xyz="0.3 0 0"/>
        <robosim:axis xyz="0 0 1"/>
      </robosim:closure>
      <robosim:driven joint="crank"/>
    </robot>

A closure joins the point `xyz` of the parent link's frame to the point `xyz` of
the child link's frame (metres). `revolute` also keeps the child's `axis` (its
link frame) aligned with the same axis on the parent, `weld` keeps the two frames'
orientation; both take the orientation the two links have at q = 0 (every joint
value 0: the pose the program is drawn in) as the one to keep. `ball` joins the
points only. Inside a loop a joint is passive (solved for) unless a
`<robosim:driven>` names it.
"""

from __future__ import annotations

import math

from ..language.record import FrozenRecord
from .urdf_xml import urdf_root

NAMESPACE = "urn:robosim:urdf:1"
PREFIX = "robosim"
CLOSURE_TYPES = ("revolute", "ball", "weld")

Vec = tuple[float, float, float]


# Plain classes (language/record.py): no dataclass to build at start-up.
class Closure(FrozenRecord):
    __slots__ = FIELDS = ("name", "type", "parent", "parent_xyz", "child", "child_xyz", "axis")

    def __init__(
        self,
        name: str,
        type: str,
        parent: str,
        parent_xyz: Vec,
        child: str,
        child_xyz: Vec,
        axis: Vec = (0.0, 0.0, 1.0),
    ) -> None:
        self.name = name
        self.type = type  # one of CLOSURE_TYPES
        self.parent = parent  # link
        self.parent_xyz = parent_xyz  # in the parent link's frame, metres
        self.child = child  # link
        self.child_xyz = child_xyz  # in the child link's frame, metres
        self.axis = axis  # revolute: unit, in the child link's frame


class Closures(FrozenRecord):
    __slots__ = FIELDS = ("loops", "driven")

    def __init__(
        self, loops: tuple[Closure, ...] = (), driven: frozenset[str] = frozenset()
    ) -> None:
        self.loops = loops
        self.driven = driven  # joints inside loops that are driven

    def __bool__(self) -> bool:
        return bool(self.loops)


class ClosureFormatError(ValueError):
    """A robosim extension element that cannot be read (its message says which);
    `index`: which closure element, in document order, when it is one."""

    index: int | None = None


def tag(name: str) -> str:
    """The namespaced tag ElementTree gives `robosim:NAME`."""
    return f"{{{NAMESPACE}}}{name}"


def _children(element, name: str) -> list:
    """`robosim:NAME` children, with the namespace resolved or not (see urdf_xml)."""
    return [*element.findall(tag(name)), *element.findall(f"{PREFIX}:{name}")]


def _vec(element, attribute: str, default: Vec | None = None) -> Vec:
    text = element.get(attribute)
    if text is None:
        if default is None:
            raise ClosureFormatError(f"<{element.tag}> has no '{attribute}'")
        return default
    parts = text.split()
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise ClosureFormatError(f"'{attribute}' must be three finite numbers, not '{text}'")
    return values  # type: ignore[return-value]


def _end(closure, which: str) -> tuple[str, Vec]:
    found = _children(closure, which)
    if len(found) != 1 or not found[0].get("link"):
        raise ClosureFormatError(
            f"closure '{closure.get('name', '')}' needs one <{PREFIX}:{which} link=...>"
        )
    return found[0].get("link"), _vec(found[0], "xyz", (0.0, 0.0, 0.0))


def _closure(element) -> Closure:
    name = element.get("name") or ""
    kind = element.get("type", "revolute")
    if kind not in CLOSURE_TYPES:
        raise ClosureFormatError(
            f"closure '{name}' has type '{kind}'; the types are {', '.join(CLOSURE_TYPES)}"
        )
    parent, parent_xyz = _end(element, "parent")
    child, child_xyz = _end(element, "child")
    axis = (0.0, 0.0, 1.0)
    axes = _children(element, "axis")
    if axes:
        axis = _vec(axes[0], "xyz")
        norm = math.sqrt(sum(a * a for a in axis))
        if norm < 1e-12:
            raise ClosureFormatError(f"closure '{name}' has a zero axis")
        axis = (axis[0] / norm, axis[1] / norm, axis[2] / norm)
    return Closure(name, kind, parent, parent_xyz, child, child_xyz, axis)


def closure_positions(urdf_text: str, file: str | None) -> dict:
    """Where each closure element starts in a URDF file (name -> Pos), for errors
    about its loop; {} for a text that is no file of its own."""
    return {name: pos for name, pos in _closure_places(urdf_text, file) if pos is not None}


def _closure_places(urdf_text: str, file: str | None) -> list:
    """Each closure element's name and where it starts (None when not known), in
    document order; [] for a text that is no file of its own."""
    if file is None or "closure" not in urdf_text:
        return []
    from ..errors import Pos, remember_source
    from .urdf_xml import element_positions

    root, positions = element_positions(urdf_text)
    remember_source(file, urdf_text)
    out = []
    for element in _children(root, "closure"):
        at = positions.get(element)
        out.append((element.get("name") or "", None if at is None else Pos(file, *at)))
    return out


def located_closures(urdf_text: str, file: str | None) -> Closures:
    """read_closures, an element it cannot read being the error at that element of
    `file` (SourceError: bad input, not a bug)."""
    from ..errors import SourceError

    try:
        return read_closures(urdf_text)
    except ClosureFormatError as exc:
        places = _closure_places(urdf_text, file)
        at = places[exc.index][1] if exc.index is not None and exc.index < len(places) else None
        raise SourceError(str(exc), at) from exc


def read_closures(urdf_text: str) -> Closures:
    """The closures and driven joints a URDF carries (none for a plain URDF).
    Raises ClosureFormatError for an element that cannot be read."""
    if "closure" not in urdf_text:
        return Closures()
    root = urdf_root(urdf_text)
    loops = []
    for k, element in enumerate(_children(root, "closure")):
        try:
            loops.append(_closure(element))
        except ClosureFormatError as exc:
            exc.index = k
            raise
    driven = frozenset(d.get("joint", "") for d in _children(root, "driven")) - {""}
    return Closures(tuple(loops), driven)
