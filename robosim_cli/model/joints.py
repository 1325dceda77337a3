"""Joint semantics: type, axis, limits, velocity, effort, mimic, and the joint origin
from the placement slots.

Placement follows the paper's UCS moves. For object O with parent P:

    J_O = D_P · Trans(model_point) · Rz(rotatez) · Ry(rotatey) · Rx(rotatex) · Motion_O(q)
    D_O = J_O · Trans(-local_point)

so the joint origin of O in its parent's link frame J_P is
xyz = model_point_O - local_point_P, rpy = (rotatex, rotatey, rotatez), which is
exactly URDF's fixed-axis roll-pitch-yaw. The root has J = Trans(model_point) ·
Rz · Ry · Rx, carried by a fixed joint from a `world` link when it is not the
identity.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from ..errors import Pos, did_you_mean, error, has_control, warning
from ..language.printer import to_lisp
from ..language.values import NIL, Radians, Symbol, Value, is_number, radians_of
from ..numbers import LENGTH_LIMIT
from ..primitives import Point
from .closures import driven
from .replay import mended
from .slots import SlotReader

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "planar", "floating", "ball")
# Joints of several degrees of freedom: no limits (URDF has none for them; a planar
# joint's <limit> carries velocity and effort only), no home, no mimic.
MULTI_DOF = ("planar", "floating", "ball")
DEFAULT_LIMITS_DEG = (-180.0, 180.0)
DEFAULT_VELOCITY = 2.0  # rad/s or length units/s
DEFAULT_EFFORT = 100.0  # N·m or N
WORLD_LINK = "world"

Mimic = tuple[str, float, float]  # (driving joint, multiplier, offset in SI units)


@dataclass(frozen=True, kw_only=True)
class JointSpec:
    """One joint of the robot, between two links."""

    name: str
    type: str
    parent: str
    child: str
    xyz: Point
    rpy: Point  # radians
    axis: Point = (0.0, 0.0, 1.0)  # unit vector in the child's J frame
    lower: float = 0.0  # radians for revolute, length units for prismatic
    upper: float = 0.0
    velocity: float = 0.0
    effort: float = 0.0
    pos: Pos | None = None
    mimic: Mimic | None = None
    damping: float | None = None  # <dynamics>: N·m·s/rad or N·s/m
    friction: float | None = None  # <dynamics>: N·m or N
    limit: bool = True  # False: a continuous joint without <limit> (velocity and effort nil)
    # (home V): the value every command uses when none is given (radians or length
    # units, like lower and upper); no URDF form, so carried beside the URDF.
    home: float | None = None
    driven: bool = False  # (driven t): driven inside a loop (closures.py)

    @property
    def movable(self) -> bool:
        return self.type != "fixed"


def rotation(obj: str, reader: SlotReader) -> Point:
    """(rotatex, rotatey, rotatez) in radians: URDF's rpy."""
    degrees = []
    for slot in ("rotatex", "rotatey", "rotatez"):
        value = reader.number(obj, slot, 0.0)
        looks_like_radians(obj, slot, (value,), reader)
        degrees.append(value)
    return (radians_of(degrees[0]), radians_of(degrees[1]), radians_of(degrees[2]))


def looks_like_radians(obj: str, slot: str, angles: tuple[float, ...], reader: SlotReader) -> None:
    """Warn when every angle of a degree slot written in the program is a fraction
    within ±2π: most likely radians (robosim reads degrees)."""
    sd = reader.slot_def(obj, slot)
    if sd is None or sd.owner != obj or not any(angles):
        return
    if any(isinstance(a, Radians) for a in angles):  # written (rad X): radians on purpose
        return
    if all(a != int(a) and abs(a) <= 2 * math.pi for a in angles):
        as_degrees = " ".join(f"{math.degrees(a):.4g}" for a in angles)
        reader.report(
            warning(
                f"'{slot}' of '{obj}' looks like radians; robosim reads degrees "
                f"(as radians it would be {as_degrees} degrees)",
                sd.value.pos,
            )
        )


def base_joint(root: str, reader: SlotReader, names: set[str]) -> JointSpec | None:
    """The fixed joint from a `world` link that carries a placed root, if it is placed.
    Its link and joint names are ones no object of the program has."""
    xyz = reader.point(root, "model_point")
    rpy = rotation(root, reader)
    v = reader.raw(root, "joint")
    moving = isinstance(v, (Symbol, str)) and str(v) in MULTI_DOF  # a mobile base
    if not any(xyz) and not any(rpy) and not moving:
        return None
    world = WORLD_LINK
    while world in names or f"{world}_to_{root}" in names:
        world += "_"
    if moving:  # the root moves on a planar, floating or ball joint from the world
        return joint(root, world, reader, world_parent=True)
    return JointSpec(
        name=f"{world}_to_{root}", type="fixed", parent=world, child=root, xyz=xyz, rpy=rpy
    )


def joint(obj: str, parent: str, reader: SlotReader, world_parent: bool = False) -> JointSpec:
    """The joint of object `obj`, whose parent in the tree is `parent` (the world link,
    which has no local_point, with `world_parent`)."""
    mp = reader.point(obj, "model_point")
    lp_parent = (0.0, 0.0, 0.0) if world_parent else reader.point(parent, "local_point")
    xyz = (mp[0] - lp_parent[0], mp[1] - lp_parent[1], mp[2] - lp_parent[2])
    jtype = _type(obj, reader)
    axis = (0.0, 0.0, 1.0)
    has_axis = jtype not in ("fixed", "floating", "ball")
    a = reader.numbers(obj, "axis", (3,), math.inf) if has_axis else None  # a direction
    if a is not None:
        biggest = max(abs(x) for x in a)  # scaled first: (1e200 0 0) has a norm too
        norm = math.sqrt(sum((x / biggest) ** 2 for x in a)) * biggest if biggest else 0.0
        if norm < 1e-12:
            reader.bad(obj, "axis", f"'axis' of '{obj}' is zero; a joint needs a direction")
        else:
            axis = (a[0] / norm, a[1] / norm, a[2] / norm)
    if jtype == "planar":
        axis = _planar_axis(obj, axis, reader)
    lower, upper = _limits(obj, jtype, reader)
    velocity = reader.number(obj, "velocity", DEFAULT_VELOCITY)
    effort = reader.number(obj, "effort", DEFAULT_EFFORT)
    for slot, value in (("velocity", velocity), ("effort", effort)):
        if value < 0:  # URDF allows 0
            reader.bad(obj, slot, f"'{slot}' of '{obj}' must not be negative, got {value:g}")
    # A continuous joint with (velocity nil) and (effort nil) has no <limit> at all.
    unlimited = (
        jtype in ("floating", "ball")
        or jtype == "continuous"
        and all(reader.raw(obj, slot) == NIL for slot in ("velocity", "effort"))
    )
    return JointSpec(
        name=joint_name(obj, reader),
        type=jtype,
        parent=parent,
        child=obj,
        xyz=xyz,
        rpy=rotation(obj, reader),
        axis=axis,
        lower=lower,
        upper=upper,
        velocity=velocity,
        effort=effort,
        pos=_joint_pos(obj, reader),
        damping=_dynamics(obj, "damping", reader),
        friction=_dynamics(obj, "friction", reader),
        limit=not unlimited,
        home=_home(obj, jtype, (lower, upper), reader),
        driven=driven(obj, jtype, reader),
    )


def _joint_pos(obj: str, reader: SlotReader) -> Pos:
    """Where the joint is said: its `joint` slot, else the object."""
    sd = reader.slot_def(obj, "joint")
    return sd.pos if sd else reader.where(obj)


def renamed(made: JointSpec, obj: str, parent: str, reader: SlotReader) -> JointSpec:
    """A joint made for another object (model/replay.py) as the joint of `obj` under
    `parent`: all that names the object is its own."""
    name, pos = joint_name(obj, reader), _joint_pos(obj, reader)
    return mended(made, name=name, parent=parent, child=obj, pos=pos)


def joint_name(obj: str, reader: SlotReader) -> str:
    """`(joint_name NAME)` (a name or a string) when the joint is not called as its
    child link, else the object's name."""
    return name_slot(obj, "joint_name", reader, obj)


def name_slot(obj: str, slot: str, reader: SlotReader, default: str) -> str:
    """A slot holding a name (a symbol or a string), or `default` without one."""
    v = reader.raw(obj, slot)
    if v is None or v == NIL:
        return default
    if isinstance(v, (Symbol, str)) and str(v) and not has_control(str(v)):
        return str(v)
    reader.bad(obj, slot, f"'{slot}' of '{obj}' must be a name, got {to_lisp(v)}")
    return default


def _planar_axis(obj: str, axis: Point, reader: SlotReader) -> Point:
    """A planar joint moves in its own x-y plane (Pinocchio's JointModelPlanar reads no
    axis): its axis is z; another axis is an error (tilt the plane with rotatex/y)."""
    if max(abs(axis[0]), abs(axis[1])) > 1e-12 or axis[2] < 0:
        reader.bad(
            obj,
            "axis",
            f"a planar joint moves in the x-y plane of '{obj}', so its axis is (0 0 1); "
            "tilt the plane with rotatex and rotatey instead",
        )
    return (0.0, 0.0, 1.0)


def _dynamics(obj: str, slot: str, reader: SlotReader) -> float | None:
    """`(damping D)` or `(friction F)`, written to <dynamics>; None when absent."""
    if not reader.has(obj, slot) or reader.raw(obj, slot) == NIL:
        return None
    value = reader.number(obj, slot, 0.0)
    if value < 0:
        reader.bad(obj, slot, f"'{slot}' of '{obj}' must not be negative, got {value:g}")
        return 0.0
    return value


def _type(obj: str, reader: SlotReader) -> str:
    v = reader.raw(obj, "joint")
    if v is None:
        return "revolute"
    name = v.name if isinstance(v, Symbol) else v if isinstance(v, str) else None
    if name in JOINT_TYPES:
        return name
    choices = ", ".join(JOINT_TYPES)
    hint = did_you_mean(name, JOINT_TYPES) if name else ""
    reader.bad(obj, "joint", f"unknown joint type {to_lisp(v)}{hint}; use one of {choices}")
    return "revolute"


def _home(obj: str, jtype: str, limits: tuple[float, float], reader: SlotReader) -> float | None:
    """`(home V)`: the joint's value when a command is given none, in degrees for a
    turning joint (or `(rad X)`), in metres for a sliding one, within the limits;
    None without the slot. A fixed joint or a mimic follower (it follows its
    driver) has no home of its own: a warning when the slot is its own."""
    v = reader.raw(obj, "home")
    if v is None or v == NIL:
        return None
    sd = reader.slot_def(obj, "home")
    own = sd is not None and sd.owner == obj
    if jtype == "fixed" or jtype in MULTI_DOF or reader.has(obj, "mimic"):
        if own:
            why = {"fixed": "a fixed joint"}.get(jtype, f"a {jtype} joint (no home: every value 0)")
            if reader.has(obj, "mimic"):
                why = "a mimic joint, which follows its driver"
            message = f"'{obj}' is {why}: its home is ignored"
            reader.report(warning(message, reader.value_pos(obj, "home")))
        return None
    value = reader.number(obj, "home", math.nan)
    if math.isnan(value):  # reported
        return None
    turning = jtype in ("revolute", "continuous")
    si = radians_of(value) if turning else float(value)
    lo, hi = limits
    if jtype != "continuous" and lo <= hi and not lo - 1e-9 <= si <= hi + 1e-9:
        unit = "degrees" if turning else "m"
        shown = (math.degrees(lo), math.degrees(hi)) if turning else (lo, hi)
        reader.bad(
            obj,
            "home",
            f"'home' of '{obj}' is {_home_text(v, unit)}, outside its limits "
            f"({shown[0]:g} {shown[1]:g}) {unit}",
        )
        return None
    return si


def _home_text(v: Value, unit: str) -> str:
    """A home as written, with its unit: '60 degrees', '0.03 m', '(rad 1.2)'."""
    if isinstance(v, Radians) or not is_number(v):
        return to_lisp(v)
    return f"{to_lisp(v)} {unit}"


def check_follower_homes(joints: Sequence[JointSpec], reader: SlotReader) -> None:
    """An error at a driver's `(home V)` that puts a mimic follower outside the
    follower's own limits (as a value typed with -j is): V is the user's, so it is
    not moved into the limits as a default home is (Kinematics.home)."""
    by_name = {j.name: j for j in joints}
    for f in joints:
        driver = by_name.get(f.mimic[0]) if f.mimic is not None else None
        if f.mimic is None or driver is None or driver.home is None:
            continue
        if f.type == "continuous" or f.lower > f.upper:
            continue  # turns without limits; reversed limits are said elsewhere
        _, factor, offset = f.mimic
        value = factor * driver.home + offset
        if f.lower - 1e-9 <= value <= f.upper + 1e-9:
            continue
        turning = f.type == "revolute"
        shown = [math.degrees(x) if turning else x for x in (value, f.lower, f.upper)]
        unit = "degrees" if turning else "m"
        v = reader.raw(driver.child, "home")
        written = _home_text(v if v is not None else driver.home, unit)
        reader.bad(
            driver.child,
            "home",
            f"'home' of '{driver.child}' is {written}, which puts its mimic follower "
            f"'{f.child}' at {shown[0]:g} {unit}, outside its limits ({shown[1]:g} "
            f"{shown[2]:g}) {unit}",
        )


LIMITS_BOUND = 1e300  # limits beyond the other slots' +-1e9


def _limits(obj: str, jtype: str, reader: SlotReader) -> tuple[float, float]:
    if jtype in ("fixed", "continuous", *MULTI_DOF):
        sd = reader.slot_def(obj, "limits")
        if sd is not None and sd.owner == obj:  # inherited limits are a template's business
            hint = " (use (joint revolute) for a limited rotation)" if jtype == "continuous" else ""
            reader.report(
                warning(f"'{obj}' is a {jtype} joint: its limits are ignored{hint}", sd.value.pos)
            )
        return (0.0, 0.0)
    # URDFs write +-1e16 for "no limit" (Gazebo's exports, iris): any finite number
    lim = reader.numbers(obj, "limits", (2,), limit=LIMITS_BOUND)
    if lim is None:
        if jtype == "prismatic":
            if not reader.has(obj, "limits"):
                message = f"prismatic joint '{obj}' needs (limits (lo hi)) in length units"
                reader.report(error(message, reader.where(obj)))
            return (0.0, 0.0)
        lim = DEFAULT_LIMITS_DEG
    lo, hi = lim
    if jtype == "revolute":
        looks_like_radians(obj, "limits", lim, reader)
    if lo > hi:  # URDF readers load them: a warning, and no value lies within them
        unit = "m" if jtype == "prismatic" else "degrees"
        message = (
            f"'limits' of '{obj}' are reversed: {lo:g} > {hi:g} {unit}, so no value lies "
            "within them; every value for it is refused (outside its limits) unless "
            "--no-limits, which ignores them"
        )
        reader.report(warning(message, reader.value_pos(obj, "limits")))
    elif lo == hi:
        message = f"limits ({lo:g} {hi:g}) lock '{obj}'; write (joint fixed)"
        reader.report(warning(message, reader.value_pos(obj, "limits")))
    # Limits that merely exclude 0 are no warning: a command given no value for
    # the joint uses its home brought within them, with a note (Kinematics.home).
    if jtype == "revolute":
        return (radians_of(lo), radians_of(hi))
    return (lo, hi)


def mimic(obj: str, reader: SlotReader, movable: dict[str, tuple[str, str, str]]) -> Mimic | None:
    """(mimic OTHER) or (mimic (OTHER factor offset)) -> (joint, multiplier, offset) or None.

    `movable` maps the tree's movable joints, by joint name and by object name, to
    (joint name, type, object); OTHER is either name."""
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
    where = reader.value_pos(obj, "mimic")
    found = movable.get(other)
    if found is None or found[2] == obj:
        hint = did_you_mean(other, [m for m, f in movable.items() if f[2] != obj])
        message = f"'{obj}' mimics '{other}', which is not another movable joint{hint}"
        reader.report(error(message, where))
        return None
    if reader.has(found[2], "mimic"):
        message = f"'{obj}' mimics '{other}', which is itself a mimic; mimic the driving joint"
        reader.report(error(message, where))
        return None
    factor = float(nums[0]) if nums else 1.0
    offset = nums[1] if len(nums) > 1 else 0.0
    if abs(factor) > 1e6 or abs(offset) > LENGTH_LIMIT:
        message = f"'mimic' of '{obj}': factor {factor:g} or offset {offset:g} is out of range"
        reader.report(error(message, where))
        return None
    own = next((f for f in movable.values() if f[2] == obj), None)
    if own is not None and own[1] in ("revolute", "continuous"):
        # URDF's offset is in the follower's unit: degrees in a program for a turning one
        return found[0], factor, radians_of(offset)
    return found[0], factor, float(offset)
