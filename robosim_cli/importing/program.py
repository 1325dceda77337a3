"""The import, end to end: a URDF source -> program text and what it holds."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from ..errors import (
    CompileError,
    Diagnostic,
    InputError,
    Pos,
    error,
    escaped,
    has_control,
    visible,
    warning,
)
from ..language.provenance import marker_line
from ..sources.source import RobotSource
from .balls import merge_balls
from .factoring import Frame, factor
from .mimics import dangling_mimics
from .reading import UrdfRobot, read_urdf
from .slots import (
    MeshNames,
    joint_slots,
    link_slots,
    loop_slots,
    name_text,
    own_colours,
    shape_text,
    string_text,
)

SLOT_ORDER = (
    "a-kind-of",
    "robot_name",
    "joint_name",
    "joint",
    "model_point",
    "rotatex",
    "rotatey",
    "rotatez",
    "axis",
    "limits",
    "velocity",
    "effort",
    "damping",
    "friction",
    "mimic",
    "driven",
    "closes",
    "close_joint",
    "close_axis",
    "draw",
    "collision",
    "color",
    "inertial",
    "children",
)


@dataclass
class ImportResult:
    text: str
    warnings: list[Diagnostic]
    links: int
    joints: int
    frames: int  # frames made for repeated parts
    inheriting: int  # objects that name a frame in a-kind-of
    meshes: list[Path]  # the mesh files the URDF names (inputs: never an output)
    seconds: float = 0.0


def _ordered(slots: dict[str, str]) -> list[tuple[str, str]]:
    # a frame's parameters (mirror_x, side) right after a-kind-of, by name
    return sorted(
        slots.items(),
        key=lambda kv: (SLOT_ORDER.index(kv[0]), "") if kv[0] in SLOT_ORDER else (0.5, kv[0]),
    )


def _object(name: str, slots: dict[str, str]) -> str:
    lines = [f"({name_text(name)}"]
    lines += [f"  ({slot} {text})" for slot, text in _ordered(slots)]
    return "\n".join(lines) + ")"


def _assemble(
    head: list[str], frames: list[Frame], objects: dict[str, dict[str, str]], order: list[str]
) -> tuple[str, dict[int, tuple[str, str]]]:
    """The program text, and the object and slot of each line of an object."""
    parts = list(head)
    if frames:
        parts.append("; Frames of the parts that repeat (the objects name them in a-kind-of).")
        parts += [_object(f.name, f.slots) for f in frames]
        parts.append("; The robot, depth first from its root.")
    at: dict[int, tuple[str, str]] = {}
    line = sum(p.count("\n") + 2 for p in parts) + 1  # the first object's first line
    for name in order:
        at[line] = (name, "")
        line += _object(name, {}).count("\n") + 1  # a name may hold a newline
        for slot, text in _ordered(objects[name]):
            for k in range(f"  ({slot} {text})".count("\n") + 1):
                at[line + k] = (name, slot)
            line += text.count("\n") + 1
        parts.append(_object(name, objects[name]))
        line += 1  # the blank line between objects
    return "\n\n".join(parts) + "\n", at


def _compile_errors(text: str, path: Path) -> list[Diagnostic]:
    from ..model.compile import compile_file

    try:
        compile_file(path, out_dir=path.parent, text=text)
    except CompileError as exc:
        return [d for d in exc.diagnostics() if d.severity == "error"]
    except InputError as exc:
        return exc.diagnostics()
    return []


JOINT_SLOTS = frozenset(
    "joint_name joint model_point rotatex rotatey rotatez axis limits velocity effort "
    "damping friction mimic".split()
)


def _at_urdf(
    d: Diagnostic,
    at: dict[int, tuple[str, str]],
    robot: UrdfRobot,
    meshes: MeshNames,
) -> Diagnostic:
    """A compile error of the flat program, at the URDF element its slot came from."""
    if d.pos is None or d.pos.line not in at:
        return error(
            f"cannot be imported: {d.message}", Pos.of_file(robot.links[robot.root].pos.file)
        )
    name, slot = at[d.pos.line]
    link = robot.links[name]
    # the program's object is the link, with the joint that moves it
    joint = robot.joints.get(name)
    what = f"link {name!r}" + (f" and joint {joint.name!r}" if joint is not None else "")
    message = f"cannot be imported ({what}): {d.message}"
    where: Pos | None = link.pos
    if slot in JOINT_SLOTS and name in robot.joints:
        where = robot.joints[name].pos
    elif slot == "inertial":
        where = link.inertial_pos or link.pos
    elif slot == "color":
        where = next((v.pos for v in link.visuals if v.rgba is not None), link.pos)
    elif slot in ("draw", "collision"):
        shapes = link.visuals if slot == "draw" else link.collisions
        col = len(f"  ({slot} ") + 1 + (len("(progn ") if len(shapes) > 1 else 0)
        for shape in shapes:  # the shape whose text holds the column
            end = col + len(shape_text(shape, meshes, slot == "draw" and own_colours(link)))
            if col <= d.pos.col < end or shape is shapes[-1]:
                where = shape.pos or link.pos
                break
            col = end + 1
    return error(message, where)


def import_urdf(src: RobotSource, out_dir: Path, flat: bool = False) -> ImportResult:
    """The frame program of a URDF source; mesh paths relative to `out_dir`."""
    start = time.perf_counter()
    robot = merge_balls(src, robot=read_urdf(src))  # a <robosim:ball>: (joint ball)
    warnings = [*robot.warnings, *dangling_mimics(robot.joints)]
    order: list[str] = []
    stack = [robot.root]
    while stack:
        n = stack.pop()
        order.append(n)
        stack.extend(reversed(robot.children.get(n, [])))
    paths = [
        s.geometry.path
        for link in robot.links.values()
        for s in (*link.visuals, *link.collisions)
        if s.geometry.path is not None
    ]
    meshes = MeshNames(
        out_dir, paths, set(robot.links) | {"world"}, share=not flat and len(robot.links) > 1
    )
    objects = _objects(robot, order, meshes, warnings)
    full = {name: dict(slots) for name, slots in objects.items()}
    taken = set(objects) | {"world", meshes.object}
    frames: list[Frame] = [] if flat else factor(objects, taken)
    head = _head(src, robot, meshes)
    text, _ = _assemble(head, frames, objects, order)
    # what the language cannot say (a mimic of a mimic, reversed limits, a flat box)
    # is refused at the URDF's element, before anything is written
    check = out_dir / "imported.lsp"  # read as if there: mesh names are relative to it
    if _compile_errors(text, check):
        flat_text, at = _assemble(head, [], full, order)
        errors = _compile_errors(flat_text, check)
        if errors:
            raise CompileError([_at_urdf(d, at, robot, meshes) for d in errors])
        warnings.append(  # the factoring's fault, not the URDF's
            warning(
                "the factored program did not compile (a robosim bug: please report it); "
                "the program is written flat",
                Pos.of_file(robot.links[robot.root].pos.file),
            )
        )
        text, frames, objects = flat_text, [], full
    inheriting = sum("a-kind-of" in slots for slots in objects.values())
    return ImportResult(
        text,
        warnings,
        len(order),
        len(robot.joints),
        len(frames),
        inheriting,
        paths,
        time.perf_counter() - start,
    )


def _objects(
    robot: UrdfRobot, order: list[str], meshes: MeshNames, warnings: list[Diagnostic]
) -> dict[str, dict[str, str]]:
    """Each link's object, in `order`: its slots and its joint's; what they leave
    out is added to `warnings`."""
    objects: dict[str, dict[str, str]] = {}
    by_name = {j.name: j for j in robot.joints.values()}
    for name in order:
        link = robot.links[name]
        slots = link_slots(link, meshes)
        if name in robot.joints:
            slots = {**joint_slots(robot.joints[name], by_name), **slots}
        kids = robot.children.get(name)
        if kids:
            slots["children"] = "(" + " ".join(name_text(k) for k in kids) + ")"
        objects[name] = slots
    axes = {j.child: j.axis for j in robot.joints.values() if j.type != "fixed"}
    joint_child = {j.name: j.child for j in robot.joints.values()}
    for name, slots in loop_slots(robot.loops, axes, joint_child).items():
        objects[name].update(slots)
    if not has_control(robot.name):  # <robot name>: the compiled URDF's, whatever the file
        objects[robot.root]["robot_name"] = name_text(robot.name)
    else:
        warnings.append(
            warning(
                f"the robot's name '{escaped(robot.name)}' cannot be a program name; the "
                "compiled URDF takes the program's file name",
                robot.links[robot.root].pos,
            )
        )
    return objects


def _head(src: RobotSource, robot: UrdfRobot, meshes: MeshNames) -> list[str]:
    """The program's first parts: its header comment and the mesh folder's object."""
    label = f'"{visible(robot.name)}"'  # a comment line: no newline in it
    if src.path is not None:  # compile refuses to write over the URDF this line names
        that = "xacro file" if src.listing is not None else "URDF"
        header = [
            marker_line(src.path, src.args),
            f"; robot {label}: `robosim compile` will not write over that {that}; compile",
            "; this program with -o OTHER.urdf (or delete the line above to allow it).",
        ]
    else:
        header = [f"; robot {label}: imported by robosim import from {visible(src.name)}"]
    head = ["\n".join(header)]
    if meshes.object:
        head.append(f"({meshes.object}\n  (dir {string_text(meshes.folder)}))  ; the mesh folder")
    return head
