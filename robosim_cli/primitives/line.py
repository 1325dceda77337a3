"""`(command "line" P1 P2 ... "")`: a polyline ("c" instead of "" closes it).

It has no volume and no URDF form; export keeps it as line primitives."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import MeshLoader, Point, Primitive, fmt_point
from .shape import Shape


@dataclass(frozen=True)
class Polyline(Primitive):
    points: tuple[Point, ...]
    closed: bool

    kind = "line"
    lines_only = True

    def describe(self) -> str:
        pts = " ".join(fmt_point(x) for x in self.points)
        end = '"c"' if self.closed else '""'
        return f'(command "line" {pts} {end})'

    def to_json(self) -> dict:
        return {"command": "line", "points": [list(x) for x in self.points], "closed": self.closed}

    def shapes(self, sections: int, meshes: MeshLoader) -> list[Shape]:
        pts = np.asarray(self.points, float)
        n = len(pts)
        pairs = [(k, k + 1) for k in range(n - 1)] + ([(n - 1, 0)] if self.closed else [])
        return [Shape(pts, None, np.array(pairs, np.int64))]
