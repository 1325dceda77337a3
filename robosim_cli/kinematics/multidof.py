"""Values of joints of several degrees of freedom, in user units, and Pinocchio's q.

A planar joint (Pinocchio's JointModelPlanar, nq 4: x, y, cos, sin; nv 3) takes
"x y theta": x and y in metres along its frame's x and y, theta about its z in
degrees (radians with --rad). A floating joint (FreeFlyer, nq 7: x y z and a unit
quaternion qx qy qz qw; nv 6) takes "x y z roll pitch yaw": metres, then degrees
about the fixed x, y and z axes as URDF's rpy (R = Rz(yaw) Ry(pitch) Rx(roll)).
A ball joint NAME, which the URDF has as continuous joints NAME_ball_z, NAME_ball_y
and NAME_ball_x (model/balls.py), takes "roll pitch yaw" in degrees: the values of
NAME_ball_x, NAME_ball_y and NAME_ball_z, so the same rotation.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from ..errors import JointValueError

Kinematics = Any  # layer.Kinematics, which imports this module (no cycle)


@dataclass(frozen=True)
class MultiDof:
    """A multi-dof joint's value: its kind, coordinates and their units."""

    name: str
    kind: str  # planar, floating or ball
    idx_q: int
    nq: int
    # ball: the idx_q of its three continuous joints about x, y, z (model/balls.py)
    parts: tuple[int, ...] = ()

    @property
    def coordinates(self) -> tuple[str, ...]:
        return COORDINATES[self.kind]

    def units(self, degrees: bool = True) -> tuple[str, ...]:
        angle = "deg" if degrees else "rad"
        return tuple("m" if c in ("x", "y", "z") else angle for c in self.coordinates)

    def form(self, degrees: bool = True) -> str:
        """What the value is, for messages: 'x y (m) theta (deg)'."""
        units = self.units(degrees)
        lengths = " ".join(c for c, u in zip(self.coordinates, units) if u == "m")
        angles = " ".join(c for c, u in zip(self.coordinates, units) if u != "m")
        return (f"{lengths} (m) " if lengths else "") + f"{angles} ({units[-1]})"


COORDINATES = {
    "planar": ("x", "y", "theta"),
    "floating": ("x", "y", "z", "roll", "pitch", "yaw"),
    "ball": ("roll", "pitch", "yaw"),
}
SHORTNAMES = {"JointModelPlanar": "planar", "JointModelFreeFlyer": "floating"}


def find(kin: Kinematics, name: str) -> MultiDof | None:
    """The planar, floating or ball joint called `name`, or None (any other joint, or
    none)."""
    if not kin.model.existJointName(name):
        return _ball(kin, name)
    j = kin.model.joints[kin.model.getJointId(name)]
    kind = SHORTNAMES.get(j.shortname())
    return None if kind is None else MultiDof(name, kind, j.idx_q, j.nq)


def _ball(kin: Kinematics, name: str) -> MultiDof | None:
    """Ball joint `name` as robosim writes it (model/balls.py): continuous joints
    NAME_ball_z, NAME_ball_y, NAME_ball_x about z, y, x, each the child of the one
    before; None when the robot has no such chain."""
    model, ids = kin.model, list[int]()
    for axis, unit in (("z", (0, 0, 1)), ("y", (0, 1, 0)), ("x", (1, 0, 0))):
        part = f"{name}_ball_{axis}"
        if not model.existJointName(part):
            return None
        jid = model.getJointId(part)
        info = kin.joints[jid - 1]
        if info.kind != "continuous" or info.axis is None:
            return None
        if any(abs(a - b) > 1e-12 for a, b in zip(info.axis, unit)):
            return None
        if ids and model.parents[jid] != ids[-1]:
            return None
        ids.append(jid)
    x, y, z = (model.joints[i].idx_q for i in reversed(ids))
    return MultiDof(name, "ball", z, 6, (x, y, z))


def joints(kin: Kinematics) -> list[MultiDof]:
    """Every planar, floating and ball joint of the robot, in joint order."""
    names = [j.name for j in kin.joints if j.kind == "other"]
    names += [j.name.removesuffix("_ball_z") for j in kin.joints if j.name.endswith("_ball_z")]
    found = (find(kin, n) for n in names)
    return sorted((m for m in found if m is not None), key=lambda m: m.idx_q)


def to_q(kind: str, values: Sequence[float], degrees: bool = True) -> np.ndarray:
    """Pinocchio's q of a joint of `kind` from its user values (a ball's: the cos
    and sin of each of its joints about x, y, z)."""
    v = [float(x) for x in values]
    if kind == "ball":
        angles = np.radians(v) if degrees else np.array(v)
        return np.array([f(a) for a in angles for f in (math.cos, math.sin)])
    if kind == "planar":
        theta = math.radians(v[2]) if degrees else v[2]
        return np.array([v[0], v[1], math.cos(theta), math.sin(theta)])
    rpy = np.radians(v[3:]) if degrees else np.array(v[3:])
    quat = pin.Quaternion(pin.rpy.rpyToMatrix(rpy)).normalized()
    xyzw = np.asarray(quat.coeffs(), float)  # Pinocchio's order: x y z w
    return np.array([*v[:3], *xyzw])


def from_q(kind: str, q: np.ndarray, degrees: bool = True) -> tuple[float, ...]:
    """A joint's user values from its part of q (the inverse of `to_q`)."""
    q = np.asarray(q, float)
    if kind == "ball":
        angles = [math.atan2(q[2 * k + 1], q[2 * k]) for k in range(3)]
        return tuple(math.degrees(a) if degrees else a for a in angles)
    if kind == "planar":
        theta = math.atan2(q[3], q[2])
        return (float(q[0]), float(q[1]), math.degrees(theta) if degrees else theta)
    quat = pin.Quaternion(q[6], q[3], q[4], q[5]).normalized()  # w x y z
    rpy = pin.rpy.matrixToRpy(quat.toRotationMatrix())
    angles = np.degrees(rpy) if degrees else rpy
    return (*(float(x) for x in q[:3]), *(float(a) for a in angles))


def parse(md: MultiDof, text: str, option: str = "--joint", degrees: bool = True) -> tuple:
    """The numbers of `-j NAME="a b c"` for a multi-dof joint, checked in count."""
    from ..numbers import parse_number

    words = text.replace(",", " ").split()
    count = len(md.coordinates)
    if len(words) != count:
        raise JointValueError(
            f"{option} {md.name}={text}: a {md.kind} joint takes {count} numbers, "
            f"{md.form(degrees)}, got {len(words)}",
            md.name,
            text,
        )
    numbers = tuple(parse_number(w) for w in words)
    bad = next((w for w, n in zip(words, numbers) if n is None), None)
    if bad is not None:
        raise JointValueError(
            f"{option} {md.name}={text}: {bad!r} is not a finite number", md.name, text
        )
    return numbers


def set_value(
    kin: Kinematics, q: np.ndarray, name: str, values: Sequence[float], degrees: bool
) -> None:
    """Set a multi-dof joint's part of q from its user values, in place."""
    md = find(kin, name)
    if md is None:
        kin.joint(name)  # the reason this joint takes no such value
        raise JointValueError(f"joint '{name}' takes one number, not {len(values)}", name)
    if len(values) != len(md.coordinates):
        raise JointValueError(
            f"a {md.kind} joint takes {len(md.coordinates)} numbers, {md.form(degrees)}", name
        )
    _put(q, md, to_q(md.kind, values, degrees))


def _part(q: np.ndarray, md: MultiDof) -> np.ndarray:
    """The joint's coordinates in q (a ball's: its three joints' cos and sin)."""
    if md.kind == "ball":
        return np.concatenate([q[i : i + 2] for i in md.parts])
    return q[md.idx_q : md.idx_q + md.nq]


def _put(q: np.ndarray, md: MultiDof, part: np.ndarray) -> None:
    if md.kind == "ball":
        for k, i in enumerate(md.parts):
            q[i : i + 2] = part[2 * k : 2 * k + 2]
    else:
        q[md.idx_q : md.idx_q + md.nq] = part


def configuration(
    kin: Kinematics, values: Mapping[str, float | tuple], degrees: bool = True, limits: bool = True
) -> np.ndarray:
    """`Kinematics.configuration`, which takes each planar, floating or ball joint's
    numbers (a tuple) too: they have no limits and no mimics."""
    return kin.configuration(values, degrees, limits=limits)


def user_values(
    kin: Kinematics, q: np.ndarray, degrees: bool = True, given: Mapping | None = None
) -> dict[str, list[float]]:
    """Every planar and floating joint's value in q, in user units (a list each); a
    value in `given` as it was given (no 29.999999999999996 for 30)."""
    out = {}
    given = given or {}
    for md in joints(kin):
        values = from_q(md.kind, _part(q, md), degrees)
        if isinstance(given.get(md.name), tuple):
            values = given[md.name]
        out[md.name] = [v + 0.0 for v in values]
    return out
