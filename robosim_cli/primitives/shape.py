"""What a primitive draws (`Shape`: triangles or line segments) and the meshes it
names whose file is not there (`MeshReference`): apart from base.py, for the
commands that draw; a command that only computes never builds these classes (base.py
names them for its annotations only).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import Pos


@dataclass(frozen=True)
class Shape:
    """Triangles or line segments in the primitive's frame; a colour if it names one."""

    vertices: np.ndarray  # (N, 3) float
    faces: np.ndarray | None  # (M, 3) int for triangles; None for lines
    segments: np.ndarray | None  # (K, 2) int vertex pairs for lines
    rgba: tuple[float, float, float, float] | None = None  # base.RGBA


@dataclass(frozen=True)
class MeshReference:
    """A mesh drawn whose file is not there: the name as written, where the file
    would be (None for a package:// name) and the (mesh ...) call."""

    name: str
    path: Path | None
    pos: Pos | None


def trimesh_shape(mesh) -> Shape:
    """A trimesh.Trimesh as a Shape."""
    return Shape(np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64), None)
