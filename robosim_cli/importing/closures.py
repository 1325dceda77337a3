"""Closed loops in an imported URDF: robosim's extension elements (see
sources/urdf_closures.py) read back into `closes`, `close_joint`, `close_axis`
and `driven` slots, so that compiling the imported program writes them again."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Callable

from ..errors import Diagnostics, Pos, error, warning
from ..sources.urdf_closures import PREFIX, ClosureFormatError, Closures, read_closures, tag

# The extension's elements at the top of <robot>, resolved or not (the importer's
# tree is read without namespaces): read here, so never "left out".
EXTENSION_TAGS = frozenset(f(n) for n in ("closure", "driven") for f in (tag, f"{PREFIX}:".__add__))


def read_loops(
    text: str,
    top: ET.Element,
    links: set[str],
    joints: set[str],
    pos: Callable[[ET.Element], Pos],
    diags: Diagnostics,
) -> Closures:
    """The closures and driven marks of the URDF `text`, their links and joints
    checked against the URDF's; errors at their elements, added to `diags`."""
    elements = [el for el in top if el.tag in EXTENSION_TAGS]
    first = pos(elements[0]) if elements else pos(top)
    try:
        found = read_closures(text)
    except ClosureFormatError as exc:
        diags.add(error(str(exc), first))
        return Closures()
    closures = [el for el in elements if el.tag.endswith("closure")]
    for k, c in enumerate(found.loops):
        at = pos(closures[k]) if k < len(closures) else first
        for end in (c.parent, c.child):
            if end not in links:
                diags.add(
                    error(
                        f"closure {c.name!r} names link {end!r}, which the URDF does not define", at
                    )
                )
    for k, c in enumerate(found.loops):
        if not c.name.startswith(f"{c.child}_closes_{c.parent}"):
            at = pos(closures[k]) if k < len(closures) else first
            message = (
                f"closure {c.name!r} is named {c.child}_closes_{c.parent} by the program: "
                "a closure's name is its objects'"
            )
            diags.add(warning(message, at))
    kept: dict[str, tuple[str, tuple[float, ...]]] = {}
    for k, c in enumerate(found.loops):
        shape = (c.type, tuple(c.axis) if c.type == "revolute" else ())
        if kept.setdefault(c.child, shape) != shape:
            at = pos(closures[k]) if k < len(closures) else first
            message = (
                f"closure {c.name!r} closes link {c.child!r} with another type or axis than "
                "its other closures: the language gives one close_joint and close_axis per object"
            )
            diags.add(error(message, at))
    for name in sorted(found.driven - joints):
        diags.add(
            error(f"<robosim:driven> names joint {name!r}, which the URDF does not define", first)
        )
    return found
