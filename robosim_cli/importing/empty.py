"""Shapes of size 0 (a <box size="0 0 0">, a <sphere radius="0">): Pinocchio and
URDF readers load them, and they draw nothing, so the import leaves them out
with a warning. A size the file does not give, or a negative one, stays the
error the compiler says."""

from __future__ import annotations

import xml.etree.ElementTree as ET

SIZE_ATTRIBUTES = {"box": ("size",), "cylinder": ("radius", "length"), "sphere": ("radius",)}


def empty_shape(shape: ET.Element, size: tuple[float, ...]) -> str | None:
    """The warning for a shape whose given size is 0 and none negative, else None."""
    names = SIZE_ATTRIBUTES.get(shape.tag, ())
    given = bool(names) and all(shape.get(a) is not None for a in names)
    if not given or any(v < 0 for v in size) or all(v != 0 for v in size):
        return None
    attrs = " ".join(f'{a}="{shape.get(a)}"' for a in names)
    return f"<{shape.tag} {attrs}> has a size of 0 and draws nothing: left out"
