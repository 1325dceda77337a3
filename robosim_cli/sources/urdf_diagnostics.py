"""urdfdom's and Pinocchio's reasons as located diagnostics.

urdfdom reports a problem as a chain of sentences, the inner one first:
"joint [j]: limit has no effort", "Could not parse limit element for joint [j]",
"joint xml is not initialized correctly". Each chain becomes one diagnostic,
its first sentence the message and the others notes, at the line of the
element the chain names (the <limit> of joint j, when the sentences name a
limit). Pinocchio's own refusals name no element ("Some components of
min_effort are greater than max_effort"): the joints at fault are found in the
URDF and named, each at its line.
"""

from __future__ import annotations

import math
import re
import sys
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from ..errors import Diagnostic, Note, Pos, UnknownNameError, remember_source
from .urdf_xml import element_positions


@dataclass(frozen=True)
class UrdfText:
    """A URDF to locate messages in: its text, its file (None for one compiled in
    memory, whose lines are nobody's) and a name for messages without a line."""

    text: str
    file: Path | None
    name: str

    @property
    def label(self) -> str:
        return str(self.file) if self.file is not None else self.name


NAMED = re.compile(r"\b(joint|link)s?\s*(?:\[([^\]]*)\]|'([^']*)')", re.IGNORECASE)
BRACKETED = re.compile(r"\[([^\]]+)\]|'([^']+)'")
WORD = re.compile(r"[a-z_]+")

# Sub-elements a sentence may be about, most specific first, by parent tag.
CHILDREN = {
    "joint": (
        "limit",
        "axis",
        "mimic",
        "calibration",
        "dynamics",
        "safety_controller",
        "origin",
        "parent",
        "child",
    ),
    "link": ("inertial", "visual", "collision"),
    "inertial": ("mass", "inertia", "origin"),
    "visual": ("geometry", "material", "origin"),
    "collision": ("geometry", "origin"),
    "geometry": ("mesh", "box", "cylinder", "sphere"),
    "material": ("color", "texture"),
}
ALIASES = {"joint_dynamics": "dynamics", "safety": "safety_controller", "scale": "mesh"}

# Pinocchio's checks of limits that urdfdom lets through: "min_X > max_X" means a
# negative X, which URDF writes as this attribute of this child of a joint.
NEGATIVE = {
    "effort": ("limit", "effort"),
    "velocity": ("limit", "velocity"),
    "dry_friction": ("dynamics", "friction"),
}
MIN_MAX = re.compile(r"Some components of min_(\w+) are greater than max_\1")


class _Where:
    """Elements of the source's URDF by name, and their positions in its file."""

    def __init__(self, source: UrdfText) -> None:
        self.file = source.file
        self.label = source.label
        self.root: ET.Element | None = None
        self.positions: dict[ET.Element, tuple[int, int]] = {}
        try:
            self.root, positions = element_positions(source.text)
        except ET.ParseError:
            return
        if self.file is not None:
            self.positions = positions
            remember_source(str(self.file), source.text)

    def pos(self, element: ET.Element | None) -> Pos | None:
        if element is None or self.file is None or element not in self.positions:
            return None
        line, col = self.positions[element]
        return Pos(str(self.file), line, col)

    def named(self, tag: str, name: str, last: bool = False) -> ET.Element | None:
        if self.root is None:
            return None
        found = [el for el in self.root.findall(tag) if el.get("name") == name]
        return (found[-1] if last else found[0]) if found else None

    def top_of(self, sentence: str) -> ET.Element | None:
        """The robot's <joint> or <link> a sentence names (a duplicate's second one)."""
        last = "not unique" in sentence
        for m in NAMED.finditer(sentence):
            kind, name = m.group(1).lower(), m.group(2) if m.group(2) is not None else m.group(3)
            other = "link" if kind == "joint" else "joint"
            el = self.named(kind, name, last) or self.named(other, name, last)
            if el is not None:
                return el
        for m in BRACKETED.finditer(sentence):
            name = m.group(1) if m.group(1) is not None else m.group(2)
            el = self.named("joint", name, last) or self.named("link", name, last)
            if el is not None:
                return el
        if self.root is not None and re.search(r"\bname given for the robot\b", sentence):
            return self.root
        return None


def _refine(element: ET.Element, text: str) -> ET.Element:
    """The most specific sub-element the text mentions: a joint's <limit> for
    "limit has no effort", a link's <inertial><mass> for "mass [x] is not a float"."""
    words = {ALIASES.get(w, w) for w in WORD.findall(text.lower())}
    while True:
        for tag in CHILDREN.get(element.tag, ()):
            if tag in words and (child := element.find(tag)) is not None:
                element = child
                break
        else:
            return element


def _groups(where: _Where, sentences: Sequence[tuple[str, str]]):
    """Sentences chained by the element they name: an unnamed sentence joins the
    next named one (urdfdom writes the inner reason first), trailing ones the last."""
    groups: list[tuple[ET.Element | None, list[tuple[str, str]]]] = []
    pending: list[tuple[str, str]] = []
    for level, text in sentences:
        top = where.top_of(text)
        if top is None:
            pending.append((level, text))
        elif groups and groups[-1][0] is top and not pending:
            groups[-1][1].append((level, text))
        else:
            groups.append((top, [*pending, (level, text)]))
            pending = []
    if pending:
        if groups:
            groups[-1][1].extend(pending)
        else:
            groups.append((None, pending))
    return groups


def located_groups(
    source: UrdfText,
    sentences: Sequence[tuple[str, str]],
    severity: str | None = None,
    lead: str = "urdfdom: ",
) -> list[Diagnostic]:
    """One diagnostic per chain of sentences, at the element it names (when the
    URDF is a file). `severity` overrides the sentences' own level."""
    where = _Where(source)
    out = []
    for top, chain in _groups(where, sentences):
        level = severity or ("error" if any(lv == "error" for lv, _ in chain) else "warning")
        text = " ".join(t for _, t in chain)
        pos = where.pos(_refine(top, text) if top is not None else None)
        first, *rest = chain
        notes = []
        for _, t in rest:
            own = where.top_of(t)
            note_pos = where.pos(_refine(own, t)) if own is not None else None
            notes.append(Note(note_pos if note_pos != pos else None, t))
        message = first[1] if pos is not None else f"{source.label}: {first[1]}"
        out.append(Diagnostic(level, f"{lead}{message}", pos, tuple(notes)))
    return out


def refusal_diagnostics(
    source: UrdfText, sentences: Sequence[tuple[str, str]], failure: str
) -> list[Diagnostic]:
    """Why Pinocchio refuses the URDF: urdfdom's chains, or the joints at fault for
    a refusal that names none; the first error says Pinocchio cannot load it."""
    lead = "Pinocchio cannot load this URDF: "
    if sentences:
        diags = located_groups(source, sentences, lead="")
    else:
        diags = _negative_limits(source, failure)
    if not diags:
        return [Diagnostic("error", f"{source.label}: {lead}{failure}")]
    k = next((i for i, d in enumerate(diags) if d.severity == "error"), None)
    if k is None:  # only warnings from urdfdom: Pinocchio's own message is the error
        return [*diags, Diagnostic("error", f"{source.label}: {lead}{failure}")]
    d = diags[k]
    diags[k] = Diagnostic(d.severity, f"{lead}{d.message}", d.pos, d.notes)
    return diags


def _negative_limits(source: UrdfText, failure: str) -> list[Diagnostic]:
    m = MIN_MAX.search(failure)
    if m is None or m.group(1) not in NEGATIVE:
        return []
    child_tag, attr = NEGATIVE[m.group(1)]
    where = _Where(source)
    if where.root is None:
        return []
    out = []
    for joint in where.root.findall("joint"):
        child = joint.find(child_tag)
        text = child.get(attr) if child is not None else None
        try:
            value = float(text) if text is not None else 0.0
        except ValueError:
            continue
        if value < 0:
            pos = where.pos(child)
            name = joint.get("name", "")
            message = f"joint '{name}': negative {attr} {text} (Pinocchio: {failure})"
            out.append(Diagnostic("error", message if pos else f"{source.label}: {message}", pos))
    return out


# -- robosim's own checks of a URDF's joints ------------------------------------------------

MOVING = ("revolute", "continuous", "prismatic")  # the joints whose <axis> is read


def _joint_children(source: UrdfText, tag: str):
    """(joint element, its `tag` child) of every joint that has one, in file order,
    from the fast parse; None when the XML cannot be read (urdfdom says why)."""
    from .urdf_xml import urdf_root

    try:
        root = urdf_root(source.text)
    except ET.ParseError:
        return
    for k, joint in enumerate(root.findall("joint")):
        child = joint.find(tag)
        if child is not None:
            yield k, joint, child


def _pos_at(where: _Where, k: int, tag: str) -> Pos | None:
    """Where the `tag` child of the k-th <joint> is (the same element in the
    located parse), when the URDF is a file."""
    joint = where.root.findall("joint")[k] if where.root is not None else None
    return where.pos(joint.find(tag) if joint is not None else None)


def _at(where: _Where, k: int, tag: str, message: str, severity: str) -> Diagnostic:
    """A diagnostic at the `tag` child of the k-th <joint>, or at the file when
    there is no line."""
    pos = _pos_at(where, k, tag)
    return Diagnostic(severity, message if pos else f"{where.label}: {message}", pos)


def axis_errors(source: UrdfText) -> list[Diagnostic]:
    """An error for each revolute, continuous or prismatic joint whose <axis> gives
    no direction: no xyz at all or an empty one (urdfdom then leaves the axis
    0 0 0; only a joint without <axis> turns about 1 0 0), zero, not finite (nan,
    inf, 1e999) or too short to normalise (its length squared underflows).
    Pinocchio would take a zero axis silently and move nothing. Axes that are not
    three numbers are left to urdfdom's message."""
    found = []
    for k, joint, axis in _joint_children(source, "axis"):
        if joint.get("type") not in MOVING:
            continue
        text = axis.get("xyz")
        name = joint.get("name", "")
        if text is None or not text.split():
            why = (
                "urdfdom reads it as a zero axis, and the joint would move nothing"
                if text is None
                else f'its xyz="{text}" gives no numbers'
            )
            found.append(
                (
                    k,
                    f"joint '{name}' has an <axis> without xyz: {why}; give the direction "
                    'it turns about or slides along, e.g. <axis xyz="0 0 1"/> (a joint '
                    "without an <axis> element turns about x, 1 0 0)",
                )
            )
            continue
        try:
            xyz = [float(v) for v in text.split()]
        except ValueError:
            continue
        if len(xyz) != 3:
            continue
        if not all(math.isfinite(v) for v in xyz):
            why = f'an axis that is not a finite number (xyz="{text}")'
        elif not any(xyz):
            why = (
                f'a zero axis (xyz="{text}"): give the direction it turns about or '
                'slides along, e.g. xyz="0 0 1"'
            )
        elif math.fsum(v * v for v in xyz) < sys.float_info.min:
            why = f'an axis too short to give a direction (xyz="{text}"): scale it up'
        else:
            continue
        found.append((k, f"joint '{name}' has {why}"))
    if not found:
        return []
    where = _Where(source)
    return [_at(where, k, "axis", message, "error") for k, message in found]


def reversed_limit_warnings(source: UrdfText) -> list[Diagnostic]:
    """A warning at the <limit> of each revolute or prismatic joint (mimics aside,
    they take no value) whose limits are reversed: no value is within them, and
    the home value every command uses where none is given (0, Pinocchio's
    neutral) is outside them too. Said once, when the robot loads."""
    found = []
    for k, joint, limit in _joint_children(source, "limit"):
        kind = joint.get("type")
        if kind not in ("revolute", "prismatic") or joint.find("mimic") is not None:
            continue
        try:
            lower, upper = float(limit.get("lower", "0")), float(limit.get("upper", "0"))
        except ValueError:
            continue
        if not lower > upper:
            continue
        # In the file's own words and units (rad or m), as import says it.
        unit = "rad" if kind == "revolute" else "m"
        found.append(
            (
                k,
                f"joint '{joint.get('name', '')}' has lower {lower:g} {unit} > upper "
                f"{upper:g} {unit}: its limits are reversed, so no value is within them; "
                "values for it are refused unless --no-limits, and where none is given it "
                f"stays at home, 0 {unit}, outside them",
            )
        )
    if not found:
        return []
    where = _Where(source)
    return [_at(where, k, "limit", message, "warning") for k, message in found]


def planar_axis_warnings(source: UrdfText) -> list[Diagnostic]:
    """A warning at the <axis> of each planar joint whose axis (the plane's normal
    in URDF) is not +z: Pinocchio's planar joint always moves in the x-y plane of
    the joint frame, so such a joint moves in another plane than the URDF says."""
    found = []
    for k, joint, axis in _joint_children(source, "axis"):
        if joint.get("type") != "planar":
            continue
        try:
            xyz = [float(v) for v in axis.get("xyz", "1 0 0").split()]
        except ValueError:
            continue
        if len(xyz) == 3 and xyz[0] == xyz[1] == 0 and xyz[2] > 0:
            continue
        found.append(
            (
                k,
                f"planar joint '{joint.get('name', '')}' has axis {axis.get('xyz')!r}: "
                "Pinocchio (and so robosim) moves a planar joint in the x-y plane of its "
                'frame whatever its axis; for another plane, give it xyz="0 0 1" and turn '
                "the joint's <origin> so that its z is the plane's normal",
            )
        )
    if not found:
        return []
    where = _Where(source)
    return [_at(where, k, "axis", message, "warning") for k, message in found]


NOT_MOVING = ("fixed", "floating", "planar")  # URDF's joints that take no one value
ONE_VALUE = "a mimic follows a revolute, continuous or prismatic joint"


def mimic_diagnostics(source: UrdfText, shipped: bool = False) -> list[Diagnostic]:
    """What is wrong with the URDF's <mimic> elements, at each one. Errors, for
    what no command can follow: a mimic on a floating or planar joint, of itself,
    or of a floating or planar joint; a cycle of mimics (j1 mimics j2, j2 mimics
    j1), once, at its first <mimic> in the file with notes at the others.
    Warnings, the same for every URDF, for what Pinocchio loads (reading no mimic)
    and every command goes past: a mimic of no joint of the robot (with the joints
    that can drive, moving and no mimics, closest first), of an empty name or of a
    fixed joint is ignored, the joint moving on its own (alex_psyonic_hands'
    fingers); a mimic on a fixed joint is ignored, silently for a robot of
    example-robot-data (`shipped`: its user cannot edit it; talos_reduced's
    grippers). Chains are followed (check says more, in `urdf_physics`). A <mimic>
    without joint attribute, or numbers that are not numbers, are urdfdom's."""
    from .urdf_xml import urdf_root

    if "<mimic" not in source.text:
        return []
    try:
        joints = urdf_root(source.text).findall("joint")
    except ET.ParseError:
        return []
    kinds: dict[str, str] = {}
    for joint in joints:
        kinds.setdefault(joint.get("name", ""), joint.get("type", ""))
    mimicking = {j.get("name", "") for j in joints if j.find("mimic") is not None}
    drivers = [n for n, t in kinds.items() if t in MOVING and n not in mimicking]
    found: list[tuple[int, str, str, tuple[tuple[int, str], ...]]] = []
    follows: dict[str, tuple[int, str]] = {}  # follower -> (its joint's index, driver)
    for k, joint in enumerate(joints):
        mimic = joint.find("mimic")
        other = mimic.get("joint") if mimic is not None else None
        name, kind = joint.get("name", ""), joint.get("type", "")
        if other is None or (kind not in MOVING and kind not in NOT_MOVING):
            continue  # urdfdom's message (no joint attribute, an unknown type)
        others = [d for d in drivers if d != name]
        problem = _mimic_problem(name, kind, other, kinds, others, shipped)
        if problem is not None:
            found.append((k, *problem, ()))
        elif kind in MOVING and kinds.get(other) in MOVING:
            follows[name] = (k, other)
    found += _mimic_cycles(follows)
    if not found:
        return []
    where = _Where(source)
    out = []
    for k, severity, message, notes in sorted(found):
        d = _at(where, k, "mimic", message, severity)
        located = tuple(Note(_pos_at(where, j, "mimic"), text) for j, text in notes)
        out.append(Diagnostic(d.severity, d.message, d.pos, located))
    return out


IGNORED = (
    "; the <mimic> is ignored, and '{name}' moves on its own, as Pinocchio loads it (by "
    "default; buildModelFromUrdf(..., mimic=True) refuses the file) and as import takes it"
)


def _mimic_problem(
    name: str, kind: str, other: str, kinds: dict[str, str], drivers: list[str], shipped: bool
) -> tuple[str, str] | None:
    """(severity, message) of what is wrong with joint `name` (of type `kind`) mimicking
    `other`; None when nothing is, or nothing is said (see `mimic_diagnostics`).
    `drivers`: the joints a mimic can follow, offered for a name that is none."""
    if kind == "fixed":
        if shipped:
            return None
        return "warning", (
            f"joint '{name}' is fixed, and its <mimic> of '{other}' is ignored: "
            f"{ONE_VALUE}; remove the <mimic>, or give the joint its type"
        )
    if kind in NOT_MOVING:
        return "error", f"joint '{name}' is {kind} and cannot mimic '{other}': {ONE_VALUE}"
    if other == name:
        return "error", f"joint '{name}' mimics itself: {ONE_VALUE} other than itself"
    if other in kinds and kinds[other] in ("floating", "planar"):
        return "error", f"joint '{name}' mimics '{other}', a {kinds[other]} joint: {ONE_VALUE}"
    if not other:
        listing = UnknownNameError("joint", "", drivers).message.removeprefix("unknown joint ''")
        why = f"joint '{name}' has a <mimic> with an empty joint name{listing}"
    elif other not in kinds:
        why = f"joint '{name}' mimics {UnknownNameError('joint', other, drivers).message}"
    elif kinds[other] == "fixed":
        why = f"joint '{name}' mimics '{other}', a fixed joint: {ONE_VALUE}"
    else:
        return None  # it follows a moving joint, or a driver of no known type: urdfdom's
    return "warning", why + IGNORED.format(name=name)


def _mimic_cycles(follows: dict[str, tuple[int, str]]):
    """One error per cycle of mimics, at the <mimic> of its first joint in file
    order, with a note at each of the others: (joint index, severity, message,
    notes as (joint index, text))."""
    done: set[str] = set()
    out = []
    for start in follows:
        walk: list[str] = []
        name = start
        while name in follows and name not in done and name not in walk:
            walk.append(name)
            name = follows[name][1]
        done.update(walk)
        if name not in walk:
            continue  # the chain ends at a driven joint (or at a cycle already said)
        cycle = walk[walk.index(name) :]
        i = min(range(len(cycle)), key=lambda n: follows[cycle[n]][0])
        cycle = cycle[i:] + cycle[:i]
        first = cycle[0]
        message = (
            f"joint '{first}' mimics '{follows[first][1]}' in a cycle of mimics "
            f"({' -> '.join([*cycle, first])}): no joint in it is driven by a value; "
            "remove one of their <mimic> elements"
        )
        notes = tuple((follows[n][0], f"joint '{n}' mimics '{follows[n][1]}'") for n in cycle[1:])
        out.append((follows[first][0], "error", message, notes))
    return out


def load_warnings(source: UrdfText) -> list[Diagnostic]:
    """robosim's own warnings about a URDF that loads, said once by every command."""
    return reversed_limit_warnings(source) + planar_axis_warnings(source)
