"""The AutoCAD drawing commands of `draw` slots, and `mesh`: their argument forms.

`(command "box" ...)` and friends check their arguments here and make the
primitive classes of robosim_cli.primitives; `(mesh "file" scale)` looks whether
the file exists (the one place evaluation looks at the filesystem): one that does
not, and a package:// name, are kept as references. Each primitive's module is
imported when a call first makes one: a program loads only the kinds it draws.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from ..errors import Pos
from ..numbers import LENGTH_LIMIT, MIN_SIZE
from ..primitives import RGBA, Point, Primitive
from .printer import kind_of, to_lisp
from .values import Drawing, LispError, Value, as_point, is_number, radians_of


def _point(cmd: str, v: Value) -> Point:
    point = as_point(v)
    if point is None:
        # To blame: the first coordinate that is no number, else the value itself.
        bad = next((c for c in v if not is_number(c)), v) if isinstance(v, tuple) else v
        raise LispError(f'"{cmd}" expects a point (x y z), got {to_lisp(v)} ({kind_of(v)})', bad)
    if any(abs(c) > LENGTH_LIMIT for c in point):
        raise LispError(f'"{cmd}" point {to_lisp(v)} is beyond ±{LENGTH_LIMIT:g} length units', v)
    return point


def _positive(cmd: str, what: str, v: Value) -> float:
    if not is_number(v) or v <= 0:
        raise LispError(f'"{cmd}" {what} must be a positive number, got {to_lisp(v)}', v)
    return _size(cmd, what, float(v), v)


def _length(cmd: str, what: str, v: Value) -> float:
    if not is_number(v) or v == 0:
        raise LispError(f'"{cmd}" {what} must be a non-zero number, got {to_lisp(v)}', v)
    return _size(cmd, what, float(v), v)


def _size(cmd: str, what: str, x: float, v: Value) -> float:
    if not MIN_SIZE <= abs(x) <= LENGTH_LIMIT:
        raise LispError(
            f'"{cmd}" {what} {to_lisp(v)} is outside {MIN_SIZE:g} .. {LENGTH_LIMIT:g} length units',
            v,
        )
    return x


def _arity(cmd: str, args: tuple, n: int, usage: str) -> None:
    if len(args) != n:
        raise LispError(f'"{cmd}" takes {usage}, got {len(args)} argument(s)')


def _box(args: tuple) -> Primitive:
    _arity("box", args, 2, "two opposite corners")
    a, b = _point("box", args[0]), _point("box", args[1])
    flat = [k for k, (p, q) in enumerate(zip(a, b)) if abs(q - p) < MIN_SIZE]
    if flat:
        # The value to blame: the second corner's flat coordinate (a template such
        # as box0 draws from '(0 0 0) to its length, width and height).
        raise LispError(
            f'"box" corners {to_lisp(args[0])} and {to_lisp(args[1])} give no extent along '
            f"{' and '.join('xyz'[k] for k in flat)}: a box needs two opposite corners",
            # a 2-D point (x y) has z = 0 and no entry of its own for it
            args[1][flat[0]] if flat[0] < len(args[1]) else None,
        )
    from ..primitives.box import Box

    return Box(a, b)


def _axial(cmd: str) -> Callable[[tuple], Primitive]:
    """ "cylinder" and "cone": a base centre, a radius and a height."""

    def make(args: tuple) -> Primitive:
        _arity(cmd, args, 3, "a base centre, a radius and a height")
        base = _point(cmd, args[0])  # checked in the order they are written
        radius, height = _positive(cmd, "radius", args[1]), _length(cmd, "height", args[2])
        if cmd == "cone":
            from ..primitives.cone import Cone

            return Cone(base, radius, height)
        from ..primitives.cylinder import Cylinder

        return Cylinder(base, radius, height)

    return make


def _sphere(args: tuple) -> Primitive:
    _arity("sphere", args, 2, "a centre and a radius")
    from ..primitives.sphere import Sphere

    return Sphere(_point("sphere", args[0]), _positive("sphere", "radius", args[1]))


def _line(args: tuple) -> Primitive:
    if not args or args[-1] not in ("", "c", "C"):
        raise LispError('"line" points must end with "" (open) or "c" (closed)')
    pts = tuple(_point("line", a) for a in args[:-1])
    closed = args[-1] in ("c", "C")
    if len(pts) < 2:
        raise LispError('"line" needs at least two points')
    if closed and len(pts) < 3:
        raise LispError('"line" closed with "c" needs at least three points')
    from ..primitives.line import Polyline

    return Polyline(pts, closed)


# The AutoCAD command of each primitive class (its `kind`: tests/test_record.py
# checks they agree) -> its argument form, which imports the class.
COMMANDS: dict[str, Callable[[tuple], Primitive]] = {
    "box": _box,
    "cylinder": _axial("cylinder"),
    "cone": _axial("cone"),
    "sphere": _sphere,
    "line": _line,
}


def make_command(args: tuple) -> Drawing:
    if not args or not isinstance(args[0], str):
        raise LispError('command needs a command name first, e.g. (command "box" ...)')
    name = args[0].lower().lstrip("_")
    make = COMMANDS.get(name)
    if make is None:
        supported = ", ".join(f'"{c}"' for c in COMMANDS)
        raise LispError(f'unknown drawing command "{args[0]}"; supported: {supported}')
    return Drawing((make(args[1:]),))


MESH_SUFFIXES = (".stl", ".obj", ".dae", ".glb", ".gltf", ".ply")
# package://, file://: no file looked for (compiled when first used: re caches it)
URI = r"^[A-Za-z][A-Za-z0-9+.-]+://"


def make_mesh(args: tuple, folder: Path, at: Pos | None = None) -> Drawing:
    """`(mesh NAME [SCALE])`; `at` is where NAME is written (a reference's warning)."""
    if not 1 <= len(args) <= 2 or not isinstance(args[0], str):
        raise LispError('mesh takes a file name and an optional scale: (mesh "part.stl" 0.001)')
    name = args[0]
    if "\0" in name or any(len(part) > 255 for part in Path(name).parts):
        raise LispError(f"mesh file name {to_lisp(name)} cannot be a file name")
    scale = _mesh_scale(args)
    from ..primitives.mesh import Mesh

    if re.match(URI, name):  # package://...: looked up by the commands that read the URDF
        return Drawing((Mesh(None, scale, reference=name, name_pos=at),))
    try:
        path = (folder / name).parent.resolve() / Path(name).name
        found = path.is_file()
        what = "a folder" if path.is_dir() else "not a regular file" if path.exists() else None
    except OSError as exc:  # a name the file system refuses (too long, ...)
        raise LispError(f"mesh file {to_lisp(name)}: {exc.strerror}") from exc
    if not found and what is not None:
        raise LispError(f"mesh file {to_lisp(name)} is {what}: {path}")
    # The format is the name's as written: a symlink link.stl -> a file without suffix
    # (git-annex, DVC, Bazel) is an STL. Its folder is resolved, not the name itself.
    # A reference is not read: any format (an Ogre .mesh a URDF names) is kept.
    if found and Path(name).suffix.lower() not in MESH_SUFFIXES:
        raise LispError(f"mesh file {name!r} is not one of {', '.join(MESH_SUFFIXES)}")
    # not found: kept as a reference (the model warns, and refuses it for mass)
    return Drawing((Mesh(path, scale, reference="" if found else name, name_pos=at),))


def _mesh_scale(args: tuple) -> Point:
    scale: Point = (1.0, 1.0, 1.0)
    if len(args) == 2:
        s = args[1]
        if is_number(s) and s != 0:
            scale = (float(s), float(s), float(s))
        elif isinstance(s, tuple) and len(s) == 3 and all(is_number(c) and c != 0 for c in s):
            scale = (float(s[0]), float(s[1]), float(s[2]))  # a negative one mirrors, as in URDF
        else:
            raise LispError(
                f"mesh scale must be a positive number or (sx sy sz) (non-zero; a negative "
                f"one mirrors), got {to_lisp(s)}"
            )
        if not all(MIN_SIZE <= abs(c) <= LENGTH_LIMIT for c in scale):
            raise LispError(f"mesh scale {to_lisp(s)} is outside {MIN_SIZE:g} .. {LENGTH_LIMIT:g}")
    return scale


PLACE_USAGE = (
    "place takes a point, a rotation (roll pitch yaw) in degrees and what to draw: "
    '(place (x y z) (0 0 90) (command "box" ...))'
)


def make_place(xyz: Value, rpy: Value, primitives: list[Primitive]) -> Drawing:
    """`(place XYZ RPY DRAWING ...)`: the primitives drawn in the frame Trans(XYZ) ·
    Rz(yaw) · Ry(pitch) · Rx(roll) of D (URDF's fixed-axis rpy, in degrees; `(rad X)`
    for exact radians). Lines are moved point by point."""
    point = _point("place", xyz)
    if not (isinstance(rpy, tuple) and len(rpy) == 3 and all(is_number(a) for a in rpy)):
        raise LispError(f"{PLACE_USAGE}; the rotation is {to_lisp(rpy)}", rpy)
    if any(abs(a) > LENGTH_LIMIT for a in rpy):
        raise LispError(f"place: the rotation {to_lisp(rpy)} is beyond ±{LENGTH_LIMIT:g}", rpy)
    angles = (radians_of(rpy[0]), radians_of(rpy[1]), radians_of(rpy[2]))
    from ..primitives.line import Polyline
    from ..primitives.placed import Placed
    from ..primitives.rotation import rotation_matrix

    out: list[Primitive] = []
    for p in primitives:
        # the colour and the name belong to the placed primitive, not to what it places
        pos, rgba, label = p.pos, p.rgba, p.label
        p = replace(p, rgba=None, label=None)
        if isinstance(p, Polyline):
            r = rotation_matrix(angles)
            moved = tuple(
                (
                    float(point[0] + r[0] @ q),
                    float(point[1] + r[1] @ q),
                    float(point[2] + r[2] @ q),
                )
                for q in (tuple(x) for x in p.points)
            )
            out.append(Polyline(moved, p.closed, pos=pos, rgba=rgba, label=label))
        else:
            out.append(Placed(p, point, angles, pos=pos, rgba=rgba, label=label))
    return Drawing(tuple(out))


RGBA_RULE = "r g b are either all in 0..1 or all whole numbers in 0..255, and alpha in 0..1"


def rgba_of(c: tuple[float, ...]) -> RGBA:
    """(r g b [a]) as RGBA in 0..1: r g b in 0..1, or whole numbers 0..255 as colour
    pickers give them ((1 1 1.5) is a slip in 0..1, not a near-black in 0..255);
    alpha 0..1. ValueError (RGBA_RULE) otherwise."""
    rgb, alpha = tuple(float(x) for x in c[:3]), float(c[3]) if len(c) == 4 else 1.0
    if any(x > 1 for x in rgb):
        if not all(x.is_integer() and 0 <= x <= 255 for x in rgb):
            raise ValueError(RGBA_RULE)
        rgb = tuple(x / 255.0 for x in rgb)
    if any(not 0 <= x <= 1 for x in (*rgb, alpha)):
        raise ValueError(RGBA_RULE)
    return (rgb[0], rgb[1], rgb[2], alpha)


COLOR_USAGE = (
    'color takes a colour (r g b [a]) and what to draw: (color (1 0 0) (command "box" ...))'
)


def make_color(colour: Value, primitives: list[Primitive]) -> Drawing:
    """`(color (r g b [a]) DRAWING ...)`: what DRAWING draws, in this colour (over the
    link's `color` slot); a colour given inside it wins."""
    ok = isinstance(colour, tuple) and len(colour) in (3, 4) and all(map(is_number, colour))
    if not ok:
        raise LispError(f"{COLOR_USAGE}; the colour is {to_lisp(colour)}", colour)
    try:
        rgba = rgba_of(tuple(float(c) for c in colour))  # type: ignore[union-attr]
    except ValueError as exc:
        raise LispError(f"color {to_lisp(colour)}: {exc}", colour) from exc
    return Drawing(tuple(p if p.rgba is not None else replace(p, rgba=rgba) for p in primitives))


NAMED_USAGE = (
    'named takes a name and one drawing command: (named "gripper_visual" (command "box" ...))'
)


def make_named(name: Value, primitives: list[Primitive]) -> Drawing:
    """`(named "NAME" DRAWING)`: the name of the URDF <visual> or <collision> that
    DRAWING's one primitive becomes."""
    if not isinstance(name, str) or not name:
        raise LispError(f"{NAMED_USAGE}; the name is {to_lisp(name)}", name)
    if "\0" in name or not name.isprintable():
        raise LispError(f"the name {to_lisp(name)} holds a control character", name)
    if len(primitives) != 1:
        raise LispError(f"{NAMED_USAGE}; it draws {len(primitives)}: name each one")
    if primitives[0].lines_only:
        raise LispError(
            f"{to_lisp(name)} names a line, which has no URDF form (no <visual> to name)"
        )
    if primitives[0].label is not None:
        raise LispError(
            f"{to_lisp(name)} names a drawing already named {to_lisp(primitives[0].label)}"
        )
    return Drawing((replace(primitives[0], label=name),))


# The forms around drawing commands: name -> (how many values come before what they
# draw, the usage, the maker of their drawing).
WRAPPERS: dict[str, tuple[int, str, Callable[..., Drawing]]] = {
    "place": (2, PLACE_USAGE, make_place),
    "color": (1, COLOR_USAGE, make_color),
    "named": (1, NAMED_USAGE, make_named),
}
