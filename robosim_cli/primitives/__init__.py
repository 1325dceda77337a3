"""The drawing primitives, one class per kind, below the language.

The language creates them from `command` and `mesh` calls; the model (mass
properties, URDF), the drawing stage (triangle meshes) and the printer use
their methods, so a new primitive is one new class here (and its argument form
in language/commands.py).

Each kind's module is imported when its class is first asked for (`from
robosim_cli.primitives import Cone` works as ever): a program loads only the
kinds it draws, and a command starts sooner.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING

from .base import RGBA, MeshLoader, Point, Primitive, UrdfFiles

if TYPE_CHECKING:
    from .box import Box
    from .cone import Cone
    from .cylinder import Cylinder
    from .line import Polyline
    from .mesh import Mesh
    from .placed import Placed
    from .shape import Shape
    from .sphere import Sphere

# Each primitive class, and Shape (what they draw), -> the module of this package
# that holds it.
LAZY = {
    "Box": "box",
    "Cone": "cone",
    "Cylinder": "cylinder",
    "Mesh": "mesh",
    "Placed": "placed",
    "Polyline": "line",
    "Shape": "shape",
    "Sphere": "sphere",
}


def __getattr__(name: str) -> type:
    module = LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    cls: type = getattr(import_module(f"{__name__}.{module}"), name)
    globals()[name] = cls  # found directly from now on
    return cls


__all__ = [
    "RGBA",
    "Box",
    "Cone",
    "Cylinder",
    "Mesh",
    "MeshLoader",
    "Placed",
    "Point",
    "Polyline",
    "Primitive",
    "Shape",
    "Sphere",
    "UrdfFiles",
]
