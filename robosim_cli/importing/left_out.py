"""What the import leaves out, so that it can say so. The elements it does not
read (a <calibration>, a vendor's tag, the <dynamics> of a fixed joint, which
no URDF reader uses). Also shapes of size 0 (a <box size="0 0 0">, a
<sphere radius="0">): Pinocchio and URDF readers load them, and they draw
nothing. A negative size is an error, as for the commands that draw it."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Callable

from ..errors import Diagnostic, Pos, error, warning
from ..sources.urdf_balls import BALL_TAGS
from .closures import EXTENSION_TAGS

SIZE_ATTRIBUTES = {"box": ("size",), "cylinder": ("radius", "length"), "sphere": ("radius",)}


def empty_shape(shape: ET.Element, size: tuple[float, ...], pos: Pos) -> Diagnostic | None:
    """What is wrong with a shape's size as read: a negative one is an error (as for
    the commands that draw it), a given size of 0 a warning; None when neither."""
    names = SIZE_ATTRIBUTES.get(shape.tag, ())
    attrs = " ".join(f'{a}="{shape.get(a)}"' for a in names)
    if any(v < 0 for v in size):
        return error(f"<{shape.tag} {attrs}>: a size must not be negative", pos)
    given = bool(names) and all(shape.get(a) is not None for a in names)
    if not given or all(v != 0 for v in size):
        return None
    return warning(f"<{shape.tag} {attrs}> has a size of 0 and draws nothing: left out", pos)


# The elements the import reads, by parent; any other (<contact>, <collision_checking>,
# <calibration>, <safety_controller>, a vendor's tag) is left out with a warning, and
# what is inside it is not looked at.
READ = {
    "link": {"visual", "collision", "inertial"},
    "visual": {"origin", "geometry", "material"},
    "collision": {"origin", "geometry", "material"},  # URDF readers ignore its material
    "geometry": {"box", "cylinder", "sphere", "mesh", "capsule"},  # a capsule: an error
    "material": {"color", "texture"},
    "inertial": {"origin", "mass", "inertia"},
    "joint": {"origin", "parent", "child", "axis", "limit", "mimic", "dynamics"},
}
# What a fixed joint has that no URDF reader uses: left out with a warning.
FIXED_UNREAD = {"dynamics"}


def unread(el: ET.Element, found: dict[str, list[ET.Element]]) -> None:
    """The elements below `el` that the import does not read, by tag."""
    known = READ.get(el.tag, set())
    if el.tag == "joint" and el.get("type") == "fixed":
        known = known - FIXED_UNREAD
    for kid in el:
        if kid.tag in known:
            unread(kid, found)
        else:
            key = f"{kid.tag} of a fixed joint" if kid.tag in FIXED_UNREAD else kid.tag
            found.setdefault(key, []).append(kid)


def left_out_text(key: str, n: int) -> str:
    """The warning for `n` things of one kind `unread` found."""
    if key.endswith(" of a fixed joint"):
        tag = key.split()[0]
        return (
            f"{n} <{tag}> of fixed joints left out: a fixed joint does not move, so "
            "its damping and friction act on nothing"
        )
    return f"{n} <{key}> element(s) left out: the language has no form for them"


def left_out_warnings(
    top: ET.Element, textures: list[ET.Element], pos: Callable[[ET.Element], Pos]
) -> list[Diagnostic]:
    """A warning per tag the import leaves out (elements the language has no form
    for, and <texture>s), at its first element."""
    skipped: dict[str, list[ET.Element]] = {}
    for el in top:
        if el.tag not in ("link", "joint", "material", *EXTENSION_TAGS, *BALL_TAGS):  # read
            skipped.setdefault(el.tag, []).append(el)
    for el in top:
        if el.tag in ("link", "joint"):
            unread(el, skipped)
    if textures:
        skipped["texture"] = textures
    return [warning(left_out_text(tag, len(els)), pos(els[0])) for tag, els in skipped.items()]
