"""Posing a robot's link geometry in the world.

`pose_scene` places each link's visuals (in its own frame J) with world poses
from Pinocchio, giving the `WorldPart`s that export and render draw.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kinematics.transforms import transform_points
from ..primitives import RGBA
from .geometry import LinkGeometry


@dataclass(frozen=True)
class WorldPart:
    """One visual posed in the world (what render draws)."""

    link: str
    vertices: np.ndarray  # (N, 3) world coordinates
    faces: np.ndarray | None
    segments: np.ndarray | None
    rgba: RGBA


FigureRow = tuple[str, list[WorldPart], dict[str, np.ndarray]]  # label, parts, link poses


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
