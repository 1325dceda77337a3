"""Each link's inertial and collision geometry from its slots.

`density` (kg/m^3, default 1000 as MuJoCo's), `mass` (scales the computed
inertia), `inertia` and `com` (given outright) inherit like any slot; a link
without volume gets a small valid body and a warning. Collisions mirror the
visuals unless `(collision ...)` draws others or `(collision nil)`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..errors import CompileError, error, warning
from ..language.printer import to_lisp
from ..language.values import NIL, is_number
from ..primitives import MeshLoader, Point, Primitive
from ..primitives.mass import MassProperties, inertia_problem, placeholder
from .inertia import body_properties
from .slots import SlotReader

DEFAULT_DENSITY = 1000.0
MAX_DENSITY = 1e9  # kg/m^3; osmium has 22,590
MAX_MASS = 1e30  # kg, and kg·m^2 for inertias: every product stays a finite double


def link_inertial(
    obj: str,
    primitives: Sequence[Primitive],
    local_point: Point,
    reader: SlotReader,
    meshes: MeshLoader,
    drawn_ok: bool = True,
) -> MassProperties | None:
    """The link's mass properties with the centre of mass in its frame J; None for
    `(inertial nil)` (no <inertial>).

    `drawn_ok` is False when the draw slot already failed: no second message then."""
    if reader.has(obj, "inertial"):
        return given_inertial(obj, reader)
    density = reader.number(obj, "density", DEFAULT_DENSITY, MAX_DENSITY)
    if density <= 0:
        reader.bad(obj, "density", f"'density' of '{obj}' must be positive, got {density:g}")
        density = DEFAULT_DENSITY
    # A link weighed by its drawing alone (no mass, inertia or com of its own) weighs
    # what another link drawing the very same primitives at that density weighs: a
    # 2,000-link chain of one template weighs one link (what said nothing is kept).
    plain = primitives and not any(reader.has(obj, s) for s in ("mass", "inertia", "com"))
    key = (density, drawn_ok, *map(id, primitives))
    hit = reader.weighed.get(key) if plain else None
    if hit is not None:
        body = hit[1]
    else:
        said = len(reader.diags.items)
        body = _weighed(obj, primitives, density, reader, meshes, drawn_ok)
        if plain and len(reader.diags.items) == said:
            reader.weighed[key] = (primitives, body)
    com = reader.numbers(obj, "com", (3,))
    if com is not None:
        body = MassProperties(body.mass, np.asarray(com, float), body.inertia)
    # A given inertia was checked at its slot; computed ones are physical by construction.
    com = body.com - np.asarray(local_point, float)
    return MassProperties(body.mass, com, body.inertia.copy())


def _weighed(
    obj: str,
    primitives: Sequence[Primitive],
    density: float,
    reader: SlotReader,
    meshes: MeshLoader,
    drawn_ok: bool,
) -> MassProperties:
    """The link's body in D from its drawing at `density` and its mass and inertia
    slots (its com slot is read by the caller)."""
    body: MassProperties | None = None
    # (mass), (inertia) and (com) all given: the geometry is not weighed (a mesh kept
    # as a reference, with no file, needs none)
    given = all(reader.has(obj, s) for s in ("mass", "inertia", "com"))
    try:
        with np.errstate(all="ignore"):  # overflow is reported below, not as numpy warnings
            if not given:
                body = body_properties(primitives, density, meshes)
    except CompileError as exc:  # an unreadable mesh file, located at its (mesh ...) call
        for d in exc.diagnostics():
            reader.report(d)
        body, drawn_ok = None, False
    if body is not None and not (np.isfinite(body.mass) and np.all(np.isfinite(body.inertia))):
        message = f"the mass of '{obj}' overflows: its geometry is too large"
        reader.report(error(message, reader.where(obj)))
        body = None
        drawn_ok = False
    has_mass, has_inertia = reader.has(obj, "mass"), reader.has(obj, "inertia")
    mass = reader.number(obj, "mass", math.nan, MAX_MASS) if has_mass else None
    if mass is not None and math.isnan(mass):  # reported by the reader already
        mass = None
    if mass is not None and mass <= 0:
        reader.bad(obj, "mass", f"'mass' of '{obj}' must be positive, got {mass:g}")
        mass = None
    if body is None:
        if drawn_ok and not (has_mass and has_inertia):
            reader.report(
                warning(
                    f"'{obj}' has no volume (lines only, or nothing drawn): it gets a small "
                    "placeholder inertia; give it (mass M) and (inertia ...), or make a "
                    "frame-only link a kind of marker",
                    reader.where(obj),
                )
            )
        body = placeholder(mass or 1e-3)
    elif mass is not None:
        with np.errstate(all="ignore"):  # a subnormal computed mass: reported below
            body = body.scaled(mass)
    inertia = _given_inertia(obj, reader)
    if inertia is not None:
        body = MassProperties(body.mass, body.com, inertia)
    if not _finite(body):  # e.g. a huge (mass M) scaling a large computed inertia
        reader.report(error(f"the mass properties of '{obj}' overflow", reader.where(obj)))
        body = placeholder()
    elif inertia is None and _underflows(body):
        # a tiny density (1e-320) or mass: the tensor's entries round to 0 or subnormals
        where = "density" if reader.has(obj, "density") and not has_mass else "mass"
        reader.bad(
            obj,
            where if reader.has(obj, where) else "draw",
            f"the mass properties of '{obj}' underflow (mass {body.mass:g} kg, inertia "
            f"diagonal {' '.join(f'{x:g}' for x in np.diag(body.inertia))}): give a larger "
            f"{where} or (inertia ...)",
        )
        body = placeholder()
    return body


def given_inertial(obj: str, reader: SlotReader) -> MassProperties | None:
    """`(inertial (M (x y z) (ixx ixy ixz iyy iyz izz)))`: URDF's inertial as written
    (the centre of mass in the link frame J, the tensor about it in J's axes), not
    computed from the geometry; a mass of 0 and tensors URDF readers take are kept
    as they are. `(inertial nil)`: the link has no <inertial>."""
    v = reader.raw(obj, "inertial")
    if v is None or v == NIL:
        return None
    usage = f"'inertial' of '{obj}' is (MASS (x y z) (ixx ixy ixz iyy iyz izz)) or nil"
    if not (isinstance(v, tuple) and len(v) == 3 and is_number(v[0])):
        reader.bad(obj, "inertial", f"{usage}, got {to_lisp(v)}")
        return placeholder()
    mass, com, tensor = v
    if not (isinstance(com, tuple) and len(com) == 3 and all(is_number(c) for c in com)):
        reader.bad(obj, "inertial", f"{usage}: the centre of mass {to_lisp(com)} is no point")
        return placeholder()
    if not (isinstance(tensor, tuple) and len(tensor) == 6 and all(is_number(c) for c in tensor)):
        reader.bad(obj, "inertial", f"{usage}: the inertia {to_lisp(tensor)} is not 6 numbers")
        return placeholder()
    if not 0 <= mass <= MAX_MASS or any(abs(c) > MAX_MASS for c in (*com, *tensor)):
        reader.bad(obj, "inertial", f"'inertial' of '{obj}': a mass in 0 .. {MAX_MASS:g} kg")
        return placeholder()
    ixx, ixy, ixz, iyy, iyz, izz = (float(c) for c in tensor)
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    return MassProperties(float(mass), np.array([float(c) for c in com]), inertia)


TINY_INERTIA = 1e-290  # below this, products of inertia entries underflow in simulators


def _underflows(body: MassProperties) -> bool:
    """A computed mass or principal moment that is zero, subnormal or so small that
    a URDF reader's checks (positive definiteness) fail."""
    with np.errstate(all="ignore"):
        diagonal = np.diag(body.inertia)
        return bool(body.mass < TINY_INERTIA or np.any(diagonal < TINY_INERTIA))


def _finite(body: MassProperties) -> bool:
    with np.errstate(all="ignore"):
        return bool(
            np.isfinite(body.mass)
            and np.all(np.isfinite(body.inertia))
            and np.all(np.abs(body.inertia) <= MAX_MASS * 1e30)
        )


def _given_inertia(obj: str, reader: SlotReader) -> np.ndarray | None:
    """(ixx iyy izz) or URDF's (ixx ixy ixz iyy iyz izz), about the centre of mass."""
    values = reader.numbers(obj, "inertia", (3, 6), MAX_MASS)
    if values is None:
        return None
    if len(values) == 3:
        tensor = np.diag(values)
    else:
        ixx, ixy, ixz, iyy, iyz, izz = values
        tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    with np.errstate(all="ignore"):
        problem = inertia_problem(tensor)
    if problem is not None:
        reader.bad(obj, "inertia", f"the 'inertia' of '{obj}' {problem}")
        return None
    return tensor


def link_collisions(
    obj: str, primitives: Sequence[Primitive], reader: SlotReader
) -> tuple[Primitive, ...]:
    """Collision geometry in D: the visuals by default, or the `collision` slot's drawing."""
    if not reader.has(obj, "collision"):
        return tuple(p for p in primitives if not p.lines_only)
    v, prims = reader.drawing(obj, "collision")
    if v is None or (v == NIL and not prims):
        return ()
    if prims is None:
        reader.bad(
            obj,
            "collision",
            f"'collision' of '{obj}' must give (command ...) or (mesh ...) calls, or nil; "
            f"got {to_lisp(v)}",
        )
        return ()
    return tuple(p for p in prims if not p.lines_only)
