"""Closed chains: the `closes`, `close_joint`, `close_axis` and `driven` slots.

The tree (structure.py) is the mechanism's spanning tree; an object that closes a
loop says so with `(closes ((OBJECT POINT_OF_OBJECT POINT_OF_MINE) ...))`: its
point POINT_OF_MINE meets OBJECT's point POINT_OF_OBJECT. Both points are written
as `model_point` is, each in its object's drawing frame D = J · Trans(-local_point),
so in the URDF link frame J the point is `POINT - local_point` (as a joint's origin
is `model_point - local_point` of its parent). Lengths are the program's, written
to the URDF as they are, as every length is.

`(close_joint revolute)` (the default), `ball` or `weld` applies to every entry of
the object's `closes`; a revolute closure turns about `(close_axis (x y z))` in the
object's own coordinates, by default the axis of its own joint ((0 0 1) for a fixed
joint or the root).

`(driven t)` marks a joint driven: inside a loop a joint is passive (solved for)
unless driven. The root has no joint and a fixed joint does not move: `(driven t)`
on either is a warning, and ignored.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from ..errors import Pos, did_you_mean, error, warning
from ..language.printer import to_lisp
from ..language.reader import Lst, Node
from ..language.record import FrozenRecord
from ..language.values import NIL, Symbol, T, Value, is_number
from ..numbers import LENGTH_LIMIT
from ..primitives import Point
from .slots import SlotReader

CLOSE_JOINT_TYPES = ("revolute", "ball", "weld")  # as sources/urdf_closures.CLOSURE_TYPES
CLOSURE_SLOTS = ("closes", "close_joint", "close_axis", "driven")
ENTRY_FORM = "(OBJECT POINT_OF_OBJECT POINT_OF_MINE)"


class ClosureSpec(FrozenRecord):
    """One closure: `child`'s point `child_xyz` meets `parent`'s point `parent_xyz`
    (link frames, the program's lengths); `axis` a unit vector in the child's link
    frame (revolute); `pos` the program's `(OBJECT ...)` entry. (A plain class,
    language/record.py.)"""

    FIELDS = ("name", "type", "parent", "parent_xyz", "child", "child_xyz", "axis", "pos")

    def __init__(
        self,
        name: str,
        type: str,
        parent: str,
        parent_xyz: Point,
        child: str,
        child_xyz: Point,
        axis: Point = (0.0, 0.0, 1.0),
        pos: Pos | None = None,
    ) -> None:
        self.name = name
        self.type = type  # one of CLOSE_JOINT_TYPES
        self.parent = parent  # the object closed onto
        self.parent_xyz = parent_xyz
        self.child = child  # the object whose `closes` slot it is
        self.child_xyz = child_xyz
        self.axis = axis
        self.pos = pos


def driven(obj: str, jtype: str | None, reader: SlotReader) -> bool:
    """`(driven t)` of an object whose joint has type `jtype` (None for the root):
    t or nil; a warning, and False, for the root or a fixed joint."""
    v = reader.raw(obj, "driven")
    if v is None or v == NIL:
        return False
    if v != T:
        reader.bad(obj, "driven", f"'driven' of '{obj}' is t or nil, got {to_lisp(v)}")
        return False
    if jtype is None or jtype == "fixed":
        why = (
            "the root, which has no joint"
            if jtype is None
            else "a fixed joint, which does not move"
        )
        message = f"'{obj}' is {why}: its (driven t) is ignored"
        reader.report(warning(message, reader.value_pos(obj, "driven")))
        return False
    return True


def _entry_nodes(obj: str, reader: SlotReader, n: int) -> list[Node | None]:
    """The source node of each entry of `closes` (for its position), when the slot
    is written as a literal list of `n` entries; else None for each."""
    sd = reader.slot_def(obj, "closes")
    node = sd.value if sd is not None else None
    if isinstance(node, Lst) and len(node.items) == n:
        return list(node.items)
    return [None] * n


def _item_pos(entry: Node | None, k: int, default: Pos) -> Pos:
    if isinstance(entry, Lst) and len(entry.items) > k:
        return entry.items[k].pos
    return entry.pos if entry is not None else default


def _point(v: Value) -> Point | None:
    if isinstance(v, tuple) and len(v) == 3 and all(is_number(c) for c in v):
        if all(abs(float(c)) <= LENGTH_LIMIT for c in v):
            return (float(v[0]), float(v[1]), float(v[2]))
    return None


def _minus(a: Point, b: Point) -> Point:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


class _Closer:
    """The closures of one robot, read object by object."""

    def __init__(
        self, reader: SlotReader, tree: Sequence[str], axes: dict[str, Point], taken: set[str]
    ) -> None:
        self.reader, self.tree, self.axes, self.taken = reader, tree, axes, taken
        self.found: list[ClosureSpec] = []

    def name(self, obj: str, other: str) -> str:
        base = name = f"{obj}_closes_{other}"
        k = 2
        while name in self.taken:
            name, k = f"{base}_{k}", k + 1
        self.taken.add(name)
        return name

    def kind(self, obj: str) -> str:
        v = self.reader.raw(obj, "close_joint")
        if v is None or v == NIL:
            return "revolute"
        name = str(v) if isinstance(v, (Symbol, str)) else None
        if name in CLOSE_JOINT_TYPES:
            return name
        hint = did_you_mean(name, CLOSE_JOINT_TYPES) if name else ""
        choices = ", ".join(CLOSE_JOINT_TYPES)
        message = f"unknown close_joint type {to_lisp(v)}{hint}; use one of {choices}"
        self.reader.bad(obj, "close_joint", message)
        return "revolute"

    def axis(self, obj: str, kind: str) -> Point:
        reader = self.reader
        if reader.has(obj, "close_axis") and kind != "revolute":
            message = (
                f"'{obj}' closes with a {kind} joint, which has no axis: its close_axis is ignored"
            )
            reader.report(warning(message, reader.value_pos(obj, "close_axis")))
        a = reader.numbers(obj, "close_axis", (3,), math.inf)
        if a is None:
            return self.axes.get(obj, (0.0, 0.0, 1.0))
        biggest = max(abs(x) for x in a)
        norm = math.sqrt(sum((x / biggest) ** 2 for x in a)) * biggest if biggest else 0.0
        if norm < 1e-12:
            reader.bad(
                obj, "close_axis", f"'close_axis' of '{obj}' is zero; a closure needs a direction"
            )
            return (0.0, 0.0, 1.0)
        return (a[0] / norm, a[1] / norm, a[2] / norm)

    def read(self, obj: str) -> None:
        reader = self.reader
        v = reader.raw(obj, "closes")
        if v is None or v == NIL:
            return
        at = reader.value_pos(obj, "closes")
        if not isinstance(v, tuple) or not all(isinstance(e, tuple) for e in v):
            message = (
                f"'closes' of '{obj}' is a list of entries ({ENTRY_FORM} ...), got {to_lisp(v)}"
            )
            reader.report(error(message, at))
            return
        kind = self.kind(obj)
        axis = self.axis(obj, kind)
        mine_lp = reader.point(obj, "local_point")
        for entry, node in zip(v, _entry_nodes(obj, reader, len(v)), strict=True):
            self.entry(obj, entry, node, at, kind, axis, mine_lp)

    def entry(
        self,
        obj: str,
        entry: tuple,
        node: Node | None,
        at: Pos,
        kind: str,
        axis: Point,
        mine_lp: Point,
    ) -> None:
        reader = self.reader
        where = node.pos if node is not None else at
        if len(entry) != 3 or not isinstance(entry[0], (Symbol, str)):
            message = f"an entry of 'closes' of '{obj}' is {ENTRY_FORM}, got {to_lisp(entry)}"
            reader.report(error(message, where))
            return
        other = str(entry[0])
        name_at = _item_pos(node, 0, where)
        if other == obj:
            reader.report(error(f"'{obj}' cannot close a loop onto itself", name_at))
            return
        if other not in reader.ev.objects:
            hint = did_you_mean(other, self.tree)
            message = f"'{obj}' closes onto '{other}', which is not defined{hint}"
            reader.report(error(message, name_at))
            return
        if other not in self.tree:
            message = f"'{obj}' closes onto '{other}', which is not part of the robot"
            reader.report(error(message, name_at))
            return
        points = []
        for k, whose in ((1, other), (2, obj)):
            p = _point(entry[k])
            if p is None:
                message = (
                    f"the point of '{whose}' in 'closes' of '{obj}' must be three numbers "
                    f"(x y z) within ±{LENGTH_LIMIT:g}, got {to_lisp(entry[k])}"
                )
                reader.report(error(message, _item_pos(node, k, where)))
                return
            points.append(p)
        parent_xyz = _minus(points[0], reader.point(other, "local_point"))
        child_xyz = _minus(points[1], mine_lp)
        closure = ClosureSpec(
            self.name(obj, other), kind, other, parent_xyz, obj, child_xyz, axis, where
        )
        self.found.append(closure)


def _stray_slots(reader: SlotReader) -> None:
    """close_joint or close_axis written on an object that closes nothing."""
    for name, ro in reader.ev.objects.items():
        if ro.definition.from_prelude or reader.has(name, "closes"):
            continue
        for slot in ("close_joint", "close_axis"):
            sd = ro.definition.slots.get(slot)
            if sd is not None:
                message = f"'{slot}' of '{name}' applies to nothing: '{name}' has no (closes ...)"
                reader.report(warning(message, sd.pos))


def closures(
    tree: Sequence[str], axes: dict[str, Point], taken: set[str], reader: SlotReader
) -> tuple[ClosureSpec, ...]:
    """The closures of the objects in `tree` (depth first), with `axes` each object's
    own joint axis (movable joints only) and `taken` the names closures must avoid."""
    closer = _Closer(reader, tree, axes, set(taken))
    for obj in tree:
        closer.read(obj)
    _stray_slots(reader)
    return tuple(closer.found)


# The URDF extension (sources/urdf_closures.py reads it back): robosim's namespace
# on <robot>, and after the joints a <robosim:closure> per closure and a
# <robosim:driven> per driven joint.
URDF_NAMESPACE = "urn:robosim:urdf:1"


def urdf_elements(loops: Sequence[ClosureSpec], driven_joints: Sequence[str]) -> list[str]:
    """The extension elements' lines (none for a robot without loops or driven marks)."""
    from .xml_text import quoteattr, vec

    out: list[str] = []
    for c in loops:
        out += [
            f"  <robosim:closure name={quoteattr(c.name)} type={quoteattr(c.type)}>",
            f'    <robosim:parent link={quoteattr(c.parent)} xyz="{vec(c.parent_xyz)}"/>',
            f'    <robosim:child link={quoteattr(c.child)} xyz="{vec(c.child_xyz)}"/>',
            *([f'    <robosim:axis xyz="{vec(c.axis)}"/>'] if c.type == "revolute" else []),
            "  </robosim:closure>",
        ]
    out += [f"  <robosim:driven joint={quoteattr(j)}/>" for j in driven_joints]
    return out
