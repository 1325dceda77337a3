"""Stage 4: frames + slot values -> the kinematic tree (links, joints, visuals).

Placement follows the paper's UCS moves. For object O with parent P:

    J_O = D_P · Trans(model_point) · Rz(rotatez) · Ry(rotatey) · Rx(rotatex) · Motion_O(q)
    D_O = J_O · Trans(-local_point)

so the joint origin of O in its parent's link frame J_P is
xyz = model_point_O - local_point_P, rpy = (rotatex, rotatey, rotatez), which is
exactly URDF's fixed-axis roll-pitch-yaw. O's geometry sits at -local_point_O
in J_O. The root has J = Trans(model_point) · Rz · Ry · Rx, carried by a fixed
joint from a `world` link when it is not the identity.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field, replace

from .errors import Diagnostic, Diagnostics, Note, Pos, did_you_mean, error, warning
from .evaluator import FUNCTION_NAMES, EvalFailure, Evaluator, drawing_primitives
from .frames import STRUCTURAL_SLOTS, ResolvedFrame, check_names
from .inertia import MassProperties
from .physics import joint_mimic, link_collisions, link_inertial
from .reader import Lst, Sym
from .values import NIL, Point, Primitive, Symbol, Value, is_number, to_lisp

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed")
DEFAULT_LIMITS_DEG = (-180.0, 180.0)
DEFAULT_VELOCITY = 2.0  # rad/s or length units/s
DEFAULT_EFFORT = 100.0  # N·m or N


@dataclass(frozen=True)
class LinkSpec:
    name: str
    pos: Pos
    local_point: Point  # geometry frame D = J · Trans(-local_point)
    primitives: tuple[Primitive, ...]
    rgba: tuple[float, float, float, float] | None
    inertial: MassProperties | None = None  # centre of mass in J; None for the world link
    collisions: tuple[Primitive, ...] = ()  # in D, like the primitives


@dataclass(frozen=True)
class JointSpec:
    name: str
    type: str
    parent: str
    child: str
    xyz: Point
    rpy: Point  # radians
    axis: Point  # unit vector in the child's J frame
    lower: float  # radians for revolute, length units for prismatic
    upper: float
    velocity: float
    effort: float
    pos: Pos | None
    mimic: tuple[str, float, float] | None = None  # (joint, multiplier, offset)

    @property
    def movable(self) -> bool:
        return self.type != "fixed"


@dataclass(frozen=True)
class RobotSpec:
    name: str
    root: str
    links: tuple[LinkSpec, ...]  # depth first from the root
    joints: tuple[JointSpec, ...]  # one per non-root link, same order; base first if any
    warnings: tuple[Diagnostic, ...] = field(default=())

    def joint(self, name: str) -> JointSpec:
        return next(j for j in self.joints if j.name == name)


WORLD_LINK = "world"


def build_tree(
    frames: dict[str, ResolvedFrame], ev: Evaluator, root: str | None = None, name: str = "robot"
) -> RobotSpec:
    diags = Diagnostics()
    parent_of = _edges(frames, diags)
    diags.raise_if_errors()
    children: dict[str, list[str]] = {}
    for child, (parent, _) in parent_of.items():
        children.setdefault(parent, []).append(child)
    _order_children(frames, children)
    root = _choose_root(frames, parent_of, children, root, diags)
    _check_cycles(frames, parent_of, children, diags)
    diags.raise_if_errors()

    order = _depth_first(root, children)
    links: list[LinkSpec] = []
    joints: list[JointSpec] = []
    reader = _SlotReader(ev, diags)
    for obj in order:
        _evaluate_all(frames[obj], reader)
        link = _link(obj, frames[obj], reader)
        if obj == root:
            base = _base_joint(obj, reader, {*frames})
            if base is not None:
                joints.append(base)
                links.append(LinkSpec(base.parent, frames[obj].frame.pos, (0, 0, 0), (), None))
        else:
            parent = parent_of[obj][0]
            joints.append(_joint(obj, parent, reader))
        links.append(link)
    # Mimics name other joints of the tree, so they are read once all joints are known.
    movable = {j.name: j.type for j in joints if j.movable}
    for k, j in enumerate(joints):
        if j.name in frames and reader.ev.has(j.name, "mimic"):
            joints[k] = replace(j, mimic=joint_mimic(j.name, reader, movable))
    diags.raise_if_errors()
    return RobotSpec(name, root, tuple(links), tuple(joints), tuple(diags.warnings()))


# -- structure --------------------------------------------------------------------


def _edges(frames: dict[str, ResolvedFrame], diags: Diagnostics) -> dict[str, tuple[str, Pos]]:
    """child -> (parent, where declared), from both children and parents slots."""
    parent_of: dict[str, tuple[str, Pos]] = {}

    def link(parent: str, child: str, pos: Pos) -> None:
        seen = parent_of.get(child)
        if seen is None:
            parent_of[child] = (parent, pos)
        elif seen[0] != parent:
            diags.add(
                error(
                    f"'{child}' has two different parents, '{seen[0]}' and '{parent}'",
                    pos,
                    Note(seen[1], f"'{seen[0]}' is declared its parent here"),
                )
            )

    for name, rf in frames.items():
        for slot in ("children", "parents"):
            sd = rf.frame.slots.get(slot)
            if sd is None or not check_names(sd, diags):
                continue
            seen: set[str] = set()
            for sym in rf.frame.names(slot):
                if sym.name in seen:
                    diags.add(
                        warning(f"'{sym.name}' is listed twice in {slot} of '{name}'", sym.pos)
                    )
                    continue
                seen.add(sym.name)
                if sym.name not in frames:
                    what = "child" if slot == "children" else "parent"
                    hint = did_you_mean(sym.name, frames)
                    diags.add(
                        error(f"{what} '{sym.name}' of '{name}' is not defined{hint}", sym.pos)
                    )
                elif sym.name == name:
                    own = "child" if slot == "children" else "parent"
                    diags.add(error(f"'{name}' cannot be its own {own}", sym.pos))
                elif slot == "children":
                    link(name, sym.name, sym.pos)
                else:
                    link(sym.name, name, sym.pos)
    return parent_of


def _order_children(frames: dict[str, ResolvedFrame], children: dict[str, list[str]]) -> None:
    """Children in the order the parent lists them, then in program order."""
    rank = {n: i for i, n in enumerate(frames)}
    for parent, kids in children.items():
        listed = [s.name for s in frames[parent].frame.names("children")]
        pos = {n: i for i, n in enumerate(listed)}
        kids.sort(key=lambda k: (pos.get(k, len(listed)), rank[k]))


def _choose_root(frames, parent_of, children, root, diags: Diagnostics) -> str:
    if root is not None:
        if root not in frames:
            diags.add(error(f"--root: no object named '{root}'{did_you_mean(root, frames)}", None))
        return root
    candidates = [n for n in children if n not in parent_of]
    if len(candidates) == 1:
        return candidates[0]
    if len(candidates) > 1:
        listing = ", ".join(candidates)
        notes = [Note(frames[c].frame.pos, f"'{c}' could be the root") for c in candidates]
        diags.add(
            error(
                f"several objects could be the root: {listing}; choose one with --root",
                None,
                *notes,
            )
        )
        return candidates[0]
    if not children and not parent_of:
        user = [n for n, rf in frames.items() if not rf.frame.from_prelude]
        kinds = {p for rf in frames.values() for p in rf.parents}
        singles = [n for n in user if n not in kinds]
        if len(singles) == 1:
            return singles[0]
        message = "no robot found: no object has children (name the root with --root)"
        if not user:
            message = "empty program: it defines no objects"
        diags.add(error(message, None))
        return ""
    return next(iter(children))  # every object has a parent: a cycle, reported below


def _check_cycles(frames, parent_of, children, diags: Diagnostics) -> None:
    reached = set(_depth_first_all([n for n in children if n not in parent_of], children))
    reported: set[str] = set()
    for start in parent_of:
        if start in reached or start in reported:
            continue
        path, node = [], start
        while node not in path and node in parent_of:
            path.append(node)
            node = parent_of[node][0]
        if node in path:
            cycle = path[path.index(node) :]
            reported.update(cycle)
            text = " -> ".join([*reversed(cycle), cycle[-1]])
            diags.add(error(f"cycle in the tree: {text}", parent_of[cycle[0]][1]))


def _depth_first(root: str, children: dict[str, list[str]]) -> list[str]:
    return _depth_first_all([root], children)


def _depth_first_all(roots: list[str], children: dict[str, list[str]]) -> list[str]:
    out: list[str] = []
    seen: set[str] = set()
    stack = list(reversed(roots))
    while stack:  # iterative: a 10,000-link chain needs no recursion limit
        n = stack.pop()
        if n in seen:
            continue
        seen.add(n)
        out.append(n)
        stack.extend(reversed(children.get(n, ())))
    return out


# -- slot values with type checks ---------------------------------------------------


class _SlotReader:
    """Typed reads of slots; each failure becomes one diagnostic and a default."""

    def __init__(self, ev: Evaluator, diags: Diagnostics) -> None:
        self.ev = ev
        self.diags = diags
        self._reported: set[int] = set()

    def report(self, diag: Diagnostic) -> None:
        key = hash((diag.message, diag.pos))
        if key not in self._reported:
            self._reported.add(key)
            self.diags.add(diag)

    def raw(self, obj: str, slot: str) -> Value | None:
        if not self.ev.has(obj, slot):
            return None
        try:
            return self.ev.value(obj, slot)
        except EvalFailure as exc:
            self.report(exc.diagnostic)
            return None

    def bad(self, obj: str, slot: str, message: str) -> None:
        sd = self.ev.slot_def(obj, slot)
        notes = []
        if sd is not None and sd.frame != obj:
            notes.append(
                Note(self.ev.frames[obj].frame.pos, f"inherited by '{obj}' from '{sd.frame}'")
            )
        self.report(error(message, sd.value.pos if sd else None, *notes))

    def number(self, obj: str, slot: str, default: float) -> float:
        v = self.raw(obj, slot)
        if v is None or v == NIL:
            return default
        if not is_number(v):
            self.bad(obj, slot, f"'{slot}' of '{obj}' must be a number, got {to_lisp(v)}")
            return default
        return float(v)

    def point(self, obj: str, slot: str) -> Point:
        v = self.raw(obj, slot)
        if v is None or v == NIL:
            return (0.0, 0.0, 0.0)
        if isinstance(v, tuple) and len(v) in (2, 3) and all(is_number(c) for c in v):
            return (float(v[0]), float(v[1]), float(v[2]) if len(v) == 3 else 0.0)
        self.bad(obj, slot, f"'{slot}' of '{obj}' must be a point (x y z), got {to_lisp(v)}")
        return (0.0, 0.0, 0.0)

    def numbers(self, obj: str, slot: str, n: tuple[int, ...]) -> tuple[float, ...] | None:
        v = self.raw(obj, slot)
        if v is None:
            return None
        if isinstance(v, tuple) and len(v) in n and all(is_number(c) for c in v):
            return tuple(float(c) for c in v)
        counts = " or ".join(str(k) for k in n)
        self.bad(
            obj, slot, f"'{slot}' of '{obj}' must be a list of {counts} numbers, got {to_lisp(v)}"
        )
        return None


KNOWN_SLOTS = (
    "model_point",
    "local_point",
    "rotatex",
    "rotatey",
    "rotatez",
    "joint",
    "axis",
    "limits",
    "draw",
    "color",
    "velocity",
    "effort",
    "density",
    "mass",
    "inertia",
    "com",
    "collision",
    "mimic",
    *STRUCTURAL_SLOTS,
)


def _evaluate_all(rf: ResolvedFrame, reader: _SlotReader) -> None:
    """Evaluate every slot an object sees, so `check` reports errors in any of them."""
    for slot in rf.slots:
        if slot not in STRUCTURAL_SLOTS:
            reader.raw(rf.name, slot)
    for slot, sd in rf.frame.slots.items():  # a misspelt placement slot is silently ignored
        if slot not in KNOWN_SLOTS:
            close = difflib.get_close_matches(slot, KNOWN_SLOTS, n=1, cutoff=0.85)
            if close:
                reader.report(
                    warning(
                        f"slot '{slot}' of '{rf.name}' looks like a misspelling of "
                        f"'{close[0]}', which robosim reads",
                        sd.pos,
                    )
                )


def _link(obj: str, rf: ResolvedFrame, reader: _SlotReader) -> LinkSpec:
    primitives: tuple[Primitive, ...] = ()
    v = reader.raw(obj, "draw")
    drawn_ok = v is not None or not reader.ev.has(obj, "draw")
    if v is not None and v != NIL:
        prims = drawing_primitives(v)
        if prims is None:
            sd = reader.ev.slot_def(obj, "draw")
            hint = ""
            if isinstance(sd.value, Lst) and sd.value.items and isinstance(sd.value.items[0], Sym):
                head = sd.value.items[0].name
                if head not in FUNCTION_NAMES:
                    hint = did_you_mean(head, ["command", "mesh", "progn"])
            reader.bad(
                obj,
                "draw",
                f"'draw' of '{obj}' must give (command ...) or (mesh ...) calls, "
                f"got {to_lisp(v)}{hint}",
            )
            drawn_ok = False
        else:
            primitives = tuple(prims)
    rgba = None
    color = reader.numbers(obj, "color", (3, 4))
    if color is not None:
        rgba = _rgba(obj, color, reader)
    local_point = reader.point(obj, "local_point")
    inertial = link_inertial(obj, primitives, local_point, reader, drawn_ok)
    collisions = link_collisions(obj, primitives, reader)
    return LinkSpec(obj, rf.frame.pos, local_point, primitives, rgba, inertial, collisions)


def _rgba(obj: str, c: tuple[float, ...], reader: _SlotReader):
    rgb, alpha = c[:3], c[3] if len(c) == 4 else 1.0
    if any(x > 1 for x in rgb):  # 0..255, as colour pickers give them; alpha stays 0..1
        rgb = tuple(x / 255.0 for x in rgb)
    if any(not 0 <= x <= 1 for x in (*rgb, alpha)):
        reader.bad(
            obj, "color", f"'color' of '{obj}' needs r g b in 0..1 (or 0..255) and alpha in 0..1"
        )
        return None
    return (*rgb, alpha)


def _rotation(obj: str, reader: _SlotReader) -> Point:
    return tuple(
        math.radians(reader.number(obj, s, 0.0)) for s in ("rotatex", "rotatey", "rotatez")
    )


def _base_joint(root: str, reader: _SlotReader, names: set[str]) -> JointSpec | None:
    xyz = reader.point(root, "model_point")
    rpy = _rotation(root, reader)
    if not any(xyz) and not any(rpy):
        return None
    world = WORLD_LINK if WORLD_LINK not in names else f"{WORLD_LINK}_"
    return JointSpec(
        f"{world}_to_{root}",
        "fixed",
        world,
        root,
        xyz,
        rpy,
        (0.0, 0.0, 1.0),
        0.0,
        0.0,
        0.0,
        0.0,
        None,
    )


def _joint(obj: str, parent: str, reader: _SlotReader) -> JointSpec:
    mp = reader.point(obj, "model_point")
    lp_parent = reader.point(parent, "local_point")
    xyz = (mp[0] - lp_parent[0], mp[1] - lp_parent[1], mp[2] - lp_parent[2])
    jtype = "revolute"
    v = reader.raw(obj, "joint")
    if v is not None:
        name = v.name if isinstance(v, Symbol) else v if isinstance(v, str) else None
        if name in JOINT_TYPES:
            jtype = name
        else:
            choices = ", ".join(JOINT_TYPES)
            hint = did_you_mean(name, JOINT_TYPES) if name else ""
            reader.bad(obj, "joint", f"unknown joint type {to_lisp(v)}{hint}; use one of {choices}")
    axis = (0.0, 0.0, 1.0)
    a = reader.numbers(obj, "axis", (3,)) if jtype != "fixed" else None
    if a is not None:
        norm = math.sqrt(sum(x * x for x in a))
        if norm < 1e-12:
            reader.bad(obj, "axis", f"'axis' of '{obj}' is zero; a joint needs a direction")
        else:
            axis = (a[0] / norm, a[1] / norm, a[2] / norm)
    lower, upper = _limits(obj, jtype, reader)
    velocity = reader.number(obj, "velocity", DEFAULT_VELOCITY)
    effort = reader.number(obj, "effort", DEFAULT_EFFORT)
    for slot, value in (("velocity", velocity), ("effort", effort)):
        if value <= 0:
            reader.bad(obj, slot, f"'{slot}' of '{obj}' must be positive, got {value:g}")
    sd = reader.ev.slot_def(obj, "joint")
    pos = sd.pos if sd else reader.ev.frames[obj].frame.pos
    return JointSpec(
        obj,
        jtype,
        parent,
        obj,
        xyz,
        _rotation(obj, reader),
        axis,
        lower,
        upper,
        velocity,
        effort,
        pos,
    )


def _limits(obj: str, jtype: str, reader: _SlotReader) -> tuple[float, float]:
    if jtype in ("fixed", "continuous"):
        sd = reader.ev.slot_def(obj, "limits")
        if sd is not None and sd.frame == obj:  # inherited limits are a template's business
            reader.report(
                warning(
                    f"'{obj}' is a {jtype} joint: its limits are ignored"
                    + (
                        " (use (joint revolute) for a limited rotation)"
                        if jtype == "continuous"
                        else ""
                    ),
                    sd.value.pos,
                )
            )
        return (0.0, 0.0)
    lim = reader.numbers(obj, "limits", (2,))
    if lim is None:
        if jtype == "prismatic":
            if not reader.ev.has(obj, "limits"):
                reader.report(
                    error(
                        f"prismatic joint '{obj}' needs (limits (lo hi)) in length units",
                        reader.ev.frames[obj].frame.pos,
                    )
                )
            return (0.0, 0.0)
        lim = DEFAULT_LIMITS_DEG
    lo, hi = lim
    if lo > hi:
        reader.bad(obj, "limits", f"'limits' of '{obj}' are reversed: {lo:g} > {hi:g}")
    elif lo == hi:
        sd = reader.ev.slot_def(obj, "limits")
        reader.report(
            warning(f"limits ({lo:g} {hi:g}) lock '{obj}'; write (joint fixed)", sd.value.pos)
        )
    elif not lo <= 0 <= hi:
        sd = reader.ev.slot_def(obj, "limits")
        reader.report(
            warning(
                f"q = 0 (the pose the file describes) is outside the limits of '{obj}' "
                f"({lo:g} {hi:g})",
                sd.value.pos,
            )
        )
    if jtype == "revolute":
        return (math.radians(lo), math.radians(hi))
    return (lo, hi)
