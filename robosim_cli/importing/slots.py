"""Each URDF link and its joint as the slots of one object, in program text.

Exactness: lengths and masses are printed in the shortest form that reads back to
the same double; angles in degrees when some double of degrees turns back (by
math.radians, as the compiler does) into exactly the URDF's radians and does not
look like radians, else `(rad X)`. The URDF's origin is the joint's model_point
and rotatex/y/z (its rpy); a visual's origin is a `place` around its primitive.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

from ..language.evaluator import FUNCTION_NAMES
from ..numbers import num
from ..sources.urdf_closures import Closures
from .reading import Geometry, Joint, Link, Shape

SYMBOL = re.compile(r"""[^\s()'";]+""")
NUMBER = re.compile(r"[+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)?")
RESERVED = frozenset({"nil", "t", "pi", "quote"})


def name_text(name: str) -> str:
    """A name as a symbol when the reader reads it back as that name, else a string."""
    plain = SYMBOL.fullmatch(name) and not NUMBER.fullmatch(name)
    if plain and name not in RESERVED and name not in FUNCTION_NAMES:
        return name
    return string_text(name)


def string_text(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def degrees_text(r: float) -> str:
    """An angle of `r` radians, in degrees where that is exact, else (rad r)."""
    d = math.degrees(r)
    candidates = [d]
    for direction in (math.inf, -math.inf):
        x = d
        for _ in range(3):
            x = math.nextafter(x, direction)
            candidates.append(x)
    exact = [x for x in candidates if math.radians(x) == r]
    if exact:
        best = min(exact, key=lambda x: len(num(x)))
        if best == int(best) or abs(best) > 2 * math.pi:  # else it would look like radians
            return num(best)
    return f"(rad {num(r)})"


def vec_text(v) -> str:
    return "(" + " ".join(num(x) for x in v) + ")"


class MeshNames:
    """Mesh files as the program names them: relative to the program's folder, and
    through the folder object's `dir` slot when many share a long folder
    (`(mesh (strcat (the 'dir 'meshes) "foot.stl"))`: move the meshes, edit one slot)."""

    def __init__(self, out_dir: Path, paths: list[Path], taken: set[str], share: bool) -> None:
        self.out_dir = out_dir.resolve()
        rels = sorted({self.relative(p) for p in paths})
        self.folder, self.object = "", ""
        if share and len(rels) >= 2:
            common = os.path.commonpath(rels) if all("/" in r for r in rels) else ""
            if len(common) >= 12 and all(r.startswith(common + "/") for r in rels):
                self.folder = common + "/"
                name, k = "meshes", 2
                while name in taken:
                    name, k = f"meshes_{k}", k + 1
                self.object = name

    def relative(self, path: Path) -> str:
        # the folder resolved, the name as written: a symlink link.stl -> a blob
        # without suffix (git-annex, DVC, Bazel) stays link.stl, an STL by its name
        where = path.parent.resolve() / path.name
        return Path(os.path.relpath(where, self.out_dir)).as_posix()

    def text(self, path: Path) -> str:
        rel = self.relative(path)
        if self.folder and rel.startswith(self.folder):
            rest = string_text(rel[len(self.folder) :])
            return f"(strcat (the 'dir '{self.object}) {rest})"
        return string_text(rel)


def primitive_text(g: Geometry, out_dir: MeshNames) -> str:
    if g.kind == "box":
        half = tuple(x / 2 for x in g.size)
        return f'(command "box" {vec_text(tuple(-h for h in half))} {vec_text(half)})'
    if g.kind == "cylinder":
        r, length = g.size
        return f'(command "cylinder" (0 0 {num(-length / 2)}) {num(r)} {num(length)})'
    if g.kind == "sphere":
        return f'(command "sphere" (0 0 0) {num(g.size[0])})'
    # a package:// mesh not found: its name as written (a relative one: where it would be)
    rel = out_dir.text(g.path) if g.path is not None else string_text(g.reference)
    sx, sy, sz = g.scale
    if g.scale == (1.0, 1.0, 1.0):
        return f"(mesh {rel})"
    scale = num(sx) if sx == sy == sz else vec_text(g.scale)
    return f"(mesh {rel} {scale})"


def shape_text(s: Shape, out_dir: MeshNames, colour: bool = False) -> str:
    """A visual or collision: its primitive, placed by its origin, with its own colour
    (`colour`: when the link has no one colour) and its name."""
    text = primitive_text(s.geometry, out_dir)
    if any(s.xyz) or any(s.rpy):
        rpy = "(" + " ".join(degrees_text(a) if a else "0" for a in s.rpy) + ")"
        text = f"(place {vec_text(s.xyz)} {rpy} {text})"
    if colour and s.rgba is not None:
        text = f"(color {vec_text(s.rgba)} {text})"
    if s.name is not None:
        text = f"(named {string_text(s.name)} {text})"
    return text


def drawing_text(shapes: list[Shape], out_dir: MeshNames, colour: bool = False) -> str:
    texts = [shape_text(s, out_dir, colour) for s in shapes]
    return texts[0] if len(texts) == 1 else "(progn " + " ".join(texts) + ")"


def own_colours(link: Link) -> bool:
    """Whether the link's visuals have several colours (or some have none), so that
    each visual is written with its own."""
    return len({v.rgba for v in link.visuals}) > 1


def link_slots(link: Link, out_dir: MeshNames) -> dict[str, str]:
    """The link's slots, name -> value text. Visuals of one colour give the link's
    `color` slot; visuals of several colours (or some with none) each their own
    `(color ...)`, so every visual keeps its colour."""
    slots: dict[str, str] = {}
    if link.visuals:
        slots["draw"] = drawing_text(link.visuals, out_dir, own_colours(link))
        one = link.visuals[0].rgba
        if not own_colours(link) and one is not None:
            slots["color"] = vec_text(one)
    visual_texts = [shape_text(v, out_dir) for v in link.visuals]
    collision_texts = [shape_text(c, out_dir) for c in link.collisions]
    if collision_texts != visual_texts:
        slots["collision"] = drawing_text(link.collisions, out_dir) if link.collisions else "nil"
    i = link.inertial
    if i is None:
        slots["inertial"] = "nil"
    else:
        slots["inertial"] = f"({num(i.mass)} {vec_text(i.com)} {vec_text(i.inertia)})"
    return slots


def joint_slots(j: Joint, joints_by_name: dict[str, Joint]) -> dict[str, str]:
    slots: dict[str, str] = {}
    if j.name != j.child:
        slots["joint_name"] = name_text(j.name)
    if j.type != "revolute":
        slots["joint"] = j.type
    if any(j.xyz):
        slots["model_point"] = vec_text(j.xyz)
    for slot, angle in zip(("rotatex", "rotatey", "rotatez"), j.rpy):
        if angle:
            slots[slot] = degrees_text(angle)
    if j.type == "fixed":
        return slots
    if j.type not in ("floating", "ball"):  # these have no axis, no limits, no mimic
        _axis_limits_mimic(j, slots, joints_by_name)
    if j.damping is not None:
        slots["damping"] = num(j.damping)
    if j.friction is not None:
        slots["friction"] = num(j.friction)
    return slots


def _axis_limits_mimic(j: Joint, slots: dict[str, str], joints_by_name: dict[str, Joint]) -> None:
    """The axis, limit and mimic slots of a 1-dof or planar joint, into `slots`."""
    slots["axis"] = vec_text(j.axis)
    lim = j.limit
    if lim is None and j.type == "planar":
        pass  # the language's default velocity and effort
    elif lim is None:
        slots["velocity"] = slots["effort"] = "nil"  # continuous without <limit>
    else:
        if j.type in ("revolute", "prismatic"):
            lo, hi = lim.get("lower", 0.0), lim.get("upper", 0.0)
            if j.type == "revolute":
                slots["limits"] = (
                    f"({degrees_text(lo) if lo else '0'} {degrees_text(hi) if hi else '0'})"
                )
            else:
                slots["limits"] = vec_text((lo, hi))
        slots["velocity"] = num(lim.get("velocity", 0.0))
        slots["effort"] = num(lim.get("effort", 0.0))
    if j.mimic is not None:
        other, factor, offset = j.mimic
        driver = joints_by_name.get(other)
        # the driver's object name: the compiler resolves an object name before a
        # joint name, and object names are unique (joint B may move object A)
        if driver is not None:
            other = driver.child
        if j.type in ("revolute", "continuous"):
            off = degrees_text(offset) if offset else "0"
        else:
            off = num(offset)
        slots["mimic"] = f"({name_text(other)} {num(factor)} {off})"


def loop_slots(
    found: Closures, axes: dict[str, tuple[float, float, float]], joint_child: dict[str, str]
) -> dict[str, dict[str, str]]:
    """The slots of each object the loops give: `closes` (and its close_joint,
    close_axis when not the default) on each closing object, `(driven t)` on the
    object each driven joint moves. `axes`: each link's own movable joint's axis;
    `joint_child`: the link each joint moves."""
    out: dict[str, dict[str, str]] = {}
    entries: dict[str, list[str]] = {}
    for c in found.loops:
        slots = out.setdefault(c.child, {})
        entries.setdefault(c.child, []).append(
            f"({name_text(c.parent)} {vec_text(c.parent_xyz)} {vec_text(c.child_xyz)})"
        )
        if c.type != "revolute":
            slots["close_joint"] = c.type
        elif tuple(c.axis) != tuple(axes.get(c.child, (0.0, 0.0, 1.0))):
            slots["close_axis"] = vec_text(c.axis)
    for child, items in entries.items():
        out[child]["closes"] = "(" + " ".join(items) + ")"
    for joint in found.driven:
        if joint in joint_child:
            out.setdefault(joint_child[joint], {})["driven"] = "t"
    return out
