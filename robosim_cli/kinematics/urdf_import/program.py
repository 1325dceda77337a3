"""The import, end to end: a URDF source -> program text and what it holds."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from ...errors import Diagnostic, warning
from ...language.provenance import marker_line
from ..sources import RobotSource
from .factoring import Frame, factor
from .reading import read_urdf
from .slots import MeshNames, joint_slots, link_slots, name_text, string_text

SLOT_ORDER = (
    "a-kind-of",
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


def _object(name: str, slots: dict[str, str]) -> str:
    # a frame's parameters (mirror_x, side) right after a-kind-of
    ordered = sorted(
        slots.items(),
        key=lambda kv: SLOT_ORDER.index(kv[0]) if kv[0] in SLOT_ORDER else 0.5,
    )
    lines = [f"({name_text(name)}"]
    lines += [f"  ({slot} {text})" for slot, text in ordered]
    return "\n".join(lines) + ")"


def import_urdf(src: RobotSource, out_dir: Path, flat: bool = False) -> ImportResult:
    """The frame program of a URDF source; mesh paths relative to `out_dir`."""
    start = time.perf_counter()
    robot = read_urdf(src)
    warnings = list(robot.warnings)
    order: list[str] = []
    stack = [robot.root]
    while stack:
        n = stack.pop()
        order.append(n)
        stack.extend(reversed(robot.children.get(n, [])))
    objects: dict[str, dict[str, str]] = {}
    by_name = {j.name: j for j in robot.joints.values()}
    paths = [
        s.geometry.path
        for link in robot.links.values()
        for s in (*link.visuals, *link.collisions)
        if s.geometry.path is not None
    ]
    meshes = MeshNames(
        out_dir, paths, set(robot.links) | {"world"}, share=not flat and len(robot.links) > 1
    )
    for name in order:
        link = robot.links[name]
        slots, notes = link_slots(link, meshes)
        warnings += [warning(n, where or link.pos) for n, where in notes]
        if name in robot.joints:
            slots = {**joint_slots(robot.joints[name], by_name), **slots}
        kids = robot.children.get(name)
        if kids:
            slots["children"] = "(" + " ".join(name_text(k) for k in kids) + ")"
        objects[name] = slots
    taken = set(objects) | {"world", meshes.object}
    frames: list[Frame] = [] if flat else factor(objects, taken)
    inheriting = sum("a-kind-of" in slots for slots in objects.values())
    if src.path is not None:  # compile refuses to write over the URDF this line names
        header = [
            marker_line(src.path),
            f"; {robot.name}: `robosim compile` will not write over that URDF; compile",
            "; this program with -o OTHER.urdf (or delete the line above to allow it).",
        ]
    else:
        header = [f"; {robot.name}: imported by robosim import from {src.name}"]
    parts = ["\n".join(header)]
    if meshes.object:
        parts.append(f"({meshes.object}\n  (dir {string_text(meshes.folder)}))  ; the mesh folder")
    if frames:
        parts.append("; Frames of the parts that repeat (the objects name them in a-kind-of).")
        parts += [_object(f.name, f.slots) for f in frames]
        parts.append("; The robot, depth first from its root.")
    parts += [_object(n, objects[n]) for n in order]
    text = "\n\n".join(parts) + "\n"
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
