"""Numbers that look like the wrong unit: a program written in millimetres (a robot
hundreds of metres across, weighing tonnes), a prismatic stroke far beyond the
robot, a turning joint's velocity in degrees per second. Each is a warning at the
number, with the fix; `(units_checked (KIND ...))` on that object says the number
is meant and silences that one warning.

The bounds sit well clear of every robot bundled with robosim and in
example-robot-data (the largest is 2.9 m across and 257 kg; the fastest joints
that are not a power-of-ten placeholder turn at 60 rad/s).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..errors import Note, Pos, did_you_mean, warning
from ..language.printer import to_lisp
from ..language.values import NIL, Symbol
from ..primitives import Point, Primitive
from ..primitives.rotation import rotation_matrix
from .joints import JointSpec
from .links import LinkSpec
from .slots import SlotReader

UNIT_KINDS = ("size", "mass", "limits", "velocity")
ROBOT_SIZE_LIMIT = 50.0  # m across at q = 0: a robot in millimetres or centimetres
MILLIMETRE_SIZE = 500.0  # m: a robot of 0.5 m or more in millimetres; below, centimetres too
ROBOT_MASS_LIMIT = 1e5  # kg: 100 tonnes (a mm³ volume at 1000 kg/m³ gives 1e9 times more)
STROKE_LIMIT = 5.0  # m: a prismatic limit beyond this ...
STROKE_RATIO = 10.0  # ... and this many times the robot's size
TURN_SPEED_LIMIT = 75.0  # rad/s (716 turns a minute): above any joint motor's
TURN_SPEED_DEGREES = 1200.0  # up to here, V deg/s is a motor's speed (21 rad/s)
SLIDE_SPEED_LIMIT = 20.0  # m/s
SLIDE_SPEED_MM = 20_000.0  # up to here, V mm/s is an actuator's speed (20 m/s)


def unit_warnings(
    root: str, links: Sequence[LinkSpec], joints: Sequence[JointSpec], reader: SlotReader
) -> None:
    """Report each number of the robot that looks like the wrong unit (see the module)."""
    for link in links:
        if link.name in reader.ev.objects:
            checked(link.name, "", reader)  # a bad (units_checked ...) is said either way
    size, where, what = _size(links, joints)
    mass = sum(link.inertial.mass for link in links if link.inertial is not None)
    heavy = max(links, key=lambda k: k.inertial.mass if k.inertial else 0.0, default=None)
    given = heavy is not None and any(reader.has(heavy.name, s) for s in ("mass", "inertial"))
    too_big = size_slip(size) is not None and where is not None
    if too_big and where is not None and not _silenced(where[0], root, "size", reader):
        weighs = f", and weighs {kg(mass)} kg" if mass_slip(mass) and not given else ""
        _say_size(size, where, what, weighs, reader)
    if mass_slip(mass) and heavy is not None and (given or not too_big):
        if not _silenced(heavy.name, root, "mass", reader):
            _say_mass(mass, heavy, given, reader)
    if not too_big and not mass_slip(mass):  # else said of the robot
        for link in links:
            _density(link, reader)
    for j in joints:
        if j.child not in reader.ev.objects or j.child == root:
            continue
        if j.type == "prismatic" and not too_big and not checked(j.child, "limits", reader):
            _stroke(j, size, reader)
        if (
            j.movable
            and reader.has(j.child, "velocity")
            and not checked(j.child, "velocity", reader)
        ):
            _speed(j, reader)


def checked(obj: str, kind: str, reader: SlotReader) -> bool:
    """Whether `(units_checked (KIND ...))` of `obj` (its own or inherited) names
    `kind`; an unknown kind is an error at the slot."""
    v = reader.raw(obj, "units_checked")
    if v is None or v == NIL:
        return False
    items = v if isinstance(v, tuple) else (v,)
    names = [str(x) for x in items if isinstance(x, (Symbol, str))]
    bad = [x for x in items if not isinstance(x, (Symbol, str)) or str(x) not in UNIT_KINDS]
    if bad:
        first = to_lisp(bad[0])
        hint = did_you_mean(first, UNIT_KINDS) if isinstance(bad[0], (Symbol, str)) else ""
        reader.bad(
            obj,
            "units_checked",
            f"'units_checked' of '{obj}' names {first}{hint}: it takes the warnings it "
            f"silences, of {', '.join(UNIT_KINDS)}",
        )
    return kind in names


def _silenced(obj: str, root: str, kind: str, reader: SlotReader) -> bool:
    """The robot's own size and mass: silenced on the object the warning is at, or on
    the root object (the robot as a whole)."""
    return checked(obj, kind, reader) or (obj != root and checked(root, kind, reader))


CORNERS = [(i, k, m) for i in (0, 1) for k in (0, 1) for m in (0, 1)]
Where = tuple[str, Pos | None, bool]  # (object, position, a mesh file's)


def _size(
    links: Sequence[LinkSpec], joints: Sequence[JointSpec]
) -> tuple[float, Where | None, float]:
    """The robot's size at q = 0 (the diagonal of the box around its joint origins and
    drawings, m), and where its largest single length is written, and that length.
    (Steps and corners repeat along a chain of one template: each is made once.)"""
    frames: dict[str, np.ndarray] = {}
    points: list[np.ndarray] = [np.zeros((1, 3))]
    where: Where | None = None
    biggest = 0.0
    steps: dict[tuple[Point, Point], tuple[np.ndarray, float]] = {}
    for j in joints:
        parent = frames.get(j.parent)
        made = steps.get((j.rpy, j.xyz))
        if made is None:
            step = np.eye(4)
            step[:3, :3], step[:3, 3] = rotation_matrix(j.rpy), j.xyz
            made = steps[(j.rpy, j.xyz)] = (step, math.dist(j.xyz, (0.0, 0.0, 0.0)))
        frames[j.child] = (np.eye(4) if parent is None else parent) @ made[0]
        length = made[1]
        if length > biggest:  # at its model_point (the object, when it has none)
            biggest, where = length, (j.child, None, False)
    if frames:
        points.append(np.array([f[:3, 3] for f in frames.values()]))
    boxes: dict[tuple[int, Point], tuple[np.ndarray, float] | None] = {}
    placed: list[np.ndarray] = []  # each box's frame J, and its corners in J
    corners_in_j: list[np.ndarray] = []
    eye = np.eye(4)
    for link in links:
        frame = frames.get(link.name, eye)
        for p in link.primitives:
            corners = _corners(p, link.local_point, boxes)
            if corners is None:
                continue
            placed.append(frame)
            corners_in_j.append(corners[0])
            if corners[1] > biggest:
                biggest, where = corners[1], (link.name, p.pos, bool(p.input_files()))
    if placed:  # every box moved at once: the same products as one box at a time
        f = np.array(placed)
        moved = np.array(corners_in_j) @ f[:, :3, :3].transpose(0, 2, 1) + f[:, None, :3, 3]
        points.append(moved.reshape(-1, 3))
    cloud = np.concatenate(points)
    return float(np.linalg.norm(cloud.max(axis=0) - cloud.min(axis=0))), where, biggest


def _corners(
    p: Primitive,
    local_point: Point,
    boxes: dict[tuple[int, Point], tuple[np.ndarray, float] | None],
) -> tuple[np.ndarray, float] | None:
    """The corners of `p`'s bounding box in J and its diagonal; None without one."""
    key = (id(p), local_point)  # the links hold every primitive while the boxes live
    if key in boxes:
        return boxes[key]
    box = p.bounds()
    made = None
    if box is not None:
        corners = np.array([[box[i][0], box[k][1], box[m][2]] for i, k, m in CORNERS])
        corners -= np.asarray(local_point, float)
        made = (corners, float(np.linalg.norm(box[1] - box[0])))
    boxes[key] = made
    return made


# -- the rules, on numbers alone (a program's checks and a URDF's, sources/urdf_units) --


def size_slip(size: float) -> tuple[str, str] | None:
    """For a robot `size` m across at q = 0: (the unit it looks like, the fix in
    words), or None when the size is a robot's."""
    if not size > ROBOT_SIZE_LIMIT:
        return None
    if size >= MILLIMETRE_SIZE:
        return "millimetres", "divide the lengths by 1000"
    return "centimetres (or millimetres)", "divide the lengths by 100 (by 1000 for millimetres)"


def mass_slip(mass: float) -> bool:
    """Whether a robot's total mass (kg) looks like grams, or a volume in mm³."""
    return mass > ROBOT_MASS_LIMIT


DENSITY_LIMIT = 50_000.0  # kg/m³: denser than any material (osmium is 22,600)
# kg: a lighter link denser than that is a small placeholder shape with a real mass
# (baxter's 0.55 kg head in a 1 mm sphere, pr2's 0.1 kg in a 1 mm cube), not grams;
# the bundled robots' links over 10 kg are at most 1,400 kg/m³ in their boxes
DENSE_MASS = 10.0


def density_slip(mass: float, volume: float) -> str | None:
    """For a link's `mass` (kg) given in the `volume` (m³) of its own geometry: the
    words for a mass that looks like grams (denser than DENSITY_LIMIT, over
    DENSE_MASS), or None."""
    if not (volume > 0 and mass > DENSE_MASS and mass / volume > DENSITY_LIMIT):
        return None
    return (
        f"mass {mass:.6g} kg in {volume:.3g} m³ is {mass / volume:,.0f} kg/m³, denser than "
        f"any material (osmium is 22,600): looks like grams; mass {mass / 1000:.6g} kg?"
    )


NO_LIMIT = 1e6  # m: a prismatic limit this far is a "no limit" placeholder (Gazebo's 1e16)


def stroke_slip(lower: float, upper: float, size: float) -> float | None:
    """A prismatic joint's reach (m) when its limits look like millimetres or
    centimetres: beyond STROKE_LIMIT and STROKE_RATIO times the robot's `size`;
    None when they fit, when a limit is a placeholder for none (NO_LIMIT or more:
    1000 km, even in millimetres no stroke), or when the robot has no size to
    measure by."""
    reach = max(abs(lower), abs(upper))
    if not (size > 0 and math.isfinite(reach) and reach < NO_LIMIT):
        return None
    return reach if reach > STROKE_LIMIT and reach > STROKE_RATIO * size else None


def speed_slip(jtype: str, v: float) -> tuple[str, float] | None:
    """A joint's velocity `v` that looks like the wrong unit: (what it looks like,
    the value in robosim's unit), or None. A power of ten is URDF's placeholder
    for "no limit", in any unit."""
    if not math.isfinite(v) or _power_of_ten(v):
        return None
    if jtype in ("revolute", "continuous") and TURN_SPEED_LIMIT < v <= TURN_SPEED_DEGREES:
        looks = (
            f"{v:g} rad/s ({v * 60 / math.tau:.0f} turns a minute): looks like degrees per "
            "second; a turning joint's velocity is rad/s"
        )
        return looks, math.radians(v)
    if jtype == "prismatic" and SLIDE_SPEED_LIMIT < v <= SLIDE_SPEED_MM:
        looks = "{v:g} m/s: looks like millimetres per second; a prismatic joint's velocity is m/s"
        return looks.format(v=v), v / 1000
    return None


def _looks_like(size: float) -> tuple[str, str]:
    slip = size_slip(size)
    assert slip is not None  # only said of a size that slipped
    return slip


def _say_size(size: float, where: Where, what: float, weighs: str, reader: SlotReader) -> None:
    obj, pos, mesh = where
    unit, fix = _looks_like(size)
    if mesh:
        fix += ' (a mesh file in millimetres takes a scale: (mesh "part.stl" 0.001))'
    message = (
        f"the robot is {size:.4g} m across at q = 0{weighs}; its largest length, in "
        f"'{obj}', is {what:.4g} m: looks like {unit}: robosim's lengths are metres; "
        f"{fix}, or write (units_checked (size)) on '{obj}' if it is meant"
    )
    if pos is None:
        reader.report(warning(message, reader.value_pos(obj, "model_point")))
        return
    reader.report(warning(message, *_at_user(obj, pos, reader)))


def _at_user(obj: str, pos: Pos, reader: SlotReader) -> tuple[Pos, Note] | tuple[Pos]:
    """Where to say a finding about `pos` in `obj`'s drawing: there, or, when a template
    of the prelude draws it, at the user's slot that gave its largest number (the
    object's definition when none), with a note at the template's drawing."""
    sd = reader.slot_def(obj, "draw")
    template = reader.object(sd.owner).definition if sd is not None else None
    if sd is None or template is None or not template.from_prelude:
        return (pos,)
    if pos.file != template.pos.file:
        return (pos,)  # a place of the user's own (a (mass M), a (density D))
    note = Note(pos, f"in 'draw' of '{obj}', inherited from '{sd.owner}' (the prelude)")
    reads = reader.ev.user_reads(obj, "draw")
    if not reads:
        return reader.where(obj), note
    o, s, _ = max(reads, key=lambda r: _largest(r[2]))
    return reader.value_pos(o, s), note


def _largest(v: object) -> float:
    """The largest magnitude among the numbers of a value (0 with none)."""
    if isinstance(v, tuple):
        return max((_largest(x) for x in v), default=0.0)
    return abs(float(v)) if isinstance(v, (int, float)) and not isinstance(v, bool) else 0.0


def kg(x: float) -> str:
    """A mass to three digits, 1.34e10 rather than 1.34e+10."""
    return f"{x:.3g}".replace("e+0", "e").replace("e+", "e")


def _say_mass(mass: float, heavy: LinkSpec, given: bool, reader: SlotReader) -> None:
    obj = heavy.name
    own = heavy.inertial.mass if heavy.inertial else 0.0
    meshes = [p for p in heavy.primitives if p.input_files()]
    if given:
        slot = "mass" if reader.has(obj, "mass") else "inertial"
        why = "looks like grams: robosim's masses are kg; divide by 1000"
        pos = reader.value_pos(obj, slot)
    elif meshes and not reader.has(obj, "density"):
        name = meshes[0].input_files()[0].name
        why = (
            "its volume at its density gives that: looks like a mesh file in millimetres "
            f'(a volume in mm³ is 1e9 times one in m³): give it a scale, (mesh "{name}" 0.001)'
        )
        pos = meshes[0].pos or reader.value_pos(obj, "draw")
    else:
        slot = "density" if reader.has(obj, "density") else "draw"
        why = (
            "its volume at its density gives that: looks like lengths in millimetres "
            "(a volume in mm³ is 1e9 times one in m³) or a density not in kg/m³; "
            "robosim's lengths are metres and densities kg/m³"
        )
        pos = reader.value_pos(obj, slot)
    message = (
        f"the robot weighs {kg(mass)} kg ('{obj}' {kg(own)} kg): {why}; or write "
        f"(units_checked (mass)) on '{obj}' if it is meant"
    )
    reader.report(warning(message, *_at_user(obj, pos, reader)))


def _density(link: LinkSpec, reader: SlotReader) -> None:
    """A warning at a link's (mass M) that is denser in its drawing than any material."""
    obj = link.name
    if link.inertial is None or obj not in reader.ev.objects:
        return
    slot = next((s for s in ("mass", "inertial") if reader.has(obj, s)), None)
    if slot is None:
        return  # a mass from a density is the robot's mass rule's
    if not link.primitives or any(p.input_files() or p.missing_meshes() for p in link.primitives):
        return  # no drawing, or a mesh's volume (or a mesh not there): not read for this
    solids = [p.mass_properties(1.0, None) for p in link.primitives]  # type: ignore[arg-type]
    volume = sum(m.mass for m in solids if m is not None)
    slip = density_slip(link.inertial.mass, volume)
    if slip is None or checked(obj, "mass", reader):  # the link's own, not the root's
        return
    message = (
        f"'{obj}': {slip} robosim's masses are kg; or write (units_checked (mass)) on "
        f"'{obj}' if it is meant"
    )
    reader.report(warning(message, reader.value_pos(obj, slot)))


def _stroke(j: JointSpec, size: float, reader: SlotReader) -> None:
    reach = stroke_slip(j.lower, j.upper, size)
    if reach is None:
        return
    lo, hi = j.lower, j.upper
    message = (
        f"the limits ({lo:g} {hi:g}) of prismatic joint '{j.child}' reach {reach:g} m, "
        f"beyond {STROKE_RATIO:g} times the robot's size of {size:.3g} m: looks like "
        f"millimetres or centimetres; a prismatic joint's limits are metres: "
        f"(limits ({lo / 1000:g} {hi / 1000:g})) for millimetres, "
        f"(limits ({lo / 100:g} {hi / 100:g})) for centimetres; or write "
        f"(units_checked (limits)) on '{j.child}' if it is meant"
    )
    reader.report(warning(message, reader.value_pos(j.child, "limits")))


def _power_of_ten(v: float) -> bool:
    """100, 1000, 10000: URDF's placeholders for "no limit", in any unit."""
    return v > 0 and 10.0 ** round(math.log10(v)) == v


def _speed(j: JointSpec, reader: SlotReader) -> None:
    slip = speed_slip(j.type, j.velocity)
    if slip is None:
        return
    looks, fixed = slip
    message = (
        f"'velocity' of '{j.child}' is {looks}: (velocity {fixed:.4g}); or write "
        f"(units_checked (velocity)) on '{j.child}' if it is meant"
    )
    reader.report(warning(message, reader.value_pos(j.child, "velocity")))
