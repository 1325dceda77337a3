"""Shapes of size 0 (a <box size="0 0 0">, a <sphere radius="0">): Pinocchio and
URDF readers load them, and they draw nothing, so the import leaves them out
with a warning. A size the file does not give, or a negative one, stays the
error the compiler says."""

from __future__ import annotations

import xml.etree.ElementTree as ET

from ..errors import Diagnostic, Pos, error, warning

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
