"""Stage 4b: each link's inertial and collision geometry from its slots.

`density` (kg/m^3, default 1000 as MuJoCo's), `mass` (scales the computed
inertia), `inertia` and `com` (given outright) inherit like any slot; a link
without volume gets a small valid body and a warning. Collisions mirror the
visuals unless `(collision ...)` draws others or `(collision nil)`.
"""

from __future__ import annotations

import numpy as np

from .errors import CompileError, did_you_mean, error, warning
from .evaluator import drawing_primitives
from .inertia import (
    MassProperties,
    combine,
    inertia_problem,
    overlapping,
    placeholder,
    primitive_properties,
    union_properties,
)
from .values import NIL, Polyline, Primitive, Symbol, is_number, to_lisp

DEFAULT_DENSITY = 1000.0


def link_inertial(
    obj: str, primitives, local_point, reader, drawn_ok: bool = True
) -> MassProperties:
    """The link's mass properties with the centre of mass in its frame J.

    `drawn_ok` is False when the draw slot already failed: no second message then."""
    density = reader.number(obj, "density", DEFAULT_DENSITY)
    if density <= 0:
        reader.bad(obj, "density", f"'density' of '{obj}' must be positive, got {density:g}")
        density = DEFAULT_DENSITY
    try:
        with np.errstate(all="ignore"):  # overflow is reported below, not as numpy warnings
            if overlapping(primitives):  # the union counts shared volume once
                body = union_properties(primitives, density)
            else:  # disjoint primitives: exact, analytic
                body = combine([primitive_properties(p, density) for p in primitives])
    except CompileError as exc:  # an unreadable mesh file, located at its (mesh ...) call
        for d in exc.diagnostics():
            reader.report(d)
        body, drawn_ok = None, False
    if body is not None and not (np.isfinite(body.mass) and np.all(np.isfinite(body.inertia))):
        pos = reader.ev.frames[obj].frame.pos
        reader.report(error(f"the mass of '{obj}' overflows: its geometry is too large", pos))
        body = None
        drawn_ok = False
    has_mass, has_inertia = reader.ev.has(obj, "mass"), reader.ev.has(obj, "inertia")
    mass = reader.number(obj, "mass", 0.0) if has_mass else None
    if mass is not None and mass <= 0:
        reader.bad(obj, "mass", f"'mass' of '{obj}' must be positive, got {mass:g}")
        mass = None
    if body is None:
        if drawn_ok and not (has_mass and has_inertia):
            pos = reader.ev.frames[obj].frame.pos
            reader.report(
                warning(
                    f"'{obj}' has no volume (lines only, or nothing drawn): it gets a small "
                    "placeholder inertia; give it (mass M) and (inertia ...), or make a "
                    "frame-only link a kind of marker",
                    pos,
                )
            )
        body = placeholder(mass or 1e-3)
    elif mass is not None:
        body = body.scaled(mass)
    inertia = _given_inertia(obj, reader)
    if inertia is not None:
        body = MassProperties(body.mass, body.com, inertia)
    com = reader.numbers(obj, "com", (3,))
    if com is not None:
        body = MassProperties(body.mass, np.asarray(com, float), body.inertia)
    # A given inertia was checked at its slot; computed ones are physical by construction.
    return MassProperties(body.mass, body.com - np.asarray(local_point, float), body.inertia)


def _given_inertia(obj: str, reader) -> np.ndarray | None:
    """(ixx iyy izz) or URDF's (ixx ixy ixz iyy iyz izz), about the centre of mass."""
    values = reader.numbers(obj, "inertia", (3, 6))
    if values is None:
        return None
    if len(values) == 3:
        tensor = np.diag(values)
    else:
        ixx, ixy, ixz, iyy, iyz, izz = values
        tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    problem = inertia_problem(tensor)
    if problem is not None:
        reader.bad(obj, "inertia", f"the 'inertia' of '{obj}' {problem}")
        return None
    return tensor


def link_collisions(obj: str, primitives, reader) -> tuple[Primitive, ...]:
    """Collision geometry in D: the visuals by default, or the `collision` slot's drawing."""
    if not reader.ev.has(obj, "collision"):
        return tuple(p for p in primitives if not isinstance(p, Polyline))
    v = reader.raw(obj, "collision")
    if v is None or v == NIL:
        return ()
    prims = drawing_primitives(v)
    if prims is None:
        reader.bad(
            obj,
            "collision",
            f"'collision' of '{obj}' must give (command ...) or (mesh ...) calls, or nil; "
            f"got {to_lisp(v)}",
        )
        return ()
    return tuple(p for p in prims if not isinstance(p, Polyline))


def joint_mimic(obj: str, reader, movable: dict[str, str]):
    """(mimic OTHER) or (mimic (OTHER factor offset)) -> (joint, multiplier, offset) or None.

    `movable` maps the tree's movable joints to their types."""

    v = reader.raw(obj, "mimic")
    if v is None or v == NIL:
        return None
    items = v if isinstance(v, tuple) else (v,)
    name = items[0] if items else None
    nums = items[1:]
    if not isinstance(name, (Symbol, str)) or len(nums) > 2 or not all(is_number(x) for x in nums):
        reader.bad(
            obj, "mimic", f"'mimic' of '{obj}' is (OTHER [factor] [offset]), got {to_lisp(v)}"
        )
        return None
    other = str(name)
    if other not in movable or other == obj:
        sd = reader.ev.slot_def(obj, "mimic")
        hint = did_you_mean(other, [m for m in movable if m != obj])
        message = f"'{obj}' mimics '{other}', which is not another movable joint{hint}"
        reader.report(error(message, sd.value.pos))
        return None
    if reader.ev.has(other, "mimic"):
        sd = reader.ev.slot_def(obj, "mimic")
        message = f"'{obj}' mimics '{other}', which is itself a mimic; mimic the driving joint"
        reader.report(error(message, sd.value.pos))
        return None
    factor = float(nums[0]) if nums else 1.0
    offset = float(nums[1]) if len(nums) > 1 else 0.0
    if movable[other] == "revolute" or movable[other] == "continuous":
        offset = float(np.radians(offset))  # degrees, like every angle in a program
    return other, factor, offset
