"""The robot the compiler produces: objects + slot values -> links and joints.

`build_robot` walks the tree (structure.py) depth first and makes each object a
link (links.py) and, but for the root, a joint (joints.py); a placed root gets a
fixed joint from a `world` link.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from ..errors import Diagnostic, Diagnostics, warning
from ..language.evaluator import Evaluator
from ..language.objects import ResolvedObject
from .closures import ClosureSpec, closures, driven
from .joints import (
    JointSpec,
    base_joint,
    check_follower_homes,
    joint,
    mimic,
    name_slot,
    renamed,
)
from .links import LinkSpec, evaluate_all, link
from .mesh_files import MeshCache, reference_warning
from .replay import mended, replayed
from .slots import SlotReader
from .structure import structure
from .units import unit_warnings


@dataclass(frozen=True)
class RobotSpec:
    """The robot a program compiles to: its links, joints and closures."""

    name: str  # the program's: names the generated mesh folder
    root: str
    links: tuple[LinkSpec, ...]  # depth first from the root
    joints: tuple[JointSpec, ...]  # one per non-root link, same order; base first if any
    warnings: tuple[Diagnostic, ...] = field(default=())
    urdf_name: str = ""  # <robot name>: the root's (robot_name NAME), else `name`
    closures: tuple[ClosureSpec, ...] = ()  # the loops the tree leaves open (closures.py)

    def joint(self, name: str) -> JointSpec:
        return next(j for j in self.joints if j.name == name)

    def link(self, name: str) -> LinkSpec:
        return next(link for link in self.links if link.name == name)


def _warn_unlinked(
    objects: dict[str, ResolvedObject], linked: set[str], reader: SlotReader
) -> None:
    """An object with geometry that is neither in the tree nor a kind for others is
    left out of the URDF: say so, rather than drop it silently."""
    kinds = {k for ro in objects.values() for k in ro.kinds}
    for name, ro in objects.items():
        if name in linked or name in kinds or ro.definition.from_prelude:
            continue
        if "draw" in ro.slots:
            reader.report(
                warning(
                    f"'{name}' is not part of the robot: no children or parents slot links it "
                    "into the tree, and no object is a kind of it; list it in an object's "
                    f"(children ...) or give it (parents (...))",
                    ro.definition.pos,
                )
            )


def build_robot(
    objects: dict[str, ResolvedObject],
    ev: Evaluator,
    root: str | None = None,
    name: str = "robot",
    file: str = "<program>",
) -> RobotSpec:
    diags = Diagnostics()
    tree = structure(objects, root, diags, file)
    links: list[LinkSpec] = []
    joints: list[JointSpec] = []
    reader = SlotReader(ev, diags)
    meshes = MeshCache()
    # `(robot_name NAME)` on the root: the URDF's <robot name>, else the file's stem
    urdf_name = name_slot(tree.root, "robot_name", reader, name)
    for obj in tree.order:
        own = objects[obj].definition.slots.get("robot_name")
        if obj != tree.root and own is not None:
            reader.report(
                warning(
                    f"'robot_name' of '{obj}' names nothing: it is read on the root "
                    f"object, '{tree.root}', only",
                    own.pos,
                )
            )
        evaluate_all(objects[obj], reader)
        this, fresh = replayed(reader, "link", (obj,), link, obj, reader, meshes)
        if not fresh:  # another object's link: its name and place are this one's
            this = mended(this, name=obj, pos=reader.where(obj))
        if obj == tree.root:
            driven(obj, None, reader)  # the root has no joint to drive: a warning
            base = base_joint(obj, reader, {*objects})
            if base is not None:
                joints.append(base)
                links.append(LinkSpec(name=base.parent, pos=reader.where(obj)))
        else:
            parent = tree.parent_of[obj]
            made, fresh = replayed(reader, "joint", (obj, parent), joint, obj, parent, reader)
            joints.append(made if fresh else renamed(made, obj, parent, reader))
        links.append(this)
    drawn = [p for lk in links for p in (*lk.primitives, *lk.collisions)]
    if (missing := reference_warning(drawn)) is not None:
        reader.report(missing)
    if root is None:  # with --root, the objects outside the chosen subtree are left out on purpose
        _warn_unlinked(objects, set(tree.order), reader)
    # Mimics name other joints of the tree, so they are read once all joints are known.
    # OTHER is an object name first (objects are unique), else a joint name: with
    # joint B moving object A and joint A moving object B, (mimic A) follows joint B.
    movable = {}
    for j in joints:
        if j.movable:
            movable[j.name] = (j.name, j.type, j.child)
    for j in joints:
        if j.movable:
            movable[j.child] = (j.name, j.type, j.child)
    for k, j in enumerate(joints):
        if j.child != tree.root and reader.has(j.child, "mimic"):
            joints[k] = replace(j, mimic=mimic(j.child, reader, movable))
    check_follower_homes(joints, reader)
    axes = {j.child: j.axis for j in joints if j.movable}
    taken = {*(lk.name for lk in links), *(j.name for j in joints)}
    loops = closures(tree.order, axes, taken, reader)
    if not diags.has_errors:
        before = len(diags.items)
        unit_warnings(tree.root, links, joints, reader)
        diags.items[before:] = [
            replace(d, kind="units") if d.severity == "warning" else d for d in diags.items[before:]
        ]
    diags.raise_if_errors()
    return RobotSpec(
        name, tree.root, tuple(links), tuple(joints), tuple(diags.warnings()), urdf_name, loops
    )
