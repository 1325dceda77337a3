"""Run-time values of the language and the drawing primitives `draw` produces.

Numbers are Python int/float, strings are str, lists are tuples, nil is the
empty tuple. Names are `Symbol`s so that "arm1" (a string) and arm1 (a name)
stay different.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Union

from .errors import Pos


@dataclass(frozen=True, slots=True)
class Symbol:
    name: str

    def __str__(self) -> str:
        return self.name


NIL: tuple = ()
T = Symbol("t")

Point = tuple[float, float, float]


@dataclass(frozen=True)
class Box:
    corner1: Point
    corner2: Point
    pos: Pos | None = None


@dataclass(frozen=True)
class Cylinder:
    base: Point  # centre of the bottom face
    radius: float
    height: float  # along +z (negative: along -z, as AutoCAD)
    pos: Pos | None = None


@dataclass(frozen=True)
class Cone:
    base: Point
    radius: float
    height: float
    pos: Pos | None = None


@dataclass(frozen=True)
class Sphere:
    center: Point
    radius: float
    pos: Pos | None = None


@dataclass(frozen=True)
class Polyline:
    points: tuple[Point, ...]
    closed: bool
    pos: Pos | None = None


@dataclass(frozen=True)
class Mesh:
    path: Path
    scale: Point
    pos: Pos | None = None


Primitive = Union[Box, Cylinder, Cone, Sphere, Polyline, Mesh]


@dataclass(frozen=True)
class Drawing:
    """The value of `(command ...)` / `(mesh ...)`: primitives in the object's D frame."""

    primitives: tuple[Primitive, ...]


Value = Union[int, float, str, Symbol, tuple, Drawing]


def is_number(v: object) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def to_lisp(v: Value) -> str:
    """A value printed back as the language writes it."""
    if isinstance(v, tuple):
        return "nil" if not v else "(" + " ".join(to_lisp(x) for x in v) + ")"
    if isinstance(v, str):
        escaped = v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
        return '"' + escaped.replace("\t", "\\t") + '"'
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, Drawing):
        return " ".join(describe(p) for p in v.primitives) or "nil"
    return str(v)


def to_json(v: Value) -> object:
    if isinstance(v, tuple):
        return [to_json(x) for x in v]
    if isinstance(v, Symbol):
        return {"name": v.name}
    if isinstance(v, Drawing):
        return [primitive_json(p) for p in v.primitives]
    return v


def describe(p: Primitive) -> str:
    def pt(x: Point) -> str:
        return "(" + " ".join(f"{c:g}" for c in x) + ")"

    if isinstance(p, Box):
        return f'(command "box" {pt(p.corner1)} {pt(p.corner2)})'
    if isinstance(p, (Cylinder, Cone)):
        kind = "cylinder" if isinstance(p, Cylinder) else "cone"
        return f'(command "{kind}" {pt(p.base)} {p.radius:g} {p.height:g})'
    if isinstance(p, Sphere):
        return f'(command "sphere" {pt(p.center)} {p.radius:g})'
    if isinstance(p, Polyline):
        pts = " ".join(pt(x) for x in p.points)
        return f'(command "line" {pts} {chr(34) * 2 if not p.closed else chr(34) + "c" + chr(34)})'
    return f'(mesh "{p.path}" {pt(p.scale)})'


def primitive_json(p: Primitive) -> dict:
    if isinstance(p, Box):
        return {"command": "box", "corner1": list(p.corner1), "corner2": list(p.corner2)}
    if isinstance(p, (Cylinder, Cone)):
        kind = "cylinder" if isinstance(p, Cylinder) else "cone"
        return {"command": kind, "base": list(p.base), "radius": p.radius, "height": p.height}
    if isinstance(p, Sphere):
        return {"command": "sphere", "center": list(p.center), "radius": p.radius}
    if isinstance(p, Polyline):
        return {"command": "line", "points": [list(x) for x in p.points], "closed": p.closed}
    return {"command": "mesh", "file": str(p.path), "scale": list(p.scale)}
