"""The drawing primitives, one class per kind, below the language.

The language creates them from `command` and `mesh` calls; the model (mass
properties, URDF), the drawing stage (triangle meshes) and the printer use
their methods, so a new primitive is one new class here (and its argument form
in language/commands.py).
"""

from .base import RGBA, MeshLoader, Point, Primitive, Shape, UrdfFiles
from .box import Box
from .cone import Cone
from .cylinder import Cylinder
from .line import Polyline
from .mesh import Mesh
from .placed import Placed
from .sphere import Sphere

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
