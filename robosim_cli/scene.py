"""Geometry of a robot per link, and posing it in the world.

A `LinkGeometry` holds a link's visuals in its own frame J (triangle meshes
and line segments, each with a colour). `pose_scene` places them with world
poses from Pinocchio, giving the `WorldPart`s that export and render draw.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

DEFAULT_SECTIONS = 48  # facets around a cylinder, cone or sphere: looks round at print size

PALETTE = (  # colours for parts that name none, cycled per link
    (0.89, 0.47, 0.16, 1.0),
    (0.25, 0.49, 0.80, 1.0),
    (0.55, 0.70, 0.30, 1.0),
    (0.80, 0.30, 0.35, 1.0),
    (0.55, 0.45, 0.75, 1.0),
    (0.95, 0.75, 0.25, 1.0),
)
MESH_GREY = (0.72, 0.72, 0.74, 1.0)


@dataclass(frozen=True)
class Visual:
    """Triangles or line segments in the link frame, with one colour."""

    vertices: np.ndarray  # (N, 3) float
    faces: np.ndarray | None  # (M, 3) int for triangles; None for lines
    segments: np.ndarray | None  # (K, 2) int vertex pairs for lines
    rgba: tuple[float, float, float, float]

    @property
    def is_lines(self) -> bool:
        return self.faces is None


@dataclass
class LinkGeometry:
    name: str
    visuals: list[Visual] = field(default_factory=list)


@dataclass(frozen=True)
class WorldPart:
    """One visual posed in the world (what render draws)."""

    link: str
    vertices: np.ndarray  # (N, 3) world coordinates
    faces: np.ndarray | None
    segments: np.ndarray | None
    rgba: tuple[float, float, float, float]


def transform_points(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    return points @ matrix[:3, :3].T + matrix[:3, 3]


def pose_scene(links: list[LinkGeometry], poses: dict[str, np.ndarray]) -> list[WorldPart]:
    """Every visual of the links in `poses`, in world coordinates."""
    parts = []
    for link in links:
        if link.name not in poses:
            continue
        m = poses[link.name]
        for v in link.visuals:
            parts.append(
                WorldPart(link.name, transform_points(m, v.vertices), v.faces, v.segments, v.rgba)
            )
    return parts
